"""Monte Carlo study of the ranking (``mr_arm study``): how likely the adaptive loop beats a
PID tuned as well as the paper's, over plant values nobody has validated (config/study.yaml).

Per draw i, as a lab would do it: the values are drawn jointly from the generator seeded by
(seed, i) alone, so a draw's result does not depend on how the work is split; the arm and the
bench are calibrated (experiments/calibrate.py) on that draw's plant; per scenario the PID is
tuned on it (experiments/tuning.py: the paper's "optimized to obtain the best result"; from
config/pid_gains.yaml's gains, kept unless beaten), and both controllers run on the
calibration. The unit of work is a chunk of draws, run as one batch: every stage (calibration,
each tuning round, each run) steps all the chunk's draws in one batched plant, a lane group per
draw (model/plant.py), and a draw's lanes compute what they would alone.

The summary: P(adaptive RMSE < PID RMSE) per scenario with a Wilson 95 % interval, the ratio's
quantiles and histogram, and the Spearman rank correlation of the ratio with each drawn value.

At steady state (study.yaml ``steady_state``): the runs last ``steady_state.duration_s`` and each
scenario has two rows, its own window (the first ``duration_s`` of the same runs, the short
study's figures) and ``NAME@steady``, scored from ``steady_state.from_s`` on; the PID is tuned
on the short runs (it does not adapt). ``adaptive_sigma_per_s`` runs the adaptive loop with the
sigma-modification of control/adaptive.py (null: controller.yaml's, 0 = the paper's law).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import time

import numpy as np

from ..analysis.paper_comparison import PAPER_RMSE_NM, scenario_frequency_hz
from ..config import ConfigError, Section, config_path, load_section
from ..control import PidGains, load_controller_params, load_pid_gains
from ..model import load_plant_params
from ..model.clutch import CLUTCHES
from ..model.profiles import with_load_cell_noise_floor, with_mount
from ..scenarios import get_scenario, load_scenarios
from .calibrate import calibrate_many
from .offline import run_closed_loop, with_sigma
from .tuning import tune_pid_many

CLUTCH_NAMES = (*CLUTCHES, 'bench')
PER_CLUTCH = ('fluid_tau_scale', 'fluid_b_scale', 'fluid_shape_tilt', 'hall_offset_t')
# (low, high, open bounds) of each value's physical range: a distribution must stay inside it
PHYSICAL = {
    'fluid_tau_scale': (0.0, math.inf, 'a yield-stress factor is > 0'),
    'fluid_b_scale': (0.0, math.inf, 'a field-axis factor is > 0'),
    'fluid_shape_tilt': (-1.0, 1.0, 'the shape factors stay > 0: |tilt| < 1'),
    'hall_offset_t': (-0.1, 0.1, 'a Hall offset beyond 0.1 T is not an offset'),
    'hall_noise_std_t': (0.0, math.inf, 'a noise std is >= 0'),
    'load_cell_stiffness_factor': (0.0, math.inf, 'a stiffness is > 0'),
    'blocked_damping_ratio': (0.0, 1.0, 'the held modes are underdamped: 0 < zeta < 1'),
    'amp_bandwidth_hz': (0.0, math.inf, 'a bandwidth is > 0'),
    'motor_speed_factor': (0.0, math.inf, 'the motor turns: factor > 0'),
    'noise_floor_nm': (0.0, math.inf, 'a noise std is >= 0'),
}
NONNEG = ('hall_noise_std_t', 'noise_floor_nm')     # these may reach their lower bound 0
DISTS = ('uniform', 'loguniform', 'fixed')
TOP_KEYS = ('scenarios', 'duration_s', 'steady_state', 'adaptive_sigma_per_s', 'tuning',
            'values')
STEADY = '@steady'          # suffix of a scenario's steady-state row


@dataclasses.dataclass(frozen=True)
class StudySpec:
    """config/study.yaml, validated: scenarios, an optional duration override (s), the tuner's
    batch and rounds, and per value (dist, low, high)."""
    scenarios: tuple
    duration_s: float | None
    tuning_batch: int
    tuning_rounds: int
    values: dict          # name -> (dist, low, high); fixed: low == high
    source: str = ''
    steady_state: tuple | None = None        # (duration_s, from_s) of the long runs, s
    adaptive_sigma_per_s: float | None = None  # 1/s ; None: controller.yaml's

    def row_names(self) -> list:
        """The summary's rows: each scenario, and at steady state its NAME@steady."""
        return [n + suffix for n in self.scenarios
                for suffix in (('', STEADY) if self.steady_state else ('',))]


def _value(sec: Section, name: str):
    v = sec.section(name)
    unknown = set(v.keys()) - {'dist', 'low', 'high', 'value', 'unit', 'source'}
    if unknown:
        raise v.error(sorted(unknown)[0], 'unknown key')
    for k in ('unit', 'source'):
        if not str(v.raw(k, '')).strip():
            raise v.error(k, 'missing key (every value says its unit and its source)')
    dist = v.choice('dist', DISTS)
    lo_phys, hi_phys, why = PHYSICAL[name]
    extra = ({'low', 'high'} if dist == 'fixed' else {'value'}) & set(v.keys())
    if extra:
        raise v.error(sorted(extra)[0], f'not a key of a {dist} distribution')
    if dist == 'fixed':
        lo = hi = v.number('value')
    else:
        lo, hi = v.number('low'), v.number('high')
        if not lo < hi:
            raise v.error('high', f'must be > low ({lo:g}), got {hi:g}')
    low_ok = lo >= lo_phys if name in NONNEG else lo > lo_phys
    if not low_ok or not hi < hi_phys:
        raise v.error('value' if dist == 'fixed' else ('low' if not low_ok else 'high'),
                      f'outside the physical range ({why}): [{lo:g}, {hi:g}]')
    if dist == 'loguniform' and not lo > 0:
        raise v.error('low', f'loguniform: must be > 0, got {lo:g}')
    return dist, float(lo), float(hi)


def load_study_spec(path=None) -> StudySpec:
    """Load and validate config/study.yaml (or ``path``); ConfigError names the key."""
    path = config_path('study.yaml') if path is None else path
    top = load_section(path)
    unknown = set(top.keys()) - set(TOP_KEYS)
    if unknown:
        raise top.error(sorted(unknown)[0], f'unknown key (known: {", ".join(TOP_KEYS)})')
    scen = top.raw('scenarios')
    known = load_scenarios()
    if not isinstance(scen, list) or not scen:
        raise top.error('scenarios', f'must be a non-empty list, got {scen!r}')
    if len(set(map(str, scen))) != len(scen):
        raise top.error('scenarios', f'a scenario twice: {scen}')
    for s in scen:
        if s not in known:
            raise top.error('scenarios', f'unknown scenario {s!r} (known: {", ".join(known)})')
        if known[s].plant_mode != 'blocked':
            raise top.error('scenarios', f'{s}: the calibrated comparison needs the outputs '
                                         'blocked on their load cells')
    dur = top.raw('duration_s', None)
    if dur is not None:
        dur = top.number('duration_s', gt=max(known[s].settle_s for s in scen))
    tu = top.section('tuning')
    unknown = set(tu.keys()) - {'batch', 'rounds'}
    if unknown:
        raise tu.error(sorted(unknown)[0], 'unknown key (known: batch, rounds)')
    vals = top.section('values')
    unknown = set(vals.keys()) - set(PHYSICAL)
    if unknown:
        raise vals.error(sorted(unknown)[0], f'unknown value (known: {", ".join(PHYSICAL)})')
    missing = set(PHYSICAL) - set(vals.keys())
    if missing:
        raise vals.error(sorted(missing)[0], 'missing key')
    steady = None
    if top.raw('steady_state', None) is not None:
        st = top.section('steady_state')
        unknown = set(st.keys()) - {'duration_s', 'from_s'}
        if unknown:
            raise st.error(sorted(unknown)[0], 'unknown key (known: duration_s, from_s)')
        own = max(dur or known[s].duration_s for s in scen)
        frm = st.number('from_s', gt=max(known[s].settle_s for s in scen))
        steady = (st.number('duration_s', gt=max(frm, own)), frm)
    sigma = top.raw('adaptive_sigma_per_s', None)
    if sigma is not None:
        sigma = top.number('adaptive_sigma_per_s', ge=0.0)
    return StudySpec(tuple(scen), dur, tu.integer('batch', ge=4), tu.integer('rounds', ge=1),
                     {name: _value(vals, name) for name in PHYSICAL}, str(path), steady, sigma)


def draw_values(spec: StudySpec, seed: int, i: int) -> dict:
    """Draw i's values (a float, or a {clutch: float} for per-clutch values), from the
    generator of (seed, i) alone, in PHYSICAL's order."""
    rng = np.random.default_rng([int(seed), int(i)])
    out = {}
    for name in PHYSICAL:
        dist, lo, hi = spec.values[name]
        size = len(CLUTCH_NAMES) if name in PER_CLUTCH else None
        u = rng.random(size)
        if dist == 'uniform':
            x = lo + u * (hi - lo)
        elif dist == 'loguniform':
            x = np.exp(np.log(lo) + u * (np.log(hi) - np.log(lo)))
        else:
            x = np.full_like(u, lo) if size else lo
        out[name] = ({c: float(v) for c, v in zip(CLUTCH_NAMES, x)} if size else float(x))
    return out


def draw_seed(seed: int, i: int) -> int:
    """The sensor-noise seed of draw i (calibration, tuning and runs)."""
    return int(np.random.SeedSequence([int(seed), int(i)]).generate_state(1)[0])


def tilted_shape(shape, tilt: float):
    """The true fluid's shape factors (plant.yaml true_points: H_f points, factors) tilted:
    each factor times 1 + tilt * s, s linear in H_f from -1 at the first point to +1 at the
    last (tilt > 0: softer at low field, stronger towards saturation)."""
    h, g = (np.asarray(v, float) for v in shape)
    s = 2.0 * (h - h[0]) / (h[-1] - h[0]) - 1.0
    return tuple(h.tolist()), tuple((g * (1.0 + tilt * s)).tolist())


def plant_for_draw(pp0, values: dict):
    """PlantParams with draw ``values`` applied to the arm and the bench (module docstring)."""
    def clutch(c):
        ts, bs = values['fluid_tau_scale'][c.name], values['fluid_b_scale'][c.name]
        true = c.fluid_datasheet.perturbed(
            ts, bs, shape=tilted_shape(c.fluid_true.shape, values['fluid_shape_tilt'][c.name]))
        true.name = f'{c.name} true fluid (drawn)'
        return dataclasses.replace(c, fluid_true=true,
                                   hall_offset_t=values['hall_offset_t'][c.name],
                                   amp_bandwidth_hz=values['amp_bandwidth_hz'])

    hall = dataclasses.replace(pp0.arm.hall, noise_std_t=values['hall_noise_std_t'])
    arm = dataclasses.replace(
        pp0.arm, clutches=tuple(clutch(c) for c in pp0.arm.clutches), hall=hall,
        motor_speed_rad_s=pp0.arm.motor_speed_rad_s * values['motor_speed_factor'])
    bench = dataclasses.replace(
        pp0.bench, clutch=clutch(pp0.bench.clutch), hall=hall,
        motor_speed_rad_s=pp0.bench.motor_speed_rad_s * values['motor_speed_factor'])
    pp = dataclasses.replace(pp0, arm=arm, bench=bench, source=f'{pp0.source} + study draw')
    pp = with_mount(pp, stiffness_factor=values['load_cell_stiffness_factor'],
                    damping_ratio=values['blocked_damping_ratio'])
    return with_load_cell_noise_floor(pp, values['noise_floor_nm'])


def run_draw(spec: StudySpec, seed: int, i: int, pp0=None) -> dict:
    """Draw i end to end: calibrate, tune, run; JSON-able (a chunk of one draw)."""
    return run_chunk(spec, seed, [i], pp0)[0]


def run_chunk(spec: StudySpec, seed: int, draws, pp0=None) -> list:
    """The unit of work: draws ``draws`` (indices) end to end, batched: each stage runs every
    draw's plant as a lane group of one batched plant (model/plant.py), so a draw's result is
    what it gives alone. Per draw, JSON-able; ``arm_s``: its simulated arm-seconds (lanes x
    duration) of the calibrations, the tuning and the runs; ``wall_s``: the chunk's wall time
    shared out by arm-seconds."""
    t0 = time.perf_counter()
    draws = [int(i) for i in draws]
    if not draws:
        return []
    pp0 = pp0 or load_plant_params()
    values = [draw_values(spec, seed, i) for i in draws]
    pps = [plant_for_draw(pp0, v) for v in values]
    seeds = [draw_seed(seed, i) for i in draws]
    G = len(draws)
    plants = sorted({get_scenario(n).plant for n in spec.scenarios})
    cal, arm_s = {}, np.zeros(G)
    for plant in plants:
        cal[plant] = calibrate_many(plant, seeds=seeds, plant_params=pps)
        arm_s += [c.procedure['duration_s'] for c in cal[plant]]
    rows = [{} for _ in range(G)]
    for name in spec.scenarios:
        sc = get_scenario(name)
        dur = spec.duration_s or sc.duration_s
        run_dur = spec.steady_state[0] if spec.steady_state else dur
        # from the shipped gains (tuned on the default plant with a larger budget), kept unless
        # a set beats them on this draw's plant
        tuned = tune_pid_many(sc, pps, cal[sc.plant], seeds=seeds, sim_seeds=seeds,
                              batch=spec.tuning_batch, rounds=spec.tuning_rounds,
                              duration_s=dur, log=lambda *_: None, start=load_pid_gains(name))
        run = {'seed': seeds, 'plant_params': pps, 'duration_s': run_dur,     # lane groups
               'calibration': cal[sc.plant], 'record_params': False}
        cp = None
        if spec.adaptive_sigma_per_s is not None:
            cp = with_sigma(load_controller_params(plant=sc.plant,
                                                   section=sc.controller_section or None),
                            spec.adaptive_sigma_per_s)
        ra = run_closed_loop(sc, 'adaptive', controller_params=cp, **run)
        best = [t.best for t in tuned]
        gains = PidGains(*(np.array([getattr(b, k) for b in best]) for k in
                           ('kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm')))
        rp = run_closed_loop(sc, 'pid', pid_gains=gains, **run)
        for g in range(G):
            arm_s[g] += (dur * (tuned[g].evaluated + 2) if run_dur == dur
                         else dur * tuned[g].evaluated + 2 * run_dur)
        windows = [(name, ra, rp, None)]
        if spec.steady_state:
            windows = [(name, ra.until(dur), rp.until(dur), None),
                       (name + STEADY, ra, rp, spec.steady_state[1])]
        for g, (row, ra_w, rp_w, from_s) in itertools.product(range(G), windows):
            sa, sp = ra_w.summary(lane=g, from_s=from_s), rp_w.summary(lane=g, from_s=from_s)
            a, p = sa['rmse_nm'], sp['rmse_nm']
            rows[g][row] = {
                'adaptive_rmse_nm': _finite(a), 'pid_rmse_nm': _finite(p),
                # None: a loop that diverged (NaN / inf RMSE), or a PID at 0
                'ratio': _finite(a / p) if p > 0 else None,
                'pid_gains': dataclasses.asdict(tuned[g].best),
                # an RMSE above the reference's amplitude: that loop does not track
                'pid_tracks': bool(p <= sc.amplitude_nm),
                'adaptive_tracks': bool(a <= sc.amplitude_nm),
                # the run's flags (analysis/run_flags.py): a supervisor trip, a clutch held at
                # its current limit; such a run still counts, as a failed one would
                'adaptive_run_ok': bool(sa['run_ok']), 'pid_run_ok': bool(sp['run_ok'])}
    wall = time.perf_counter() - t0
    return [{'draw': i, 'seed': s, 'values': v, 'scenarios': r, 'arm_s': float(a),
             'wall_s': wall * float(a) / float(arm_s.sum())}
            for i, s, v, r, a in zip(draws, seeds, values, rows, arm_s)]


def _finite(x: float):
    """x, or None (JSON null) when not finite."""
    return float(x) if math.isfinite(x) else None


def adaptive_better(row: dict) -> bool:
    """The adaptive loop's RMSE below the PID's; a diverged loop (None) counts as +inf."""
    a, p = (math.inf if v is None else v for v in (row['adaptive_rmse_nm'], row['pid_rmse_nm']))
    return a < p


def chunks(n_draws: int, chunk_draws: int):
    if n_draws < 1 or chunk_draws < 1:
        raise ValueError(f'draws and chunk size must be >= 1, got {n_draws}, {chunk_draws}')
    return [tuple(range(a, min(a + chunk_draws, n_draws))) for a in range(0, n_draws, chunk_draws)]


def wilson_interval(k: int, n: int, z: float = 1.959964) -> tuple:
    """Wilson score interval of a binomial proportion k/n (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, mid - half), min(1.0, mid + half))


def _ranks(x: np.ndarray) -> np.ndarray:
    """Average ranks (ties share their mean rank), 0-based."""
    order = np.argsort(x, kind='mergesort')
    r = np.empty(len(x))
    r[order] = np.arange(len(x))
    for v in np.unique(x):
        m = x == v
        if m.sum() > 1:
            r[m] = r[m].mean()
    return r


def spearman(x, y) -> float:
    """Spearman's rank correlation (Pearson's of the ranks); NaN when one side is constant."""
    rx, ry = _ranks(np.asarray(x, float)), _ranks(np.asarray(y, float))
    sx, sy = rx.std(), ry.std()
    if sx == 0 or sy == 0:
        return float('nan')
    return float(np.mean((rx - rx.mean()) * (ry - ry.mean())) / (sx * sy))


def flat_values(values: dict) -> dict:
    """{'name' or 'name[clutch]': float} of one draw's values."""
    out = {}
    for k, v in values.items():
        if isinstance(v, dict):
            out.update({f'{k}[{c}]': x for c, x in v.items()})
        else:
            out[k] = v
    return out


def summarize(draws: list, spec: StudySpec) -> dict:
    """Per scenario (and at steady state per NAME@steady): P(adaptive < PID) and its interval,
    the ratio's distribution, and the values ranked by |Spearman rho| with the ratio (the values
    that vary, and of the clutches the scenario's plant has)."""
    draws = sorted(draws, key=lambda d: d['draw'])
    out = {}
    for name in spec.row_names():
        rows = [d['scenarios'][name] for d in draws]
        wins = int(sum(adaptive_better(r) for r in rows))
        n = len(rows)
        ok = [i for i, r in enumerate(rows) if r['ratio'] is not None]
        ratio = np.array([rows[i]['ratio'] for i in ok])
        draws_ok = [draws[i] for i in ok]
        flat = [flat_values(d['values']) for d in draws_ok]
        rho = {}
        own = ('bench',) if get_scenario(name.removesuffix(STEADY)).plant == 'bench' \
            else CLUTCHES
        for key in [k for k in (flat[0] if flat else {})
                    if '[' not in k or k[k.index('[') + 1:-1] in own]:
            r = spearman([f[key] for f in flat], ratio)
            if np.isfinite(r):
                rho[key] = r
        ranked = sorted(rho.items(), key=lambda kv: -abs(kv[1]))
        q = np.quantile(ratio, [0.05, 0.25, 0.5, 0.75, 0.95]) if len(ratio) else [None] * 5
        out[name] = {
            'draws': n, 'adaptive_better': wins, 'p_adaptive_better': wins / n if n else None,
            'draws_without_ratio': n - len(ok),
            'p_interval_95': list(wilson_interval(wins, n)),
            'ratio_quantiles': dict(zip(('q05', 'q25', 'q50', 'q75', 'q95'),
                                        (None if v is None else float(v) for v in q))),
            'pid_not_tracking': int(sum(not d['scenarios'][name]['pid_tracks'] for d in draws)),
            'adaptive_not_tracking': int(sum(not d['scenarios'][name]['adaptive_tracks']
                                             for d in draws)),
            'adaptive_runs_flagged': int(sum(not r.get('adaptive_run_ok', True) for r in rows)),
            'pid_runs_flagged': int(sum(not r.get('pid_run_ok', True) for r in rows)),
            'spearman_ratio': dict(ranked),
            'most_influential': ranked[0][0] if ranked else None,
        }
    return out


def spec_json(spec: StudySpec) -> dict:
    return {'scenarios': list(spec.scenarios), 'duration_s': spec.duration_s,
            'steady_state': None if spec.steady_state is None else
            dict(zip(('duration_s', 'from_s'), spec.steady_state)),
            'adaptive_sigma_per_s': spec.adaptive_sigma_per_s,
            'tuning': {'batch': spec.tuning_batch, 'rounds': spec.tuning_rounds},
            'values': {k: {'dist': d, 'low': lo, 'high': hi}
                       for k, (d, lo, hi) in spec.values.items()},
            'source': spec.source}


def study_figure(path, result: dict):
    """Per scenario: the ratio's histogram, and the ratio against its most influential value."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = list(result['summary'])
    fig, axes = plt.subplots(2, len(names), figsize=(4.4 * len(names), 7.0), squeeze=False)
    draws = result['draws']
    for j, name in enumerate(names):
        s = result['summary'][name]
        ok = [d for d in draws if d['scenarios'][name]['ratio'] is not None]
        ratio = np.array([d['scenarios'][name]['ratio'] for d in ok])
        ax = axes[0, j]
        nb = max(5, min(40, len(ratio) // 3))
        lo_r, hi_r = (min(ratio.min(), 0.5), max(ratio.max(), 2.0)) if len(ratio) else (0.5, 2)
        ax.hist(ratio, bins=np.geomspace(lo_r, hi_r, nb + 1), color='tab:blue', alpha=0.8)
        ax.set_xscale('log')
        ax.axvline(1.0, color='0.3', lw=0.8)
        base = name.removesuffix(STEADY)
        f = scenario_frequency_hz(base) if get_scenario(base).plant == 'arm' else None
        paper = PAPER_RMSE_NM.get(float(f)) if f is not None else None
        if paper:
            r = paper['adaptive'] / paper['pid']
            ax.axvline(r, color='tab:red', ls='--', lw=0.8, label=f'paper ({r:.2f})')
            ax.legend(fontsize=7)
        lo, hi = s['p_interval_95']
        ax.set_title(f'{name}\nP(adaptive < PID) = {s["p_adaptive_better"]:.2f} '
                     f'[{lo:.2f}, {hi:.2f}], n = {s["draws"]}', fontsize=9)
        ax.set_xlabel('RMSE adaptive / PID (PID tuned per draw)')
        ax.set_ylabel('draws')
        key = s['most_influential']
        ax = axes[1, j]
        if key:
            x = [flat_values(d['values'])[key] for d in ok]
            ax.scatter(x, ratio, s=10)
            ax.set_yscale('log')
            ax.set_xlabel(f'{key} (rho = {s["spearman_ratio"][key]:+.2f})')
        ax.axhline(1.0, color='0.3', lw=0.8)
        ax.set_ylabel('RMSE adaptive / PID')
        ax.grid(True, lw=0.3)
    fig.suptitle(f'Monte Carlo over the unvalidated plant values (config/study.yaml), seed '
                 f'{result["seed"]}: each draw calibrated, its PID re-tuned', fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = ['ConfigError', 'StudySpec', 'load_study_spec', 'draw_values', 'plant_for_draw',
           'run_draw', 'run_chunk', 'chunks', 'summarize', 'wilson_interval', 'spearman',
           'study_figure']
