"""The supervisor (control/supervisor.py) inside the core loop: it stays quiet in every normal
experiment, trips within 100 ms on a gain set too high within its declared range, takes every
clutch to 0 A so the load cell falls back under the capacity within 200 ms, and re-arms."""
import numpy as np
import pytest

from mr_actuator_ros.control import load_controller_params, load_pid_gains
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.control.supervisor import Supervisor, SupervisorParams
from mr_actuator_ros.control.deployment import Deployment
from mr_actuator_ros.scenarios import get_scenario
from mr_actuator_ros.model import ArmPlant, load_plant_params
from mr_actuator_ros.parameters import declarations

from _control_helpers import control_sample


def _run(scenario, controller, deployment='paper', change=None, t_change_s=2.0, duration_s=4.0,
         rearm_s=None):
    sc = get_scenario(scenario)
    pp = load_plant_params()
    dt = pp.arm.dt_s
    cp = Deployment(deployment).controller_params(load_controller_params(plant='arm'))
    gains = load_pid_gains(Deployment(deployment).pid_key(scenario))
    plant = ArmPlant(pp.arm, n=1, seed=0, mode='blocked')
    loop = ArmTorqueLoop(controller, pp.arm, cp, dt, n=1, pid_gains=gains)
    n = int(round(duration_s / dt))
    t = np.arange(n) * dt
    r1, r2 = np.asarray(sc.reference(t)[0]), np.asarray(sc.joint2_reference(t)[0])
    lc, cur, trip = np.empty((n, 2)), np.empty((n, 3)), np.zeros(n, dtype=bool)
    for k in range(n):
        if change is not None and k == int(round(t_change_s / dt)):
            loop.set_gains(**change)
        if rearm_s is not None and k == int(round(rearm_s / dt)):
            loop.set_gains(**{key: getattr(gains, key) for key in change})
            loop.rearm()
        m, i = control_sample(loop, plant, np.array([[r1[k], r2[k]]]))
        lc[k], cur[k], trip[k] = m.load_cell_nm[0], i[0], loop.supervisor.tripped[0]
    return t, lc, cur, trip, loop


@pytest.mark.parametrize('scenario', ['2dof_sine_1hz', '2dof_sine_5hz'])
@pytest.mark.parametrize('controller', ['adaptive', 'pid'])
@pytest.mark.parametrize('deployment', ['paper', 'ros'])
def test_quiet_in_every_normal_experiment(scenario, controller, deployment):
    t, lc, cur, trip, loop = _run(scenario, controller, deployment, duration_s=6.0)
    sup = loop.supervisor
    assert sup.trips == 0 and not trip.any()
    # with room: the load cells stay under half the trip level, the band RMS under a quarter
    assert np.all(np.abs(lc).max(axis=0) < 0.5 * sup.lc_limit_nm)
    assert np.sqrt(sup.band_ms_peak).max() < 0.25 * sup.params.oscillation_rms_nm


def test_a_gain_too_high_trips_it_and_the_arm_goes_passive():
    kp_max = declarations('torque_controller')['kp_a_per_nm'].hi
    change = {'kp_a_per_nm': 1.0}
    assert change['kp_a_per_nm'] <= kp_max                # within the declared range
    t, lc, cur, trip, loop = _run('2dof_sine_1hz', 'pid', change=change, duration_s=3.0,
                                  rearm_s=2.6)
    sup = loop.supervisor
    k0 = int(round(2.0 / 1e-3))
    assert not trip[:k0].any()
    k_trip = int(np.argmax(trip))
    assert k0 < k_trip <= k0 + 100, (k_trip - k0) * 1e-3          # within 100 ms
    assert np.abs(lc[k0:k_trip]).max() > sup.joint_capacity_nm[0]  # it was ringing, unbounded
    assert np.all(cur[k_trip:2600] == 0.0)                       # every clutch at 0 A
    over = np.nonzero(np.any(np.abs(lc[k_trip:2600]) > sup.joint_capacity_nm, axis=1))[0]
    back = (over.max() + 1 if over.size else 0) * 1e-3
    assert back < 0.2, back                                      # under the capacity within 200 ms
    # re-armed (with the gains back) at 2.6 s: tracking again, no new trip
    assert not trip[2601:].any() and sup.trips == 1
    assert np.abs(cur[2700:]).max() > 0.3


def test_estimate_and_load_cell_limits_and_rearm():
    p = load_controller_params(plant='arm').supervisor
    sup = Supervisor(p, [15.0, 15.0, 10.0], 1e-3, n=2)
    z = np.zeros((2, 2))
    sup.update(z, z, np.zeros((2, 3)))
    assert not sup.tripped.any()
    lc = np.array([[0.0, 0.0], [0.0, 1.26 * 10.0]])             # arm 1, joint 2 beyond 1.25x
    sup.update(z, lc, None)
    assert list(sup.tripped) == [False, True] and 'joint2 load cell' in sup.reason(1)
    est = np.array([[0.0, 1.3 * 15.0, 0.0], [0.0, 0.0, 0.0]])   # arm 0, clutch 1 estimate
    sup.update(z, z, est)
    assert list(sup.tripped) == [True, True] and 'estimate' in sup.reason(0)
    sup.update(z, np.full((2, 2), np.nan), None)                # a NaN load cell is skipped
    sup.rearm()
    assert not sup.tripped.any() and sup.reason(0) == ''
    sup.enabled = False
    sup.update(z, lc, None)
    assert not sup.tripped.any()
    with pytest.raises(ValueError, match='Nyquist'):
        Supervisor(SupervisorParams(0.25, 600.0, 0.05, 3.0), [15.0, 15.0, 10.0], 1e-3)
