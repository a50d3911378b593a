"""The Monte Carlo study's core (experiments/study.py): its config refused with the key, draws
seeded per draw, the drawn values acting on the plant's physics, the statistics, and a small
study in this process independent of its chunking. Over dask: test_study_dask.py."""
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from mr_actuator_ros.config import ConfigError, config_path
from mr_actuator_ros.experiments import study as S
from mr_actuator_ros.experiments.study_runner import run_chunks
from mr_actuator_ros.model import ArmPlant, BenchPlant, load_plant_params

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
    assert spec.values['noise_floor_nm'][2] == pytest.approx(0.22)
    assert {'2dof_sine_1hz', '2dof_sine_5hz', '1dof_multisine'} <= set(spec.scenarios)


@pytest.mark.parametrize('edit, key', [
    (lambda d: d.update(draw_count=3), 'draw_count'),
    (lambda d: d['values'].update(fluid_viscosity={'dist': 'fixed', 'value': 1.0}),
     'fluid_viscosity'),
    (lambda d: d['values']['load_cell_stiffness_factor'].update(low=-0.5), 'low'),
    (lambda d: d['values']['blocked_damping_ratio'].update(high=1.5), 'high'),
    (lambda d: d['values']['noise_floor_nm'].update(low=-0.01), 'low'),
    (lambda d: d['values']['amp_bandwidth_hz'].update(dist='loguniform', low=0.0), 'low'),
    (lambda d: d['values']['motor_speed_factor'].pop('source'), 'source'),
    (lambda d: d['values']['hall_offset_t'].update(spread=1), 'spread'),
    (lambda d: d['values'].pop('noise_floor_nm'), 'noise_floor_nm'),
    (lambda d: d['values']['fluid_b_scale'].update(dist='normal'), 'dist'),
    (lambda d: d.update(scenarios=['2dof_free_swing']), 'scenarios'),
    (lambda d: d['tuning'].update(batch=2), 'batch'),
])
def test_a_malformed_study_is_refused_with_its_key(tmp_path, edit, key):
    with pytest.raises(ConfigError, match=key):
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
    """Stiffness: the held output's mode at sqrt(factor) of the shipped frequency; the noise
    floor: the load cell's reading at rest spreads by the floor in quadrature; the rest as
    drawn, on the arm and the bench alike."""
    pp0 = load_plant_params()
    d = S.draw_values(_fixed(spec, load_cell_stiffness_factor=0.5, noise_floor_nm=0.1,
                             motor_speed_factor=1.25, amp_bandwidth_hz=300.0,
                             hall_noise_std_t=3e-4), 0, 0)
    pp = S.plant_for_draw(pp0, d)
    f0 = ArmPlant(pp0.arm, mode='blocked').mode_frequencies_hz()
    f = ArmPlant(pp.arm, mode='blocked').mode_frequencies_hz()
    assert f == pytest.approx(f0 * math.sqrt(0.5), rel=0.02)
    bench = BenchPlant(pp.bench, seed=3)
    reads = []
    for _ in range(4000):
        bench.step(np.zeros((1, 1)))
        reads.append(bench.measure().load_cell_nm[0, 0])
    base = pp0.bench.load_cell.noise_std_nm
    assert np.std(reads) == pytest.approx(math.hypot(base, 0.1), rel=0.06)
    assert pp.arm.motor_speed_rad_s == pytest.approx(1.25 * pp0.arm.motor_speed_rad_s)
    assert pp.bench.motor_speed_rad_s == pytest.approx(1.25 * pp0.bench.motor_speed_rad_s)
    for c in (*pp.arm.clutches, pp.bench.clutch):
        assert c.amp_bandwidth_hz == 300.0
        assert c.hall_offset_t == d['hall_offset_t'][c.name]
        # tau_true(B) = tau_scale * tau_shaped(b_scale * B), the shipped fluid's shape kept
        shaped = c.fluid_datasheet.perturbed(1.0, 1.0, shape=c.fluid_true.shape)
        assert c.fluid_true.shape == pp0_shape(pp0, c.name)
        for b in (0.1, 0.4, 0.8):
            assert float(c.fluid_true.tau_y(b)) == pytest.approx(
                d['fluid_tau_scale'][c.name] * float(shaped.tau_y(d['fluid_b_scale'][c.name] * b)),
                rel=1e-4)                 # both from tables (model/fluid.py)
    assert pp.arm.hall.noise_std_t == pp.bench.hall.noise_std_t == 3e-4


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
    gains = {tuple(d['scenarios']['1dof_multisine_250hz']['pid_gains'].values()) for d in one}
    assert len(gains) == 3                           # tuned per draw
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
