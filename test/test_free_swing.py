"""The free-mode scenario (2dof_free_swing): the arm moves, driven by an impedance law of each
joint's own state (control/impedance.py) whose setpoints the torque loops track, and stays
inside its stops; the law and the scenario's checks."""
import math

import numpy as np
import pytest

from mr_actuator_ros.config import ConfigError, config_path
from mr_actuator_ros.control.impedance import JointImpedance
from mr_actuator_ros.experiments.offline import run_deployed
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.scenarios import get_scenario, is_impedance, load_scenarios


def test_the_law_is_a_spring_and_damper_about_a_moving_target():
    law = JointImpedance(8.0, 0.6, 0.1, 0.6, 0.5)
    assert law.target_rad(0.5) == pytest.approx(0.1 + 0.6)          # a quarter period
    assert law.torque_nm(0.5, 0.2, 1.0) == pytest.approx(8.0 * (0.7 - 0.2) - 0.6)
    assert law.torque_nm(0.0, 0.1, 0.0) == 0.0                        # on target, at rest
    q = np.array([0.0, 0.1])
    np.testing.assert_allclose(law.torque_nm(0.0, q, np.zeros(2)), [0.8, 0.0])   # lanes
    for bad in ({'stiffness_nm_rad': -1.0}, {'frequency_hz': 0.0}, {'damping_nm_s_rad': math.nan}):
        kw = dict(stiffness_nm_rad=1.0, damping_nm_s_rad=0.1, center_rad=0.0, amplitude_rad=0.1,
                  frequency_hz=1.0) | bad
        with pytest.raises(ValueError, match=next(iter(bad))):
            JointImpedance(**kw)


@pytest.fixture(scope='module')
def swing():
    return {c: run_deployed('2dof_free_swing', c, 'paper') for c in ('adaptive', 'pid')}


def test_the_arm_swings_inside_its_stops_on_the_laws_setpoints(swing):
    sc = get_scenario('2dof_free_swing')
    assert sc.plant_mode == 'free' and is_impedance(sc.reference)
    (lo1, hi1), (lo2, hi2) = load_plant_params().arm.joint_limits_rad
    for controller, r in swing.items():
        q = r.joint_position_rad[0]
        after = r.t_s >= sc.settle_s
        # joint 1 swings about its centre, most of the target's +-0.6 rad, each way
        assert q[after, 0].max() > 0.45 and q[after, 0].min() < -0.45, controller
        assert lo1 + 0.3 < q[:, 0].min() and q[:, 0].max() < hi1 - 0.3, controller
        assert lo2 + 0.3 < q[:, 1].min() and q[:, 1].max() < hi2 - 0.3, controller
        assert np.ptp(q[after, 1]) > 0.3, controller                  # joint 2 moves too
        # the setpoints are the law's, of each sample's state; the loops track them
        assert r.desired_nm.shape == r.measured_nm.shape
        assert 0.5 < np.abs(r.desired_nm[0, after]).max() < 3.0
        s = r.summary()
        assert s['rmse_nm'] < 0.12 and s['run_ok'], (controller, s['rmse_nm'])


def test_a_blocked_arm_has_no_impedance_and_the_bench_no_free_mode(tmp_path):
    text = config_path('scenarios.yaml').read_text()
    free = text[text.index('2dof_free_swing:'):]
    bad = tmp_path / 'scenarios.yaml'
    bad.write_text(free.replace('plant_mode: free', 'plant_mode: blocked'))
    with pytest.raises(ConfigError, match='impedance.*plant_mode: free'):
        load_scenarios(bad)
    bad.write_text(free.replace('plant_mode: free', 'plant_mode: floating'))
    with pytest.raises(ConfigError, match='plant_mode'):
        load_scenarios(bad)
    bench = text[text.index('1dof_multisine:'):text.index('1dof_multisine_250hz:')]
    bad.write_text(bench.replace('plant: bench', 'plant: bench\n  plant_mode: free', 1))
    with pytest.raises(ConfigError, match='only the arm has a free mode'):
        load_scenarios(bad)


def test_calibrate_first_needs_the_outputs_blocked():
    with pytest.raises(ValueError, match='blocked'):
        run_deployed('2dof_free_swing', 'adaptive', 'paper', duration_s=3.0,
                     calibrate_first={})
