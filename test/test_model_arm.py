"""The 2-DOF arm and the 1-DOF bench: torque signs, joint torques, sensors, free dynamics,
determinism and integration convergence."""
import dataclasses

import numpy as np
import pytest

from mr_actuator_ros.model import (CLUTCHES, ArmPlant, BenchPlant, clutch_slip,
                                   kinetic_energy_j, load_plant_params)


@pytest.fixture(scope='module')
def params():
    return load_plant_params()


def run(plant, cmds):
    tr = []
    for c in cmds:
        plant.step(c)
        tr.append(plant.truth())
    return tr


def test_clutch_slip_frames():
    w = clutch_slip(20.0, np.array([[1.0, -2.0]]))
    assert w.shape == (1, 3)
    np.testing.assert_allclose(w, [[19.0, 21.0, 22.0]])


def test_torque_sign_follows_slip(params):
    out = {}
    for w in (-20.0, -0.05, 0.0, 0.05, 20.0):
        arm = dataclasses.replace(params.arm, motor_speed_rad_s=w)
        p = ArmPlant(arm, n=1, seed=0)
        run(p, [np.full(3, 2.0)] * 300)
        out[w] = p.truth().clutch_torque_nm[0]
    assert np.all(out[20.0] > 1.0) and np.all(out[-20.0] < -1.0)
    np.testing.assert_allclose(out[-20.0], -out[20.0], rtol=1e-9)
    # zero motor speed: only the held outputs' tiny ringing (deflection rate, ~1e-6 rad/s) slips
    np.testing.assert_allclose(out[0.0], 0.0, atol=1e-9)
    assert np.all(out[0.05] > 0) and np.all(out[-0.05] < 0)
    assert np.all(out[0.05] < out[20.0])            # smooth sign near zero slip


def test_blocked_joint_torques_and_load_cells(params):
    p = ArmPlant(params.arm, n=1, seed=3, mode='blocked')
    rng = np.random.default_rng(1)
    lc, lct = [], []
    kt = params.arm.load_cell.stiffness_nm_rad
    q0 = np.array(params.arm.initial_joint_pos_rad)
    for s in range(2000):
        p.step(rng.uniform(0.0, 3.0, 3) if s % 200 == 0 else p._cmd)
        tr = p.truth()
        T = tr.clutch_torque_nm[0]
        np.testing.assert_allclose(tr.joint_torque_nm[0, 0], T[0] - T[1], atol=1e-12)
        np.testing.assert_allclose(tr.joint_torque_nm[0, 1], T[2] - params.arm.spring_torque_nm,
                                   atol=1e-12)
        m = p.measure()
        # the encoders see the held angle plus the load cells' deflection K^-1 * (spring torque)
        np.testing.assert_allclose(m.joint_pos_rad[0] - q0, tr.load_cell_torque_nm[0] / kt,
                                   rtol=1e-9, atol=1e-15)
        assert np.all(np.abs(m.joint_pos_rad[0] - q0) < 1e-3)
        assert np.all(np.abs(m.joint_vel_rad_s[0]) < 0.2)
        lc.append(m.load_cell_nm[0])
        lct.append(tr.load_cell_torque_nm[0])
    err = np.array(lc) - np.array(lct)
    sd = p.load_cell_noise_std_nm()
    assert abs(err.mean()) < 4 * sd / np.sqrt(err.shape[0])
    assert 0.8 * sd < err.std() < 1.2 * sd


def _peaks(x):
    """Indices of the local maxima of x."""
    return np.where((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1


def _ring(t, x):
    """(damped frequency Hz, decay rate 1/s) of a free oscillation x(t) about 0."""
    up = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    tz = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    f = (len(tz) - 1) / (tz[-1] - tz[0])
    pk = _peaks(x)
    pk = pk[x[pk] > 0]
    slope = np.polyfit(t[pk], np.log(x[pk]), 1)[0]
    return f, -slope


def test_blocked_output_rings_on_the_load_cell_at_the_predicted_mode(params):
    """A joint-1 torque step: the arm (whole arm about joint 1, joint 2 held) rings on the stiff
    load cell at the mass matrix's first mode, sqrt(k_t/J) with the joint-2 coupling, decaying
    at zeta*omega; at rest the load cell reads the clutch torque tau_joint."""
    arm = dataclasses.replace(params.arm, dt_s=1e-4, substep_s=1e-4)   # sample the ringing
    p = ArmPlant(arm, n=1, seed=0, mode='blocked')
    mnt = p.mounts[0]
    kt = arm.load_cell.stiffness_nm_rad
    j11 = mnt.m[0, 0]
    assert (abs(np.sqrt(kt / j11) / (2 * np.pi) - mnt.frequencies_hz[0]) <
            0.05 * mnt.frequencies_hz[0])
    assert (50.0 < mnt.frequencies_hz[0] < 150.0 and
            mnt.frequencies_hz[1] > 2 * mnt.frequencies_hz[0])
    t, eta, lct, tauj = [], [], [], []
    for _k in range(5000):
        p.step([2.0, 0.0, 0.0])
        tr = p.truth()
        t.append(p.t)
        d_dyn = (tr.load_cell_torque_nm[0] - tr.joint_torque_nm[0]) / kt   # about the static d
        eta.append(mnt.modes.T @ mnt.m @ d_dyn)                            # modal coordinates
        lct.append(tr.load_cell_torque_nm[0])
        tauj.append(tr.joint_torque_nm[0])
    t, eta, lct, tauj = map(np.array, (t, eta, lct, tauj))
    w1, z = mnt.omega_rad_s[0], arm.blocked_damping_ratio
    win = (t > 0.05) & (t < 0.3)                   # torque settled (magnetic lag ~ms), ringing on
    f, decay = _ring(t[win], eta[win, 0])
    assert f == pytest.approx(w1 * np.sqrt(1 - z * z) / (2 * np.pi), rel=0.01)
    assert decay == pytest.approx(z * w1, rel=0.1)
    assert np.max(np.abs(lct[win, 0] - tauj[win, 0])) > 0.1       # really rings (N*m)
    # static: the load cell reads tau_joint (joint 1 and joint 2) once the ringing has decayed
    np.testing.assert_allclose(lct[-1], tauj[-1], atol=2e-3 * np.abs(tauj[-1]).max())


def test_blocked_second_mode_and_bench_mode(params):
    """Free decay from a deflection along each mode shape (arm mode 2; the bench's single
    mode): frequency and decay as predicted by sqrt(k_t/J) and zeta."""
    arm = dataclasses.replace(params.arm, dt_s=2e-5, substep_s=2e-5)
    p = ArmPlant(arm, n=1, seed=0, mode='blocked')
    mnt = p.mounts[0]
    kt = arm.load_cell.stiffness_nm_rad
    d0 = p._dq[0].copy()
    p._dq[0] = d0 + 1e-5 * mnt.modes[:, 1] / np.abs(mnt.modes[:, 1]).max()
    t, eta = [], []
    for _k in range(1500):
        p.step([0.0, 0.0, 0.0])
        tr = p.truth()
        t.append(p.t)
        eta.append((mnt.modes.T @ mnt.m @
                    ((tr.load_cell_torque_nm[0] - tr.joint_torque_nm[0]) / kt))[1])
    f, decay = _ring(np.array(t), np.array(eta))
    w2, z = mnt.omega_rad_s[1], arm.blocked_damping_ratio
    assert f == pytest.approx(w2 * np.sqrt(1 - z * z) / (2 * np.pi), rel=0.01)
    assert decay == pytest.approx(z * w2, rel=0.1)
    # bench: one output inertia on k_t, static reading = clutch torque
    bp = dataclasses.replace(params.bench, dt_s=2e-5, substep_s=2e-5)
    b = BenchPlant(bp, n=1, seed=0)
    ktb = bp.load_cell.stiffness_nm_rad
    assert b.mode_frequencies_hz()[0] == pytest.approx(
        np.sqrt(ktb / bp.output_inertia_kg_m2) / (2 * np.pi), rel=1e-9)
    for _ in range(2500):                          # 50 ms at 1 A: torque settled, at rest
        b.step([[1.0]])
    tr = b.truth()
    np.testing.assert_allclose(tr.load_cell_torque_nm, tr.joint_torque_nm, rtol=1e-3)
    b._dq[0, 0] += 1e-6                            # then a small deflection, released
    t, x = [], []
    for _k in range(1000):
        b.step([[1.0]])
        tr = b.truth()
        t.append(b.t)
        x.append(tr.load_cell_torque_nm[0, 0] - tr.joint_torque_nm[0, 0])
    f, decay = _ring(np.array(t), np.array(x))
    wb = np.sqrt(ktb / bp.output_inertia_kg_m2)
    assert f == pytest.approx(wb * np.sqrt(1 - bp.blocked_damping_ratio ** 2) / (2 * np.pi),
                              rel=0.01)
    assert decay == pytest.approx(bp.blocked_damping_ratio * wb, rel=0.1)


def test_hall_reads_field_with_offset_noise_quantisation(params):
    p = ArmPlant(params.arm, n=64, seed=5)
    run(p, [np.array([1.0, 2.0, 0.5])] * 300)
    b = p.truth().field_t
    h = p.measure().field_t
    q = params.arm.hall.quantum_t
    np.testing.assert_allclose(h / q, np.round(h / q), atol=1e-6)
    offs = np.array([c.hall_offset_t for c in params.arm.clutches])
    err = h - b - offs
    sd = p.hall_noise_std_t()
    assert sd.shape == (3,)
    assert np.all(np.abs(err.mean(axis=0)) < 5 * sd / 8)
    assert np.all((err.std(axis=0) > 0.6 * sd) & (err.std(axis=0) < 1.4 * sd))


def test_deterministic_for_seed(params):
    def go(seed):
        p = ArmPlant(params.arm, n=4, seed=seed, mode='free')
        rng = np.random.default_rng(0)
        for _ in range(300):
            p.step(rng.uniform(0, 2.0, (4, 3)))
        m = p.measure()
        return np.concatenate([m.field_t.ravel(), m.load_cell_nm.ravel(), m.joint_pos_rad.ravel()])
    a, b, c = go(7), go(7), go(8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_batch_equals_single(params):
    cmds = np.random.default_rng(2).uniform(0, 3.0, (200, 3, 3))
    pb = ArmPlant(params.arm, n=3, seed=0, mode='free')
    for c in cmds:
        pb.step(c)
    for k in range(3):
        ps = ArmPlant(params.arm, n=1, seed=0, mode='free')
        for c in cmds:
            ps.step(c[k:k + 1])
        np.testing.assert_allclose(ps.truth().clutch_torque_nm[0], pb.truth().clutch_torque_nm[k],
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ps.measure().joint_pos_rad[0], pb.measure().joint_pos_rad[k],
                                   rtol=1e-12, atol=1e-12)


def _torque_trace(arm, mode):
    """5 Hz antagonistic drive of joint 1 and a step on joint 2. In free mode the drive is kept
    away from clutch lock-up (slip -> 0) and the stops: those are events whose timing, not the
    integration, dominates a trajectory comparison."""
    p = ArmPlant(arm, n=1, seed=0, mode=mode)
    out = []
    dt = arm.dt_s
    for k in range(600):
        t = (k + 1) * dt
        s = np.sin(2 * np.pi * 5.0 * t)
        if mode == 'free':
            p.step([1.0 + 0.3 * s, 1.0 - 0.3 * s, 0.9])
        else:
            p.step([1.5 + 1.5 * s, 1.5 - 1.2 * s, 2.5 * (t > 0.1)])
        out.append(p.truth().clutch_torque_nm[0])
    return np.array(out)


@pytest.mark.parametrize('mode', ['blocked', 'free'])
def test_halving_substeps_changes_torque_less_than_1pct(params, mode):
    arm = params.arm
    a = _torque_trace(arm, mode)
    b = _torque_trace(dataclasses.replace(arm, substep_s=arm.substep_s / 2), mode)
    scale = np.abs(a).max(axis=0)
    assert np.all(np.abs(a - b).max(axis=0) < 0.01 * scale)


def test_free_arm_energy_balance(params):
    """Work of the joint torques = change of kinetic energy (no damping, no stops, no gravity)."""
    arm = dataclasses.replace(params.arm, joint_damping_nm_s=(0.0, 0.0),
                              joint_limits_rad=((-100.0, 100.0), (-100.0, 100.0)))
    p = ArmPlant(arm, n=1, seed=0, mode='free')
    ke0 = p.kinetic_energy_j()[0]
    power = [0.0]
    dt = arm.dt_s
    for k in range(400):
        t = k * dt
        p.step([1.2 + 0.3 * np.sin(2 * np.pi * 2 * t), 1.0, 0.8])
        tr, m = p.truth(), p.measure()
        power.append(float(tr.joint_torque_nm[0] @ m.joint_vel_rad_s[0]))
    trapezoid = getattr(np, 'trapezoid', None) or np.trapz    # numpy < 2: trapz
    work = trapezoid(power, dx=dt)
    dke = p.kinetic_energy_j()[0] - ke0
    assert dke > 0.5                                # J: the arm really moved
    assert abs(work - dke) < 0.01 * dke


def test_free_arm_respects_stops(params):
    p = ArmPlant(params.arm, n=1, seed=0, mode='free')
    run(p, [np.array([2.0, 0.0, 3.0])] * 1500)      # both joints driven hard positive
    q = p.measure().joint_pos_rad[0]
    (lo1, hi1), (lo2, hi2) = params.arm.joint_limits_rad
    assert hi1 - 0.2 < q[0] < hi1 + 0.2
    assert hi2 - 0.2 < q[1] < hi2 + 0.2
    kin = p.kinetic_energy_j()[0]
    assert kin < 0.05                              # resting against the stops


def test_free_mode_slip_depends_on_joint_velocity(params):
    p = ArmPlant(params.arm, n=1, seed=0, mode='free')
    run(p, [np.array([2.0, 0.0, 0.0])] * 100)
    m, tr = p.measure(), p.truth()
    qd = m.joint_vel_rad_s[0, 0]
    assert qd > 1.0
    w = clutch_slip(m.motor_vel_rad_s, m.joint_vel_rad_s)[0]
    cp = params.arm.clutches[1]
    # joint1_neg at zero current transmits its viscous torque at the slip motor + qd
    assert tr.clutch_torque_nm[0, 1] == pytest.approx(cp.p2_nm_s * w[1], rel=1e-6)


def test_bench_blocked_75nm(params):
    b = BenchPlant(params.bench, n=2, seed=0)
    assert b.dt_s == pytest.approx(1e-3)        # plant.yaml's default; scenarios set their rate
    run(b, [np.array([[3.0], [1.0]])] * 1000)
    tr, m = b.truth(), b.measure()
    assert tr.clutch_torque_nm.shape == (2, 1) and m.field_t.shape == (2, 1)
    assert 70.0 < tr.clutch_torque_nm[0, 0] < 80.0
    assert tr.clutch_torque_nm[1, 0] < tr.clutch_torque_nm[0, 0]
    np.testing.assert_allclose(tr.joint_torque_nm, tr.clutch_torque_nm)
    assert np.all(np.abs(m.load_cell_nm - tr.joint_torque_nm) < 6 * b.load_cell_noise_std_nm())
    with pytest.raises(ValueError):
        BenchPlant(params.bench, mode='free')


def test_bad_commands_refused(params):
    p = ArmPlant(params.arm, n=2)
    with pytest.raises(ValueError, match='shape'):
        p.step(np.zeros((3, 3)))
    with pytest.raises(ValueError, match='NaN'):
        p.step(np.array([[np.nan, 0, 0], [0, 0, 0]]))
    with pytest.raises(ValueError, match='mode'):
        ArmPlant(params.arm, mode='floating')


def test_current_limit_and_amplifier(params):
    p = ArmPlant(params.arm, n=1)
    run(p, [np.array([10.0, -10.0, 1.0])] * 50)
    i = p.truth().coil_current_a[0]
    lim = params.arm.clutches[0].current_limit_a
    np.testing.assert_allclose(i[:2], [lim, -lim], rtol=1e-6)
    p2 = ArmPlant(params.arm, n=1)
    p2.step([1.0, 0, 0])
    bw = params.arm.clutches[0].amp_bandwidth_hz
    expect = 1.0 - np.exp(-2 * np.pi * bw * params.arm.dt_s)
    assert p2.truth().coil_current_a[0, 0] == pytest.approx(expect, rel=1e-9)
    assert CLUTCHES == ('joint1_pos', 'joint1_neg', 'joint2')


def test_kinetic_energy_helper(params):
    ke = kinetic_energy_j(params.arm, np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]))
    a = params.arm
    i11 = (a.mass_kg[0] * a.com_m[0] ** 2 + a.inertia_kg_m2[0] + a.actuator_inertia_kg_m2[0]
           + a.mass_kg[1] * (a.length_m[0] + a.com_m[1]) ** 2 + a.inertia_kg_m2[1])
    assert ke[0] == pytest.approx(0.5 * i11)
