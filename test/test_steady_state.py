"""The adaptive loop at steady state (issue 35): the sigma-modification of eq. 15-16 as written,
the same in the arm loop's kernel as in the controller's, its default off; a long run's first
part is the short run; the study's steady-state keys; the adaptation report's variants. The
figures are in docs/steady_state.md; the long runs under the ``long`` marker."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from mr_actuator_ros.config import ConfigError, config_path
from mr_actuator_ros.control import (AdaptiveController, AdaptiveParams, RobustParams,
                                     load_controller_params)
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.experiments import study as S
from mr_actuator_ros.experiments.adaptation import (NARROW_LOOP_K, adaptation_run, narrow_loop,
                                                    noiseless, settled_at, true_calibration)
from mr_actuator_ros.experiments.offline import run_deployed, with_sigma
from mr_actuator_ros.model import ArmPlant, clutch_slip, load_plant_params
from mr_actuator_ros.scenarios import get_scenario

from _control_helpers import linear_curve

P1, P2, DT = 3.0e-4, 2.0e-3, 1.0e-3


def test_sigma_modification_is_eq_15_16_plus_the_leak_toward_the_prior():
    """One sample by hand: dv/dt = sgn*nu*u_c*e - sigma*(v - v0) (eq. 15), d alpha_i/dt =
    p1*g*kappa*e*B^i - sigma*(alpha_i - alpha0_i) (eq. 16), forward Euler."""
    sigma, v0, alpha0 = 2.0, 0.0067, (1.0, 300.0, -20.0)
    p = AdaptiveParams(a_per_s=200.0, nu=2e-7, kappa=50.0, m=2, v_hat0=v0, alpha0=alpha0,
                       dtau_db_floor_frac=1e-9, omega_dot_filter_hz=1e6, current_min_a=-5.0,
                       robust=RobustParams(enabled=True, projection=False, sigma_per_s=sigma))
    ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, current_limit_a=1e6)
    ctl.v_hat[0], ctl.alpha[0] = 0.0070, np.array([3.0, 280.0, -10.0])
    v, al = 0.0070, np.array([3.0, 280.0, -10.0])
    b, w, td, tdd = 0.4, 20.0, 5.5, 30.0
    ctl.step(np.array([b]), np.array([w]), np.array([td]), np.array([tdd]))
    g = 40e3                                              # the linear curve's slope, Pa/T
    e = td - (P1 * 40e3 * b + P2 * w)                     # eq. 6
    h = sum(a * b ** k for k, a in enumerate(al))         # eq. 11
    uc = tdd + 200.0 * e + P1 * h * g                     # eq. 14 (d omega/dt = 0: first sample)
    v_next = v + DT * (2e-7 * uc * e - sigma * (v - v0))
    a_next = al + DT * (P1 * g * 50.0 * e * b ** np.arange(3) - sigma * (al - alpha0))
    assert ctl.v_hat[0] == pytest.approx(v_next, rel=1e-12)
    np.testing.assert_allclose(ctl.alpha[0], a_next, rtol=1e-12)


def _arm_run(cp, steps=600):
    """The arm loop (adaptive_loop_kernel) on the offline arm, and beside it the controller's
    own kernel (AdaptiveController.step) fed what the loop's front gave its law."""
    pp = load_plant_params()
    sc = get_scenario('2dof_sine_5hz')
    plant = ArmPlant(pp.arm, n=1, seed=0, mode='blocked')
    loop = ArmTorqueLoop('adaptive', pp.arm, cp, pp.arm.dt_s)
    c = pp.arm.clutches
    ref = AdaptiveController(cp.adaptive, [x.p1_m3 for x in c], [x.p2_nm_s for x in c],
                             c[0].fluid_datasheet, pp.arm.dt_s, n=3,
                             current_limit_a=[x.current_limit_a for x in c])
    sp = np.zeros((1, 2))
    for k in range(steps):
        sp[0, 0] = float(sc.reference(k * pp.arm.dt_s)[0])
        m = plant.measure()
        slip = clutch_slip(m.motor_vel_rad_s, m.joint_vel_rad_s)
        i = loop.step(sp, m.field_t, slip, m.load_cell_nm).copy()
        i_ref = ref.step(np.abs(m.field_t[0]), slip[0], loop.clutch_des_nm[0].copy(),
                         loop.allocator.torque_dot_nm_s[0].copy()).copy()
        assert np.array_equal(i[0], i_ref), k
        plant.step(i)
    v, a = loop.parameters
    assert np.array_equal(v[0], ref.v_hat) and np.array_equal(a[0], ref.alpha)
    return v[0].copy(), a[0].copy()


def test_sigma_in_the_arm_loop_kernel_is_the_controllers_bit_for_bit_and_off_by_default():
    cp = load_controller_params(plant='arm')
    assert cp.adaptive.robust.sigma_per_s == 0.0          # the default: no leak
    v0, a0 = _arm_run(cp)
    v1, a1 = _arm_run(with_sigma(cp, 0.0))
    assert np.array_equal(v0, v1) and np.array_equal(a0, a1)
    v2, a2 = _arm_run(with_sigma(cp, 5.0))
    prior = np.array(cp.adaptive.alpha0)
    # the leak pulls toward the prior: closer than without it
    assert np.abs(a2 - prior).sum() < np.abs(a0 - prior).sum()
    with pytest.raises(ValueError, match='sigma_per_s'):
        with_sigma(cp, -1.0)


def test_a_long_runs_first_part_is_the_short_run():
    short = run_deployed('2dof_sine_5hz', 'adaptive', duration_s=5.0)
    long = run_deployed('2dof_sine_5hz', 'adaptive', duration_s=6.0)
    a, b = short.summary(), long.until(5.0).summary()
    for key in ('rmse_nm', 'rmse_true_nm', 'bias_nm', 'dynamic_rms_nm', 'max_abs_current_a',
                'saturated_fraction', 'duration_s'):
        assert a[key] == b[key], key
    # scored from a later time on: the window's own samples
    s = long.summary(from_s=5.0)
    win = long.t_s >= 5.0
    err = long.measured_nm[0, win] - long.desired_nm[win]
    assert s['rmse_nm'] == pytest.approx(np.sqrt(np.mean(err ** 2)), rel=1e-12)
    assert s['settle_s'] == 5.0


def test_the_studys_steady_state_keys(tmp_path):
    def variant(edit):
        doc = yaml.safe_load(config_path('study.yaml').read_text())
        edit(doc)
        p = tmp_path / 'study.yaml'
        p.write_text(yaml.safe_dump(doc))
        return p
    spec = S.load_study_spec()
    assert spec.steady_state is None and spec.adaptive_sigma_per_s is None
    assert spec.row_names() == list(spec.scenarios)
    spec = S.load_study_spec(variant(lambda d: d.update(
        steady_state={'duration_s': 180.0, 'from_s': 60.0}, adaptive_sigma_per_s=0.1)))
    assert spec.steady_state == (180.0, 60.0) and spec.adaptive_sigma_per_s == 0.1
    assert spec.row_names()[:2] == [spec.scenarios[0], spec.scenarios[0] + S.STEADY]
    for edit, key in (
            (lambda d: d.update(steady_state={'duration_s': 50.0, 'from_s': 60.0}),
             'steady_state.duration_s'),
            (lambda d: d.update(steady_state={'duration_s': 180.0, 'from_s': 2.0}),
             'steady_state.from_s'),
            (lambda d: d.update(steady_state={'duration_s': 180.0, 'from_s': 60.0, 'x': 1}),
             'steady_state.x'),
            (lambda d: d.update(adaptive_sigma_per_s=-0.1), 'adaptive_sigma_per_s')):
        with pytest.raises(ConfigError, match=key.replace('.', r'\.')):
            S.load_study_spec(variant(edit))


def test_the_reports_variants_remove_what_they_say():
    pp = load_plant_params()
    cal = true_calibration('arm', pp)
    for c in pp.arm.clutches:
        cc = cal.clutches[c.name]
        assert cc.hall_zero_t == c.hall_offset_t
        b = np.linspace(0.0, 1.0, 101)
        np.testing.assert_array_equal(cc.curve().tau_y(b), np.interp(b, *c.fluid_true.table()[:2]))
    q = noiseless(pp)
    assert q.arm.hall.noise_std_t == 0 and q.arm.load_cell.noise_std_nm == 0
    assert q.bench.hall.noise_std_t == 0 and q.bench.load_cell.noise_std_nm == 0
    assert q.arm.hall.quantum_t == pp.arm.hall.quantum_t          # the ADC stays
    nl = narrow_loop(pp)
    for c, c0 in zip(nl.arm.clutches + (nl.bench.clutch,), pp.arm.clutches + (pp.bench.clutch,)):
        assert c.k_a_m == NARROW_LOOP_K * c0.k_a_m and c.ms_a_m == c0.ms_a_m
    # the settling rule: settled where every later window's change is below the threshold
    t = np.arange(6.0) * 10
    v = np.full((6, 1), 0.008)
    a = np.array([[[0.0, 300.0]], [[50.0, 200.0]], [[51.0, 199.0]], [[60.0, 180.0]],
                  [[60.1, 180.0]], [[60.2, 179.9]]])
    when, change = settled_at(t, v, a, 0.008, (0.0, 286.5), threshold=0.01)
    assert when == 30.0 and change.shape == (5,)


@pytest.mark.long          # two 120 s runs of the arm at 1 kHz and their PID: ~60 s
def test_the_walk_at_1hz_follows_the_laws_structure_and_sigma_holds_it():
    """The finding of docs/steady_state.md on 2dof_sine_1hz: the paper's plain law walks alpha_0
    up and alpha_1 down for as long as it runs, with the true curve and no sensor noise too (no
    curve error, no noise: what is left is the law's structure); the tracking error grows with
    it. The sigma-modification holds the parameters near the prior."""
    plain = adaptation_run('2dof_sine_1hz', 'true_curve_no_noise', 'paper', duration_s=120.0,
                           window_s=20.0, with_pid=False)
    w = plain['windows']
    a0 = [x['alpha_mean']['joint1_pos'][0] for x in w]
    a1 = [x['alpha_mean']['joint1_pos'][1] for x in w]
    assert all(np.diff(a0[1:]) > 0) and all(np.diff(a1[1:]) < 0), (a0, a1)
    assert w[-1]['adaptive_rmse_nm'] > 1.2 * w[1]['adaptive_rmse_nm']
    assert plain['settle_rule']['settled_at_s'] is None
    sig = adaptation_run('2dof_sine_1hz', 'true_curve_no_noise', 'sigma', sigma_per_s=0.1,
                         duration_s=120.0, window_s=20.0, with_pid=False)
    a1s = sig['windows'][-1]['alpha_mean']['joint1_pos'][1]
    assert abs(a1s - 286.5) < 0.5 * abs(a1[-1] - 286.5)
