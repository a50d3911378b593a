"""PID gain search on the batched offline simulator (``mr_arm tune-pid``).

The paper's PID was "optimized to obtain the best result" (section V); ours is too: a batch of
gain sets (one simulated plant each, same seed, same scenario) is run in ONE closed loop, and the
search keeps the set of lowest load-cell torque RMSE (the metric of the comparison, after the same
settle window). Search: log-uniform random samples over a box (plus the grid corners), then
``rounds`` refinements that shrink the box around the best set. A gain set that saturates or
diverges simply scores badly; NaN scores are +inf.
"""
from __future__ import annotations

import dataclasses

import time
from dataclasses import dataclass

import numpy as np

from ..control import PidGains
from ..model import load_plant_params
from .offline import run_closed_loop
from ..scenarios import Scenario, get_scenario

# default search box (log10 bounds) per plant: kp A/(N*m), ki A/(N*m*s), kd A*s/(N*m)
DEFAULT_BOX = {
    # arm: kp and kd widened downwards (was kp >= 10^-2.5, kd >= 10^-6) once the outputs ring on
    # the load cells (config/plant.yaml, blocked mode): the optimum then sits at kp ~ 1e-3,
    # kd ~ 5e-6
    'arm': {'kp': (-4.5, 0.5), 'ki': (-1.0, 2.5), 'kd': (-8.0, -2.0)},
    'bench': {'kp': (-3.0, 0.0), 'ki': (-2.0, 1.5), 'kd': (-6.0, -2.5)},
}


@dataclass
class TuneResult:
    scenario: str
    best: PidGains
    best_rmse_nm: float
    evaluated: int
    history: list          # (kp, ki, kd, rmse) of every set tried
    wall_s: float


def _score(sc, kp, ki, kd, seed, duration_s, delays=None, **run):
    """Load-cell RMSE of each gain set; with ``delays``, the worst over those actuation delays
    (a deployment whose delay varies needs gains that hold for all of them). ``run``: further
    run_closed_loop arguments: plant_params and calibration, lists of one per lane group, the
    gain sets split evenly among them."""
    out = None
    n = kp.size // len(run['plant_params'])
    for d in (delays or (sc.delay_samples,)):
        scd = dataclasses.replace(sc, delay_samples=int(d))
        r = run_closed_loop(scd, 'pid', n=n, seed=seed, duration_s=duration_s,
                            pid_gains=PidGains(kp, ki, kd), record_params=False, **run)
        s = r.rmse_nm()
        s = np.where(np.isfinite(s), s, np.inf)
        out = s if out is None else np.maximum(out, s)
    return out


def tune_pid(scenario: Scenario | str, *, batch: int = 48, rounds: int = 3, seed: int = 0,
             sim_seed: int = 0, duration_s: float | None = None, box: dict | None = None,
             delays=None, log=print, plant_params=None, calibration=None,
             start: PidGains | None = None) -> TuneResult:
    """Search kp, ki, kd minimising the scenario's load-cell RMSE; see the module docstring.
    ``plant_params`` / ``calibration``: the plant tuned on and the controllers' calibration
    (default: the shipped plant, uncalibrated); ``start``: gains tried first and kept unless a
    set beats them (e.g. the shipped ones, when re-tuning on another plant)."""
    return tune_pid_many(scenario, [plant_params], [calibration], seeds=[seed],
                         sim_seeds=[sim_seed], batch=batch, rounds=rounds,
                         duration_s=duration_s, box=box, delays=delays, log=log,
                         start=start)[0]


def tune_pid_many(scenario: Scenario | str, plant_params: list, calibrations: list, *,
                  seeds, sim_seeds, batch: int = 48, rounds: int = 3,
                  duration_s: float | None = None, box: dict | None = None, delays=None,
                  log=print, start: PidGains | None = None) -> list:
    """:func:`tune_pid` on G plants at once (``plant_params[g]`` with ``calibrations[g]``, its
    search seeded by ``seeds[g]``, its plant by ``sim_seeds[g]``): each round scores every
    plant's batch in one closed loop of G lane groups. One TuneResult per plant, each what
    :func:`tune_pid` gives it alone (its ``wall_s``: the batch's over G)."""
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    if batch < 4 or rounds < 1:
        raise ValueError('tune_pid: batch must be >= 4 and rounds >= 1')
    G = len(plant_params)
    if not G:
        raise ValueError('tune_pid_many: no plant given')
    counts = {'calibrations': len(calibrations), 'seeds': len(seeds),
              'sim_seeds': len(sim_seeds)}
    wrong = {k: v for k, v in counts.items() if v != G}
    if wrong:
        raise ValueError(f'tune_pid_many: one of each per plant ({G}), got '
                         + ', '.join(f'{v} {k}' for k, v in wrong.items()))
    bx = dict(box or DEFAULT_BOX[sc.plant])
    lo0 = np.array([bx['kp'][0], bx['ki'][0], bx['kd'][0]], float)
    hi0 = np.array([bx['kp'][1], bx['ki'][1], bx['kd'][1]], float)
    lo, hi = [lo0.copy() for _ in range(G)], [hi0.copy() for _ in range(G)]
    rngs = [np.random.default_rng(s) for s in seeds]
    t0 = time.perf_counter()
    history = [[] for _ in range(G)]
    best_x, best_s = [None] * G, [np.inf] * G
    if any(c is None for c in calibrations) and not all(c is None for c in calibrations):
        raise ValueError('tune_pid_many: calibrate every plant or none')
    cal = None if calibrations[0] is None else list(calibrations)
    pps = [pp or load_plant_params() for pp in plant_params]
    run = {'plant_params': pps, 'calibration': cal}      # lane groups, one per plant
    sim = list(sim_seeds)
    for rnd in range(rounds + 1):
        xs = []
        for g in range(G):
            u = rngs[g].random((batch, 3))
            x = lo[g] + u * (hi[g] - lo[g])
            if best_x[g] is not None:
                x[0] = best_x[g]          # keep the incumbent (scores are deterministic)
            elif start is not None:
                x[0] = np.log10([float(np.ravel(v)[0]) for v in (
                    start.kp_a_per_nm, start.ki_a_per_nm_s, start.kd_a_s_per_nm)])
            xs.append(x)
        gains = 10.0 ** np.concatenate(xs)
        s_all = _score(sc, gains[:, 0].copy(), gains[:, 1].copy(), gains[:, 2].copy(), sim,
                       duration_s, delays, **run)
        for g in range(G):
            x, s = xs[g], s_all[g * batch:(g + 1) * batch]
            for row, v in zip(10.0 ** x, s):
                history[g].append((float(row[0]), float(row[1]), float(row[2]), float(v)))
            k = int(np.argmin(s))
            if s[k] < best_s[g]:
                best_s[g], best_x[g] = float(s[k]), x[k].copy()
            # shrink the box around the incumbent (half its width per round; it may leave the
            # original box: nothing is clipped)
            half = (hi[g] - lo[g]) / 4.0
            lo[g], hi[g] = best_x[g] - half, best_x[g] + half
        if G == 1:
            bx0 = best_x[0]
            log(f'  round {rnd}: {batch} sets, best so far kp={10 ** bx0[0]:.4g} '
                f'ki={10 ** bx0[1]:.4g} kd={10 ** bx0[2]:.4g}  rmse={best_s[0]:.4f} N*m')
        else:
            log(f'  round {rnd}: {G} plants x {batch} sets')
    wall = (time.perf_counter() - t0) / G      # the batch's wall time, shared out
    return [TuneResult(sc.name, PidGains(*(float(10 ** v) for v in best_x[g])), best_s[g],
                       len(history[g]), history[g], wall) for g in range(G)]


def write_pid_gains(path, results: dict, command: str, existing: dict | None = None):
    """Write config/pid_gains.yaml: one entry per scenario, every value with unit and source."""
    entries = dict(existing or {})
    for name, res in results.items():
        entries[name] = res
    lines = ['# Tuned PID gains of the baseline (paper section V: "optimized to obtain the best '
             'result").',
             '# Written by `mr_arm tune-pid`; the comparison `--controller pid` uses these by '
             'default.',
             '# Each entry: minimum load-cell torque RMSE (after the scenario settle window) '
             'found by',
             '# the batched random search + box refinement of mr_actuator_ros.experiments.tuning,',
             '# and the command that produced it. `<scenario>`: the paper deployment (no '
             'actuation',
             '# delay); `ros:<scenario>`: the ROS deployment (experiments/deployment.py), used by '
             'the',
             '# torque_controller node.', '']
    for name in sorted(entries):
        e = entries[name]
        lines += [f'{name}:',
                  f'  command: "{e.get("command", command)}"   # - ; how these gains were '
                  'produced',
                  f'  kp_a_per_nm: {e["kp_a_per_nm"]:.6g}        # A/(N*m) ; proportional (tuned, '
                  'see header)',
                  f'  ki_a_per_nm_s: {e["ki_a_per_nm_s"]:.6g}      # A/(N*m*s) ; integral '
                  '(tuned)',
                  f'  kd_a_s_per_nm: {e["kd_a_s_per_nm"]:.6g}      # A*s/(N*m) ; derivative '
                  '(tuned)',
                  f'  rmse_nm: {e["rmse_nm"]:.6g}            # N*m ; RMSE of these gains in the '
                  'search (informational)',
                  f'  evaluated: {int(e["evaluated"])}               # - ; gain sets tried '
                  '(informational)']
    with open(path, 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
