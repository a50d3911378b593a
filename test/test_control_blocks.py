"""SetpointPrefilter, JointTorqueAllocator, trajectories, PID baseline, config loading."""
import numpy as np
import pytest

from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.control import (AllocatorParams, JointTorqueAllocator, PidController,
                                     PidGains, PidSettings, PrefilterParams, SetpointPrefilter,
                                     load_controller_params, trajectories)

from _control_helpers import carlson_like_curve

DT = 1e-3


def test_smooth_stream_passes_through_with_its_derivative():
    tr = trajectories.Sinusoid(6.0, 0.0, 5.0)
    t = np.arange(2000) * DT
    x, dx = tr(t)
    pf = SetpointPrefilter(PrefilterParams(2e4, 0.05, 0.03), DT, initial_nm=None)
    ys, dys = [], []
    for v in x:
        y, dy = pf.step(np.array([v]))
        ys.append(y[0])
        dys.append(dy[0])
    np.testing.assert_array_equal(np.array(ys), x)                 # sample by sample, unchanged
    assert np.max(np.abs(np.array(dys)[3:] - dx[3:])) < 2e-3 * np.max(np.abs(dx))


def test_step_becomes_smooth_transition_with_exact_derivative():
    pf = SetpointPrefilter(PrefilterParams(2e4, 0.05, 0.03), DT, initial_nm=0.0)
    x = np.r_[np.zeros(100), np.full(100, 4.0)]
    ys, dys = [], []
    for v in x:
        y, dy = pf.step(np.array([v]))
        ys.append(y[0])
        dys.append(dy[0])
    ys, dys = np.array(ys), np.array(dys)
    assert np.max(np.abs(np.diff(ys))) < 0.1 * 4.0                # no jump in the output
    assert ys[-1] == pytest.approx(4.0) and ys[99] == 0.0
    assert np.max(np.abs(dys)) < 1.9 * 4.0 / 0.03 * 1.01           # quintic peak 1.875*step/T: no
                                                                   # impulse
    # the derivative integrates to the output (exact derivative, not a finite difference of a jump)
    integ = np.cumsum((dys[1:] + dys[:-1]) / 2) * DT
    np.testing.assert_allclose(integ, ys[1:] - ys[0], atol=5e-3)


def test_allocator_joint1_split_and_joint2_clip():
    p = AllocatorParams(joint1_floor_nm=1.0, joint1_bias_nm=0.5, joint2_floor_nm=1.5)
    al = JointTorqueAllocator(p, spring_torque_nm=3.0, capacity_nm=[15.0, 15.0, 10.0], n=4)
    tau1 = np.array([-6.0, 0.0, 2.0, 6.0])
    dtau1 = np.array([3.0, -1.0, 0.5, 2.0])
    tau2 = np.array([0.0, -2.0, 1.0, -5.0])
    out, dout, clip = al.allocate(tau1, dtau1, tau2, np.ones(4))
    out, dout, clip = out.copy(), dout.copy(), clip.copy()
    np.testing.assert_allclose(out[:, 0] - out[:, 1], tau1, atol=1e-12)   # difference = joint
                                                                           # torque
    assert np.all(out[:, :2] >= 1.0)                                       # both engaged
    np.testing.assert_allclose(out[1, :2], [1.5, 1.5])                     # floor + bias at 0
    np.testing.assert_allclose(dout[:, 0] - dout[:, 1], dtau1, atol=1e-12)
    # exact derivative: finite difference of the split
    h = 1e-6
    o2, _, _ = al.allocate(tau1 + h * dtau1, dtau1, tau2, np.ones(4))
    np.testing.assert_allclose((o2[:, :2] - out[:, :2]) / h, dout[:, :2], rtol=1e-4, atol=1e-6)
    # joint 2: tau2 + spring, clipped (and reported) below the floor
    assert out[0, 2] == 3.0 and out[2, 2] == 4.0 and not clip[0, 2]
    assert out[3, 2] == 1.5 and dout[3, 2] == 0.0 and clip[3, 2]
    assert out[1, 2] == 1.5 and clip[1, 2]


def test_trajectories_exact_derivatives():
    t = np.linspace(0.0, 3.0, 3001)
    for tr in (trajectories.Sinusoid(2.0, 1.0, 1.7, 0.3), trajectories.MultiSine(30.0, 35.0),
               trajectories.Ramp(0.5, 2.5, -1.0, 3.0)):
        v, d = tr(t)
        h = 1e-5
        v2, _ = tr(t + h)
        v1, _ = tr(t - h)
        v = v1
        mask = np.ones_like(t, bool)
        if isinstance(tr, trajectories.Ramp):
            mask = (np.abs(t - 0.5) > 1e-3) & (np.abs(t - 2.5) > 1e-3)
        np.testing.assert_allclose(((v2 - v1) / (2 * h))[mask], d[mask], rtol=1e-5, atol=1e-5)
    ms = trajectories.MultiSine(30.0, 35.0)
    np.testing.assert_allclose(ms.frequencies_hz, np.linspace(0.75, 5.0, 10))
    st = trajectories.Steps((1.0, 2.0), (0.0, 3.0, -1.0))
    v, d = st(np.array([0.5, 1.5, 2.5]))
    np.testing.assert_array_equal(v, [0.0, 3.0, -1.0])
    np.testing.assert_array_equal(d, 0.0)


def test_pid_law_feedforward_and_antiwindup():
    curve = carlson_like_curve()
    s = PidSettings(derivative_filter_hz=1e6, feedforward=False, current_min_a=0.0)
    pid = PidController(PidGains(0.2, 100.0, 0.0), 3e-4, 2e-3, curve, DT, current_limit_a=3.0,
                        n=1, settings=s)
    i = pid.step(np.array([4.0]), np.array([20.0]), np.array([5.0]), np.array([0.0]))
    assert i[0] == pytest.approx(0.2 * 1.0)                       # P (integral enters next sample)
    i = pid.step(np.array([4.0]), np.array([20.0]), np.array([5.0]), np.array([0.0]))
    assert i[0] == pytest.approx(0.2 + 100.0 * 1.0 * DT)
    # saturation: a far demand, integrator must not wind up
    for _ in range(5000):
        pid.step(np.array([0.0]), np.array([20.0]), np.array([50.0]), np.array([0.0]))
    assert pid.saturated[0] and pid.integral_a[0] < 3.0 + 1e-9
    i = pid.step(np.array([5.0]), np.array([20.0]), np.array([5.0]), np.array([0.0]))   # e = 0
    assert i[0] < 3.0
    # feed-forward = eq. 12 with e = 0 at B_d from the inverted curve, with the prior
    s = PidSettings(derivative_filter_hz=100.0, feedforward=True, ff_v_hat=0.008,
                    ff_alpha=(0.0, 286.5), dtau_db_floor_frac=1e-9)
    pid = PidController(PidGains(0.0, 0.0, 0.0), 3e-4, 2e-3, curve, DT, 3.0, n=1, settings=s)
    td, tdd = 6.0, 40.0
    i = pid.step(np.array([td]), np.array([20.0]), np.array([td]), np.array([tdd]))
    tau_need = (td - 2e-3 * 20.0) / 3e-4
    bd = np.arctanh(tau_need / 48e3) / 1.6
    g = 48e3 * 1.6 / np.cosh(1.6 * bd) ** 2
    assert i[0] == pytest.approx(0.008 * (286.5 * bd + tdd / (3e-4 * g)), rel=2e-3)


def test_controller_config_loads_and_refuses_bad_values(tmp_path):
    cp = load_controller_params(plant='arm')
    assert cp.adaptive.a_per_s > 0 and len(cp.adaptive.alpha0) == cp.adaptive.m + 1
    assert load_controller_params(plant='bench').allocator is None
    from mr_actuator_ros.config import config_path
    text = config_path('controller.yaml').read_text()
    bad = tmp_path / 'c.yaml'
    bad.write_text(text.replace('a_per_s: 1500.0', 'a_per_s: .nan', 1))
    with pytest.raises(ConfigError, match=r'arm\.adaptive\.a_per_s'):
        load_controller_params(bad, plant='arm')
    bad.write_text(text.replace('    kappa: 3000.0', '    kappa_typo: 3000.0', 1))
    with pytest.raises(ConfigError, match=r'arm\.adaptive\.kappa: missing'):
        load_controller_params(bad, plant='arm')
    bad.write_text(text.replace('joint1_floor_nm: 1.0', 'joint1_floor_nm: -1.0', 1))
    with pytest.raises(ConfigError, match=r'arm\.allocator\.joint1_floor_nm'):
        load_controller_params(bad, plant='arm')
