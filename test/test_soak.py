"""Soak: ten simulated minutes of the offline core, and 30 s over ROS with all four nodes
(lockstep): no NaN, the adaptive parameters inside their projections, memory flat, the recorder
losing nothing. The ten-minute ROS soak is a benchmark (benchmarks/bench_soak.py)."""
import gc
import json

import numpy as np
import pytest
import yaml
from _control_helpers import control_sample
from rosutil import needs_install

from mr_actuator_ros.analysis.bag_loading import load_bag
from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.scenarios import get_scenario
from mr_actuator_ros.model import ArmPlant, CLUTCHES, load_plant_params
from mr_actuator_ros.tools.ros_experiment import rss_mb, run_over_ros

pytestmark = pytest.mark.long     # ten simulated minutes offline, 30 s over ROS
MEMORY_MB = 5.0


def _inside_projection(v_hat, alpha, ad, tol=1e-9):
    """v_hat within [v_min, v_max] of eq. 15's projection, |alpha_i| within eq. 16's bounds."""
    rob = ad.robust
    v = np.abs(v_hat)
    ok_v = np.all((v >= rob.v_hat_min - tol) & (v <= rob.v_hat_max + tol))
    ok_a = np.all(np.abs(alpha) <= np.asarray(rob.alpha_abs_max) * (1 + tol) + tol) \
        if len(rob.alpha_abs_max) else True
    return bool(ok_v and ok_a)


def test_ten_simulated_minutes_of_the_offline_core():
    import os
    pp = load_plant_params()
    cp = load_controller_params(plant='arm')
    sc = get_scenario('2dof_sine_5hz')
    dt = pp.arm.dt_s
    plant = ArmPlant(pp.arm, n=1, seed=0, mode='blocked')
    loop = ArmTorqueLoop('adaptive', pp.arm, cp, dt)
    steps = int(round(600.0 / dt))
    sp = np.zeros((1, 2))
    rss = []
    worst = 0.0
    for k in range(steps):
        t = k * dt
        sp[0, 0] = float(sc.reference(t)[0])
        m, i = control_sample(loop, plant, sp)
        if k % 1000 == 0:
            v_hat, alpha = loop.parameters
            assert np.all(np.isfinite(i)) and np.all(np.isfinite(m.load_cell_nm)), t
            assert np.all(np.isfinite(v_hat)) and np.all(np.isfinite(alpha)), t
            assert _inside_projection(v_hat, alpha, cp.adaptive), (t, v_hat, alpha)
            if t >= sc.settle_s:
                worst = max(worst, abs(m.load_cell_nm[0, 0] - loop.joint_des_nm[0, 0]))
        if k % 60000 == 0:
            gc.collect()
            rss.append(rss_mb(os.getpid()))
    assert loop.supervisor.trips == 0
    assert worst < 2.0, worst                                  # still tracking at minute ten
    assert rss[-1] - rss[1] < MEMORY_MB, rss                   # from minute 1 to minute 10


@pytest.mark.ros
@needs_install
def test_thirty_seconds_over_ros_with_all_four_nodes(tmp_path):
    s = run_over_ros('2dof_sine_5hz', 'adaptive', 30.0, tmp_path, timing='lockstep')
    assert s['run_ok'], s['flags']
    assert s['lockstep']['recorded_steps'] == s['lockstep']['steps'] == 30000, s['lockstep']
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    custom = meta['rosbag2_bagfile_information']['custom_data']
    for key in ('recorder_dropped', 'recorder_lost_upstream'):
        assert sum(json.loads(custom[key]).values()) == 0, (key, custom[key])
    data = load_bag(tmp_path / 'bag')
    ad = load_controller_params(plant='arm').adaptive
    for c in CLUTCHES:
        st = data.states[c]
        v_hat = st.col('v_hat', 'position')
        alpha = np.stack([st.col(f'alpha_{i}', 'position') for i in range(ad.m + 1)], axis=1)
        assert np.all(np.isfinite(v_hat)) and np.all(np.isfinite(alpha)), c
        assert _inside_projection(v_hat, alpha, ad), c
        assert np.all(np.isfinite(data.currents[c].value)), c
    assert np.all(np.isfinite(data.joint_states.effort[:, :2])), 'load cells'   # motor: NaN by
                                                                                # definition
    mem = s['memory_mb']
    # arm_sim and torque_controller in one process (lockstep's default composition) or two
    arm = {'arm_composed'} if s['composition'] == 'composed' else {'arm_sim', 'torque_controller'}
    assert set(mem) >= arm | {'bag_recorder'}, mem
    for key, m in mem.items():
        assert m['growth'] < MEMORY_MB, (key, m)
    print('memory (MB, a third of the run -> its end):',
          {k: (round(m['at_third'], 1), round(m['at_end'], 1)) for k, m in mem.items()})
