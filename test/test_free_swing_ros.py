"""The free-mode scenario over ROS, as `mr_arm experiment --scenario 2dof_free_swing` runs it:
arm_sim free, one torque_reference per joint answering each sample with its impedance law's
setpoint, in lockstep. The bag's summary equals the offline run to the last digit, and the
recorded /joint_states show the arm swinging."""
import numpy as np
from rosutil import needs_install

from mr_actuator_ros.analysis.bag_loading import load_bag
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.tools.ros_experiment import run_over_ros

pytestmark = needs_install
DURATION_S = 4.0


def test_free_swing_over_ros_is_the_offline_run(tmp_path):
    s = run_over_ros('2dof_free_swing', 'adaptive', DURATION_S, tmp_path / 'run')
    assert s['timing'] == 'lockstep' and s['lockstep']['ok'] is True, s['lockstep']
    assert s['run_ok'], s
    twin = run_deployed('2dof_free_swing', 'adaptive', 'paper', duration_s=DURATION_S)
    t = twin.summary()
    assert s['rmse_nm'] == t['rmse_nm'] and s['rmse_true_nm'] == t['rmse_true_nm']
    data = load_bag(tmp_path / 'run' / 'bag')
    assert data.sim_diagnostics['mode'] == 'free'
    js = data.joint_states
    q = js.position[:, [js.names.index('joint1'), js.names.index('joint2')]]
    k = np.round(js.t_ns * 1e-6).astype(int)          # the step of each recorded state
    np.testing.assert_array_equal(q, twin.joint_position_rad[0, k, :])
    assert np.ptp(q[:, 0]) > 0.8                       # it swings
    for joint in ('joint1', 'joint2'):                  # each law's stream, every step
        sp = data.setpoints[joint]
        assert len(sp.value) == round(DURATION_S * 1000)
