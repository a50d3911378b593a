"""The joint-level fail-safe of the core (control/arm_loop.py): a stale input on one clutch of
a joint takes every clutch of that joint to 0 A -- the safe state of an antagonistic pair, both
clutches off (the paper's passivity argument) -- and leaves the other joint alone."""
import numpy as np

from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.model import ArmPlant, load_plant_params

from _control_helpers import control_sample


def _run(hold_lane=None, t_hold=(4.0, 4.3), duration=4.3):
    pp = load_plant_params()
    cp = load_controller_params(plant='arm')
    plant = ArmPlant(pp.arm, n=1, seed=0, mode='blocked')
    loop = ArmTorqueLoop('adaptive', pp.arm, cp, plant.dt_s)
    cur, joint1 = [], []
    for k in range(int(round(duration / plant.dt_s))):
        t = k * plant.dt_s
        hold = np.zeros((1, 3), dtype=bool)
        if hold_lane is not None and t_hold[0] <= t < t_hold[1]:
            hold[0, hold_lane] = True
        sp = np.array([[6.0 * np.sin(2 * np.pi * t), 0.0]])
        _, i = control_sample(loop, plant, sp, hold=hold, load_cell=False)
        cur.append(i[0])
        joint1.append(plant.truth().joint_torque_nm[0, 0])
    return np.array(cur), np.array(joint1), plant


def test_one_stale_clutch_takes_its_whole_joint_to_zero_amps():
    cur, j1, plant = _run(hold_lane=1)
    free_cur, free_j1, _ = _run()
    held = slice(4000, 4300)
    assert np.all(cur[held, 0] == 0.0) and np.all(cur[held, 1] == 0.0)   # both joint-1 clutches
    # joint 2 keeps its loop (the arm's mass matrix couples the held joints only slightly)
    assert np.all(cur[held, 2] > 0.3) and np.max(np.abs(cur[held, 2] - free_cur[held, 2])) < 0.01
    # joint 1 falls to the clutches' remanent torques: about zero net, within 0.2 N*m
    truth = plant.truth()
    remanent_diff = abs(truth.clutch_torque_nm[0, 0] - truth.clutch_torque_nm[0, 1])
    assert abs(j1[-1]) < remanent_diff + 0.2
    assert abs(j1[-1]) < 0.5 and np.max(np.abs(free_j1[held])) > 3.0     # it was carrying torque
