"""Physics of one clutch's magnetic circuit and torque (paper eq. 1-2, 5): the hysteresis loop."""
import numpy as np
import pytest

from mr_actuator_ros.experiments.characterize import (characterize, last_cycle,
                                                      sweep)
from mr_actuator_ros.model import ArmPlant, load_plant_params


@pytest.fixture(scope='module')
def params():
    return load_plant_params()


@pytest.fixture(scope='module')
def loops(params):
    results, sweeps = characterize(params, 'joint1_pos', (0.1, 1.0, 5.0), cycles=3)
    return {r['freq_hz']: (r, s) for r, s in zip(results, sweeps)}


def test_loop_closes_second_cycle_retraces_first(params):
    sw = sweep(params, 'joint1_pos', 1.0, cycles=3)
    c1 = sw['field_t'][sw['cycle'] == 1]
    c2 = sw['field_t'][sw['cycle'] == 2]
    assert c1.size == c2.size
    assert np.max(np.abs(c1 - c2)) < 1e-3          # T (loop is ~1.8 T wide)
    t1 = sw['torque_nm'][sw['cycle'] == 1]
    t2 = sw['torque_nm'][sw['cycle'] == 2]
    assert np.max(np.abs(t1 - t2)) < 0.01 * t2.max()


def test_loop_is_symmetric(loops):
    _, sw = loops[0.1]
    b = last_cycle(sw, 'field_t')
    assert abs(b.max() + b.min()) < 0.01 * b.max()


def test_remanence_positive_and_modest(loops, params):
    r, sw = loops[0.1]
    cp = params.arm.clutches[0]
    assert r['remanent_field_t'] > 0.02
    assert r['coercive_current_a'] > 0.05
    t_rem = cp.p1_m3 * cp.fluid_true.tau_y(r['remanent_field_t'])
    assert 0.01 * cp.capacity_nm < t_rem < 0.15 * cp.capacity_nm


def test_loop_area_grows_with_frequency(loops):
    a = [loops[f][0]['loop_area'] for f in (0.1, 1.0, 5.0)]
    assert a[0] > 0
    assert a[1] > 1.05 * a[0]
    assert a[2] > 1.2 * a[1]
    fa = [loops[f][0]['field_loop_area'] for f in (0.1, 1.0, 5.0)]
    assert fa[0] < fa[1] < fa[2]


def test_torque_saturates_near_capacity(loops, params):
    r, sw = loops[0.1]
    cp = params.arm.clutches[0]
    assert 10.0 < cp.capacity_nm < 20.0            # the joint-1 clutch design target
    assert abs(r['peak_torque_nm'] - cp.capacity_nm) < 0.05 * cp.capacity_nm
    assert sw['field_t'].max() > 0.85               # T: gap field near the fluid's saturation
    # on the quasi-static ascending branch the gain dT/di collapses at the current limit
    i = last_cycle(sw, 'current_a')
    t = last_cycle(sw, 'torque_nm')
    up = np.gradient(i) > 0
    def at(x):
        m = up & (i > 0)
        return np.interp(x, i[m], t[m])
    assert at(3.0) - at(2.7) < 0.3 * (at(1.3) - at(1.0))


def _plant(params, **kw):
    return ArmPlant(params.arm, n=1, seed=0, mode='blocked', **kw)


def test_zero_current_torque_falls_to_viscous_plus_remanent(params):
    cp = params.arm.clutches[0]
    w = params.arm.motor_speed_rad_s
    viscous = cp.p2_nm_s * w
    # virgin circuit, zero current: only the viscous term of eq. 5
    p = _plant(params)
    for _ in range(100):
        p.step(np.zeros(3))
    assert p.truth().clutch_torque_nm[0, 0] == pytest.approx(viscous, rel=1e-6)
    # saturate, then zero current: B decays (eddy lag) to the remanent field and stays there
    for _ in range(500):
        p.step([3.0, 0, 0])
    hist = []
    for _ in range(2000):
        p.step(np.zeros(3))
        hist.append((p.truth().field_t[0, 0], p.truth().clutch_torque_nm[0, 0]))
    hist = np.array(hist)
    b_r = hist[-1, 0]
    assert hist[0, 0] > b_r                        # it did fall
    assert abs(hist[1000, 0] - b_r) < 1e-4         # and settled (JA remanence is static)
    t_rem = cp.p1_m3 * cp.fluid_true.tau_y(b_r)
    assert hist[-1, 1] == pytest.approx(viscous + t_rem, rel=1e-3)
    assert t_rem > 0.01 * cp.capacity_nm
    # a decaying alternating (demagnetising) current removes the remanence: torque -> viscous
    dt = params.arm.dt_s
    for s in range(4000):
        t = s * dt
        p.step([3.0 * np.exp(-t / 0.8) * np.sin(2 * np.pi * 5 * t), 0, 0])
    for _ in range(500):
        p.step(np.zeros(3))
    assert abs(p.truth().field_t[0, 0]) < 0.01
    assert p.truth().clutch_torque_nm[0, 0] - viscous < 0.01 * cp.capacity_nm


def test_small_negative_current_cancels_remanence(params):
    """A 4-quadrant amplifier can null the remanent field with a small reverse current."""
    cp = params.arm.clutches[0]
    viscous = cp.p2_nm_s * params.arm.motor_speed_rad_s
    p = _plant(params)
    for _ in range(500):
        p.step([3.0, 0, 0])
    for _ in range(500):
        p.step(np.zeros(3))
    # bisection on the reverse current that brings B back to ~0 (near the coercive current)
    lo, hi = 0.0, 1.0
    import copy
    for _ in range(20):
        mid = 0.5 * (lo + hi)
        q = copy.deepcopy(p)
        for _ in range(300):
            q.step([-mid, 0, 0])
        for _ in range(300):
            q.step(np.zeros(3))
        if q.truth().field_t[0, 0] > 0:
            lo = mid
        else:
            hi = mid
    assert 0.02 < mid < 0.6
    q = copy.deepcopy(p)
    for _ in range(300):
        q.step([-mid, 0, 0])
    for _ in range(300):
        q.step(np.zeros(3))
    assert q.truth().clutch_torque_nm[0, 0] - viscous < 0.01 * cp.capacity_nm
