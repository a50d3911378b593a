"""The Monte Carlo study's core (experiments/study.py): its config refused with the key, draws
seeded per draw, the drawn values acting on the plant's physics, the statistics, and a small
study in this process independent of its chunking. Over dask: test_study_dask.py."""
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from mr_actuator_ros.config import ConfigError, config_path
from mr_actuator_ros.control import load_pid_gains
from mr_actuator_ros.experiments import study as S
from mr_actuator_ros.experiments.study_runner import run_chunks
from mr_actuator_ros.model import ArmPlant, BenchPlant, load_plant_params

from _noise import spread_at_rest

SMALL = Path(__file__).parent / 'data' / 'study_small.yaml'


@pytest.fixture(scope='module')
def spec():
    return S.load_study_spec(SMALL)


def _variant(tmp_path, edit):
    doc = yaml.safe_load(config_path('study.yaml').read_text())
    edit(doc)
    p = tmp_path / 'study.yaml'
    p.write_text(yaml.safe_dump(doc))
    return p


def test_the_shipped_study_loads_and_says_where_each_range_comes_from():
    spec = S.load_study_spec()
    assert set(spec.values) == set(S.PHYSICAL)
    raw = yaml.safe_load(config_path('study.yaml').read_text())['values']
    assert all(v['source'] and v['unit'] for v in raw.values())
    assert raw['noise_floor_nm']['source'].startswith("inferred from the paper's table")
    assert spec.values['noise_floor_nm'][2] == pytest.approx(0.222)
    assert {'2dof_sine_1hz', '2dof_sine_5hz', '1dof_multisine'} <= set(spec.scenarios)


@pytest.mark.parametrize('edit, key', [
    (lambda d: d.update(draw_count=3), 'draw_count'),
    (lambda d: d['values'].update(fluid_viscosity={'dist': 'fixed', 'value': 1.0}),
     'values.fluid_viscosity'),
    (lambda d: d['values']['load_cell_stiffness_factor'].update(low=-0.5),
     'values.load_cell_stiffness_factor.low: outside the physical range'),
    (lambda d: d['values']['blocked_damping_ratio'].update(high=1.5),
     'values.blocked_damping_ratio.high'),
    (lambda d: d['values']['noise_floor_nm'].update(low=-0.01), 'values.noise_floor_nm.low'),
    (lambda d: d['values']['fluid_shape_tilt'].update(high=1.0), 'values.fluid_shape_tilt.high'),
    (lambda d: d['values']['amp_bandwidth_hz'].update(dist='loguniform', low=0.0),
     'values.amp_bandwidth_hz.low'),
    (lambda d: d['values']['motor_speed_factor'].pop('source'),
     'values.motor_speed_factor.source'),
    (lambda d: d['values']['hall_offset_t'].update(spread=1), 'values.hall_offset_t.spread'),
    (lambda d: d['values']['hall_noise_std_t'].update(dist='fixed', value=1e-4),
     'values.hall_noise_std_t.high: not a key of a fixed'),
    (lambda d: d['values'].pop('noise_floor_nm'), 'values.noise_floor_nm: missing'),
    (lambda d: d['values']['fluid_b_scale'].update(dist='normal'), 'values.fluid_b_scale.dist'),
    (lambda d: d.update(scenarios=['2dof_free_swing']), 'scenarios'),
    (lambda d: d.update(scenarios=['2dof_sine_1hz', '2dof_sine_1hz']), 'scenarios: a scenario'),
    (lambda d: d['tuning'].update(batch=2), 'tuning.batch'),
])
def test_a_malformed_study_is_refused_with_its_key(tmp_path, edit, key):
    with pytest.raises(ConfigError, match=re.escape(key)):
        S.load_study_spec(_variant(tmp_path, edit))


def test_the_command_refuses_a_malformed_study_naming_the_key(tmp_path, capsys):
    from mr_actuator_ros.tools import study as tool
    bad = _variant(tmp_path, lambda d: d['values']['load_cell_stiffness_factor'].update(
        low=-1.0))
    assert tool.main(['--config', str(bad), '--workers', '0', '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert 'load_cell_stiffness_factor' in err and 'physical range' in err


def test_a_draw_depends_on_its_seed_and_index_only(spec):
    a = [S.draw_values(spec, 7, i) for i in range(5)]
    b = [S.draw_values(spec, 7, i) for i in reversed(range(5))][::-1]
    assert a == b
    assert S.draw_values(spec, 8, 0) != a[0] and a[0] != a[1]
    for d in a:
        for name, (_dist, lo, hi) in spec.values.items():
            vals = d[name].values() if name in S.PER_CLUTCH else [d[name]]
            assert all(lo <= v <= hi for v in vals), name
        # the clutches' errors are drawn apart
        assert len(set(d['fluid_tau_scale'].values())) == len(S.CLUTCH_NAMES)


def _fixed(spec, **values):
    v = dict(spec.values)
    for k, x in values.items():
        v[k] = ('fixed', x, x)
    return S.StudySpec(spec.scenarios, spec.duration_s, spec.tuning_batch, spec.tuning_rounds, v)


def test_the_drawn_values_act_on_the_plant(spec):
    """What each value does to the plant's behaviour, on the arm and the bench alike: the held
    output's mode at sqrt(stiffness factor) of the shipped frequency; the readings at rest
    spread by the drawn Hall noise and by the load-cell floor in quadrature; the coil current
    after a step follows the drawn amplifier bandwidth; the motor turns at the drawn speed; the
    true fluid is scaled, stretched and tilted as drawn."""
    pp0 = load_plant_params()
    fixed = dict(load_cell_stiffness_factor=0.5, noise_floor_nm=0.1, motor_speed_factor=1.25,
                 amp_bandwidth_hz=150.0, hall_noise_std_t=1e-3)
    d = S.draw_values(_fixed(spec, **fixed), 0, 0)
    pp = S.plant_for_draw(pp0, d)
    f0 = ArmPlant(pp0.arm, mode='blocked').mode_frequencies_hz()
    f = ArmPlant(pp.arm, mode='blocked').mode_frequencies_hz()
    assert f == pytest.approx(f0 * math.sqrt(0.5), rel=0.02)
    for plant, base in ((ArmPlant(pp.arm, seed=3, mode='blocked'), pp0.arm),
                        (BenchPlant(pp.bench, seed=3), pp0.bench)):
        spread = spread_at_rest(plant, 2500)
        assert spread['load_cell_nm'] == pytest.approx(
            math.hypot(base.load_cell.noise_std_nm, 0.1), rel=0.08)
        q = base.hall.quantum_t
        assert spread['field_t'] == pytest.approx(math.sqrt(1e-3 ** 2 + q * q / 12), rel=0.08)
        assert plant.measure().motor_vel_rad_s[0] == pytest.approx(1.25 * base.motor_speed_rad_s)
    # a 1 A step: the current after one sample, first order at the drawn bandwidth
    rise = {}
    for bw, p in ((150.0, pp), (500.0, pp0)):
        b = BenchPlant(p.bench, seed=0)
        b.step(np.ones((1, 1)))
        rise[bw] = float(b.truth().coil_current_a[0, 0])
    for bw, i in rise.items():
        assert i == pytest.approx(1.0 - math.exp(-2 * math.pi * bw * pp.bench.dt_s), rel=0.05)
    for c in (*pp.arm.clutches, pp.bench.clutch):
        assert c.hall_offset_t == d['hall_offset_t'][c.name]
        # tau_true(B) = tau_scale * tau_tilted(b_scale * B), tilted: plant.yaml's shape tilted
        tilt = d['fluid_shape_tilt'][c.name]
        shaped = c.fluid_datasheet.perturbed(
            1.0, 1.0, shape=S.tilted_shape(pp0_shape(pp0, c.name), tilt))
        for b in (0.1, 0.4, 0.8):
            assert float(c.fluid_true.tau_y(b)) == pytest.approx(
                d['fluid_tau_scale'][c.name] * float(shaped.tau_y(d['fluid_b_scale'][c.name] * b)),
                rel=1e-4)                 # both from tables (model/fluid.py)
        h, g = c.fluid_true.shape
        h0, g0 = pp0_shape(pp0, c.name)
        assert h == h0 and g[0] / g0[0] == pytest.approx(1 - tilt)
        assert g[-1] / g0[-1] == pytest.approx(1 + tilt)


def pp0_shape(pp0, name):
    return {c.name: c for c in (*pp0.arm.clutches, pp0.bench.clutch)}[name].fluid_true.shape


def test_wilson_interval_and_spearman():
    lo, hi = S.wilson_interval(5, 10)
    assert (lo, hi) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert S.wilson_interval(0, 20)[0] == 0.0 and S.wilson_interval(20, 20)[1] == 1.0
    x = np.array([0.1, 0.5, 0.2, 0.9, 0.3])
    assert S.spearman(x, x ** 3) == pytest.approx(1.0)
    assert S.spearman(x, -x) == pytest.approx(-1.0)
    assert S.spearman([1, 2, 2, 3], [1, 2, 3, 4]) == pytest.approx(0.9487, abs=1e-4)
    assert math.isnan(S.spearman([1, 1, 1], [1, 2, 3]))


def test_a_small_study_in_process_does_not_depend_on_its_chunking(spec):
    """Each draw calibrated and its PID tuned on its own plant; the same draws, split in one
    chunk or three, give the same numbers to the bit."""
    pp0 = load_plant_params()
    one = run_chunks(spec, 3, 3, chunk_draws=3, workers=0, pp0=pp0)
    three = run_chunks(spec, 3, 3, chunk_draws=1, workers=0, pp0=pp0)
    strip = [{k: v for k, v in d.items() if k != 'wall_s'} for d in one]
    assert strip == [{k: v for k, v in d.items() if k != 'wall_s'} for d in three]
    assert [d['draw'] for d in one] == [0, 1, 2]
    # tuned per draw, from the shipped gains: kept where no set beat them on that plant
    shipped = load_pid_gains('1dof_multisine_250hz')
    gains = [tuple(d['scenarios']['1dof_multisine_250hz']['pid_gains'].values()) for d in one]
    kept = [g == pytest.approx((shipped.kp_a_per_nm, shipped.ki_a_per_nm_s,
                                shipped.kd_a_s_per_nm), rel=1e-12) for g in gains]
    assert not all(kept) and len({g for g, k in zip(gains, kept) if not k}) == kept.count(False)
    for d in one:
        r = d['scenarios']['1dof_multisine_250hz']
        assert r['ratio'] == r['adaptive_rmse_nm'] / r['pid_rmse_nm']
        assert 0 < r['adaptive_rmse_nm'] < 5 and 0 < r['pid_rmse_nm'] < 5
        # calibrations + 4 sets x 2 tuner evaluations + 2 runs, of 5 s each
        assert d['arm_s'] > 5.0 * (4 * 2 + 2)
    s = S.summarize(one, spec)['1dof_multisine_250hz']
    ratios = [d['scenarios']['1dof_multisine_250hz']['ratio'] for d in one]
    assert s['adaptive_better'] == sum(r < 1 for r in ratios)
    assert s['p_interval_95'] == list(S.wilson_interval(s['adaptive_better'], 3))
    assert all(k.endswith('[bench]') or '[' not in k for k in s['spearman_ratio'])
    assert s['adaptive_runs_flagged'] == sum(
        not d['scenarios']['1dof_multisine_250hz']['adaptive_run_ok'] for d in one)


# four arm draws, 32-46 s: long (the bench chunk's test and test_plant_lane_groups stay fast)
@pytest.mark.long
def test_an_arm_chunk_runs_its_draws_as_one_batch_and_gives_each_its_own_result(spec):
    """The arm's stages (three clutches, per-arm calibrations, the supervisor) over a chunk of
    two draws as lane groups: each draw's numbers are the ones it gives alone, to the bit."""
    import dataclasses
    arm = dataclasses.replace(spec, scenarios=('2dof_sine_5hz',), duration_s=5.0)
    pp0 = load_plant_params()
    batch = S.run_chunk(arm, 4, [0, 1], pp0)
    alone = [S.run_draw(arm, 4, i, pp0) for i in (0, 1)]
    strip = [{k: v for k, v in d.items() if k != 'wall_s'} for d in batch]
    assert strip == [{k: v for k, v in d.items() if k != 'wall_s'} for d in alone]
    r = [d['scenarios']['2dof_sine_5hz'] for d in batch]
    assert r[0]['adaptive_rmse_nm'] != r[1]['adaptive_rmse_nm']       # two plants
    assert all(0 < x['adaptive_rmse_nm'] < 5 and 0 < x['pid_rmse_nm'] < 5 for x in r)
