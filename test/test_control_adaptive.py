"""The adaptive controller against the paper's equations (eq. 6, 11, 12, 14, 15, 16) by hand, and
its documented additions: regularised 1/g, saturation without wind-up, robust modification,
sgn(theta) from a step."""
import numpy as np
import pytest

from mr_actuator_ros.control import AdaptiveController, AdaptiveParams, RobustParams

from _control_helpers import carlson_like_curve, linear_curve

P1, P2, DT = 3.0e-4, 2.0e-3, 1.0e-3


def params(**kw):
    base = dict(a_per_s=200.0, nu=2e-7, kappa=50.0, m=2, v_hat0=0.0067, alpha0=(1.0, 300.0, -20.0),
                theta_sign='+1', dtau_db_floor_frac=1e-9, omega_dot_filter_hz=1e6,
                current_min_a=-5.0, robust=RobustParams(enabled=False))
    base.update(kw)
    return AdaptiveParams(**base)


def paper_sample(b, w, wdot, td, tdd, v, alpha, a, nu, kappa, sgn=1.0):
    """Eq. 6, 11, 12, 14, 15, 16 written out with the linear curve tau = 40e3*B (B < 1 T)."""
    tau, g = 40e3 * b, 40e3
    t_hat = P1 * tau + P2 * w                                    # eq. 6
    e = td - t_hat
    h = sum(al * b ** k for k, al in enumerate(alpha))           # eq. 11
    i = (P1 * (1.0 / v) * g) ** -1 * (tdd - P2 * wdot + a * e + P1 * h * g)   # eq. 12
    uc = tdd - P2 * wdot + P1 * h * g + a * e                    # eq. 14
    v_next = v + DT * sgn * nu * uc * e                          # eq. 15
    alpha_next = [al + DT * P1 * g * kappa * e * b ** k for k, al in enumerate(alpha)]  # eq. 16
    return t_hat, e, i, v_next, np.array(alpha_next)


def test_matches_paper_equations_on_hand_computed_samples():
    p = params()
    ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, n=2, current_limit_a=100.0)
    v = np.full(2, p.v_hat0)
    alpha = np.tile(np.array(p.alpha0), (2, 1))
    samples = [  # (B, omega, T_d, dT_d/dt) for two lanes, three samples
        ([0.50, 0.20], [20.0, 20.0], [7.0, 1.0], [10.0, -3.0]),
        ([0.52, 0.21], [20.0, 20.0], [7.1, 1.2], [12.0, 5.0]),
        ([0.55, 0.19], [20.5, 19.0], [7.3, 1.1], [15.0, 0.0]),
    ]
    w_prev = np.array(samples[0][1])
    for b, w, td, tdd in samples:
        b, w, td, tdd = map(np.array, (b, w, td, tdd))
        wdot = (w - w_prev) / DT          # filter cut-off >> sample rate: plain difference
        i = ctl.step(b, w, td, tdd).copy()
        for j in range(2):
            t_hat, e, i_ref, v_next, a_next = paper_sample(b[j], w[j], wdot[j], td[j], tdd[j],
                                                           v[j], alpha[j], p.a_per_s, p.nu,
                                                           p.kappa)
            assert ctl.estimate_nm[j] == pytest.approx(t_hat, rel=1e-12)
            assert ctl.error_nm[j] == pytest.approx(e, rel=1e-12, abs=1e-12)
            assert i[j] == pytest.approx(i_ref, rel=1e-6)
            assert ctl.v_hat[j] == pytest.approx(v_next, rel=1e-12)
            np.testing.assert_allclose(ctl.alpha[j], a_next, rtol=1e-12)
            v[j], alpha[j] = v_next, a_next
        w_prev = w
    assert not ctl.saturated.any()


def test_negative_theta_sign_flips_eq15():
    p = params(theta_sign='-1', v_hat0=0.0067)
    ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, current_limit_a=100.0)
    ctl.step(np.array([0.5]), np.array([20.0]), np.array([7.0]), np.array([10.0]))
    *_, v_next, _ = paper_sample(0.5, 20.0, 0.0, 7.0, 10.0, 0.0067, p.alpha0, p.a_per_s, p.nu,
                                 p.kappa, sgn=-1.0)
    assert ctl.v_hat[0] == pytest.approx(v_next, rel=1e-12)


def test_regularised_inverse_stays_bounded_where_dtau_db_vanishes():
    # curve flat beyond 1 T (g = 0): command finite, bounded by the floor delta
    from _control_helpers import TableCurve
    flat = TableCurve([0.0, 1.0, 2.0], [0.0, 40e3, 40e3], [40e3, 0.0, 0.0])
    p = params(dtau_db_floor_frac=0.05, alpha0=(0.0, 0.0, 0.0))
    ctl = AdaptiveController(p, P1, P2, flat, DT, current_limit_a=1e6)
    i = ctl.step(np.array([1.5]), np.array([0.0]), np.array([13.0]), np.array([0.0]))
    delta = 0.05 * 40e3
    expect = p.v_hat0 * (p.a_per_s * (13.0 - P1 * 40e3)) / (P1 * delta)
    assert np.isfinite(i[0]) and i[0] == pytest.approx(expect, rel=1e-9)


def test_saturation_freezes_adaptation_and_recovers_without_windup():
    p = params(robust=RobustParams(enabled=False))
    ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, current_limit_a=1.0)
    v0, a0 = ctl.v_hat.copy(), ctl.alpha.copy()
    for _ in range(2000):   # a demand it can never reach with 1 A: stays saturated
        i = ctl.step(np.array([0.3]), np.array([20.0]), np.array([14.0]), np.array([0.0]))
        assert i[0] == pytest.approx(1.0) and ctl.saturated[0]
    np.testing.assert_array_equal(ctl.v_hat, v0)
    np.testing.assert_array_equal(ctl.alpha, a0)
    # demand reachable again: the very next command is unsaturated (nothing wound up)
    ctl.step(np.array([0.3]), np.array([20.0]), np.array([3.64]), np.array([0.0]))
    assert not ctl.saturated[0] and 0.0 < ctl.current_a[0] < 1.0


def test_directional_mode_keeps_only_updates_leaving_saturation():
    """Saturated high, both modes: an error that would raise the command further moves nothing;
    an error that would bring it back inside moves alpha in 'directional' only ('freeze' keeps
    everything)."""
    def run(mode, demand_offset_nm, steps=200):
        p = params(saturation_adaptation=mode)
        ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, current_limit_a=0.5)
        b, w = np.array([0.3]), np.array([20.0])
        ctl.step(b, w, np.array([0.0]), np.array([0.0]))
        a0, v0 = ctl.alpha.copy(), ctl.v_hat.copy()
        sat = True
        for _ in range(steps):
            # a steep demand ramp saturates the command high whatever the sign of the error
            ctl.step(b, w, ctl.estimate_nm + demand_offset_nm, np.array([1.0e5]))
            sat &= bool(ctl.saturated[0]) and ctl.current_a[0] == pytest.approx(0.5)
        return sat, ctl.alpha - a0, ctl.v_hat - v0, p

    for mode in ('freeze', 'directional'):
        sat, da, dv, p = run(mode, +0.5)           # e > 0: eq. 15/16 would raise the command
        assert sat, mode
        h = sum(d * 0.3 ** k for k, d in enumerate(da[0]))
        assert h <= 1e-12 and abs(dv[0]) <= 1e-15, (mode, da, dv)
    sat, da_f, dv_f, _ = run('freeze', -0.5)       # e < 0: this update brings it back inside
    assert sat and np.all(da_f == 0.0) and np.all(dv_f == 0.0)
    sat, da_d, _, _ = run('directional', -0.5)
    assert sat and sum(d * 0.3 ** k for k, d in enumerate(da_d[0])) < -1e-9, da_d


def test_projection_sigma_and_deadzone():
    rob = RobustParams(enabled=True, projection=True, v_hat_min=0.006, v_hat_max=0.0068,
                       alpha_abs_max=(2.0, 310.0, 25.0), sigma_per_s=0.0, deadzone_nm=0.0)
    ctl = AdaptiveController(params(robust=rob, nu=1e-3, kappa=1e4), P1, P2, linear_curve(), DT,
                             current_limit_a=1e6)
    for _ in range(200):
        ctl.step(np.array([0.5]), np.array([20.0]), np.array([9.0]), np.array([0.0]))
    assert 0.006 <= ctl.v_hat[0] <= 0.0068
    assert np.all(np.abs(ctl.alpha[0]) <= np.array([2.0, 310.0, 25.0]) + 1e-12)
    # dead zone: |e| below it -> parameters do not move
    rob_dz = RobustParams(enabled=True, projection=False, deadzone_nm=0.5)
    ctl = AdaptiveController(params(robust=rob_dz), P1, P2, linear_curve(), DT,
                             current_limit_a=1e6)
    ctl.step(np.array([0.5]), np.array([20.0]), np.array([6.3]), np.array([0.0]))   # e = 0.26
    assert ctl.v_hat[0] == 0.0067 and np.all(ctl.alpha[0] == np.array(params().alpha0))
    # sigma: with e = 0 the parameters leak back toward the prior
    rob_s = RobustParams(enabled=True, projection=False, sigma_per_s=10.0)
    ctl = AdaptiveController(params(robust=rob_s), P1, P2, linear_curve(), DT, current_limit_a=1e6)
    ctl.alpha[0, 1] = 400.0
    ctl.step(np.array([0.5]), np.array([0.0]), np.array([6.0]), np.array([0.0]))      # e = 0
    assert ctl.alpha[0, 1] == pytest.approx(400.0 - DT * 10.0 * 100.0)


def test_theta_sign_from_a_step_probe():
    """Footnote 2: sgn(theta) from a step of current; here a toy circuit
    dB/dt = theta*i - B/tau."""
    for theta in (+150.0, -150.0):
        p = params(theta_sign='step', probe_current_a=0.5, probe_s=0.01)
        ctl = AdaptiveController(p, P1, P2, linear_curve(), DT, current_limit_a=3.0)
        b = np.zeros(1)
        i = np.zeros(1)
        for k in range(30):
            i = ctl.step(b, np.array([20.0]), np.array([2.0]), np.array([0.0]))
            b = b + DT * (theta * i - b / 0.003)
            if k < 9:
                assert i[0] == pytest.approx(0.5) and ctl.probing[0]
        assert not ctl.probing[0]
        assert ctl.theta_sign[0] == np.sign(theta)
        assert np.sign(ctl.v_hat[0]) == np.sign(theta)


def toy_plant_run(ctl, duration_s, seed=0, noise_t=0.0, hyst=True):
    """eq. 6 circuit with a hysteresis the controller does not know:
    dB/dt = theta*i - (h1*B + h3*B^3 + hc*tanh(dB/dt / 5)) / lam   (rate-dependent coercive term),
    tau_true = 1.03*tau_ds; returns per-sample (t, T_d, T_true)."""
    rng = np.random.default_rng(seed)
    curve = carlson_like_curve()
    theta, lam, h1, h3, hc = 150.0, 50.0, 17000.0, 4000.0, 900.0 if hyst else 0.0
    n = int(round(duration_s / DT))
    t = np.arange(n) * DT
    td = 6.0 + 4.0 * np.sin(2 * np.pi * 2.0 * t)
    tdd = 4.0 * 2 * np.pi * 2.0 * np.cos(2 * np.pi * 2.0 * t)
    b, bdot, cur = 0.0, 0.0, 0.0
    out = np.empty(n)
    w = np.array([20.0])
    for k in range(n):
        meas = np.array([b + noise_t * rng.standard_normal()])
        i = ctl.step(meas, w, td[k:k + 1], tdd[k:k + 1])[0]
        for _ in range(10):   # substeps; first-order amplifier 500 Hz
            cur += (i - cur) * (1 - np.exp(-2 * np.pi * 500 * DT / 10))
            bdot = theta * cur - (h1 * b + h3 * b ** 3 + hc * np.tanh(bdot / 5.0)) / lam
            b += bdot * DT / 10
        out[k] = 1.03 * P1 * curve.tau_y(b) + P2 * 20.0
    return t, td, out


def toy_params(**kw):
    base = dict(a_per_s=150.0, nu=2e-8, kappa=10.0, m=3, v_hat0=1.4 / 150.0,
                alpha0=(0.0, 200.0, 0.0, 0.0), dtau_db_floor_frac=0.02, omega_dot_filter_hz=20.0,
                current_min_a=-3.0, robust=RobustParams(enabled=True, projection=True,
                                                        v_hat_min=1e-3, v_hat_max=0.05,
                                                        alpha_abs_max=(200.0, 2000.0, 2000.0,
                                                                       2000.0),
                                                        sigma_per_s=0.0, deadzone_nm=0.0))
    base.update(kw)
    return AdaptiveParams(**base)


def test_adaptation_reduces_error_over_time_on_unknown_hysteresis():
    curve = carlson_like_curve()
    ctl = AdaptiveController(toy_params(), P1, P2, curve, DT, current_limit_a=3.0)
    t, td, tt = toy_plant_run(ctl, 6.0)
    err = td - tt
    early = np.sqrt(np.mean(err[(t > 0.2) & (t < 1.2)] ** 2))
    late = np.sqrt(np.mean(err[t > 5.0] ** 2))
    assert late < 0.7 * early
    # against the same controller with adaptation off (nu = kappa = 0)
    fixed = AdaptiveController(toy_params(nu=0.0, kappa=0.0), P1, P2, curve, DT,
                               current_limit_a=3.0)
    t, td, tt = toy_plant_run(fixed, 6.0)
    late_fixed = np.sqrt(np.mean((td - tt)[t > 5.0] ** 2))
    assert late < 0.3 * late_fixed
