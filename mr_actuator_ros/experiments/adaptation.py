"""The adaptive loop at steady state: the adapted parameters of eq. 15-16 over a long run beside
the tracking error, per window, and the variants that tell what their walk follows.

A run (:func:`adaptation_run`) is one calibrated scenario with the adaptive controller (and the
PID beside it, on the same plant and calibration) for ``duration_s``; it reports per window of
``window_s``:

- the tracking RMSE (load cell against the reference, as the paper table's), both controllers;
- per clutch, the RMS of the estimated-torque error e_T = T_d - T_hat (eq. 6: what the law
  drives to zero, Theorem 1's bound) and of the true clutch-torque error T_d - T;
- per clutch, the adapted parameters v_hat (eq. 15) and alpha_hat_i (eq. 16) at the window's end
  and their change over it.

Variants (``variant``), each one factor away from the calibration as made:

- ``as_made``: the calibration of experiments/calibrate.py (seeded) on the shipped plant;
- ``true_curve``: the controller is given each clutch's TRUE fluid curve and Hall offset (no
  curve error left; the plant is the shipped one);
- ``no_noise``: the plant's Hall and load-cell noise set to 0 (the ADC quanta stay), with the
  calibration as made on the shipped (noisy) plant, so that only the loop's noise goes;
- ``true_curve_no_noise``: both (what is left is the law's structure: the polynomial of eq. 10
  for a hysteresis operator, eq. 9's epsilon(B), and the plant's dynamics eq. 6 omits);
- ``narrow_loop``: as ``true_curve_no_noise`` on a plant whose Jiles-Atherton pinning k is
  NARROW_LOOP_K times the shipped (a loop that narrow; the same anhysteretic curve): what the
  hysteresis loop itself does to the law.

The law (``law``): ``default`` (config/controller.yaml as shipped), ``paper`` (robust.enabled =
false: the paper's plain eq. 15/16), or the default with the sigma-modification
(``sigma_per_s`` > 0, see control/adaptive.py).

Settling rule (:func:`settled_at`): the parameters have settled at the start of the first window
from which every later window's change of every parameter, normalised, stays below
``threshold``: |dv_hat| / |v_hat0| and |dalpha_i| B_REF^i / max_k(|alpha0_k| B_REF^k), B_REF =
0.5 T (the arm's fields run 0.2-0.7 T).
"""
from __future__ import annotations

import numpy as np

from ..control import load_controller_params, load_pid_gains
from ..control.calibration import Calibration, ClutchCalibration
from ..model import CLUTCHES, load_plant_params
from ..model.params import replace
from ..scenarios import get_scenario
from . import deployment as dep
from .calibrate import calibrate
from .offline import run_closed_loop

VARIANTS = ('as_made', 'true_curve', 'no_noise', 'true_curve_no_noise', 'narrow_loop')
NARROW_LOOP_K = 0.05   # - ; variant narrow_loop: the JA pinning k_a_m factor (chosen here)
LAWS = ('default', 'paper', 'sigma')
B_REF_T = 0.5          # T ; field scale of the normalised alpha change (settling rule)


def true_calibration(plant: str, plant_params) -> Calibration:
    """A Calibration holding each clutch's TRUE fluid curve (on its own table's grid) and its true
    Hall offset: a controller given it has no curve error and no Hall-zero error left."""
    clutches = plant_params.arm.clutches if plant == 'arm' else [plant_params.bench.clutch]
    out = {}
    for c in clutches:
        b, tau, _ = c.fluid_true.table()
        out[c.name] = ClutchCalibration(c.name, float(c.hall_offset_t), np.asarray(b),
                                        np.asarray(tau), float(b[-1]),
                                        {'source': 'the plant\'s true fluid (adaptation report)'})
    return Calibration(plant, out, {'source': 'true curve'})


def noiseless(plant_params):
    """The plant with its Hall and load-cell noise at 0 (ADC quanta kept), arm and bench."""
    def quiet(p):
        return replace(p, hall=replace(p.hall, noise_std_t=0.0),
                       load_cell=replace(p.load_cell, noise_std_nm=0.0))
    return replace(plant_params, arm=quiet(plant_params.arm), bench=quiet(plant_params.bench))


def narrow_loop(plant_params, factor: float = NARROW_LOOP_K):
    """The plant with every clutch's Jiles-Atherton pinning k_a_m times ``factor``."""
    def clutch(c):
        return replace(c, k_a_m=c.k_a_m * factor)
    arm, bench = plant_params.arm, plant_params.bench
    return replace(plant_params,
                   arm=replace(arm, clutches=tuple(clutch(c) for c in arm.clutches)),
                   bench=replace(bench, clutch=clutch(bench.clutch)))


def law_params(cp, law: str, sigma_per_s: float | None = None):
    """ControllerParams ``cp`` with the adaptive law ``law`` (module docstring)."""
    if law not in LAWS:
        raise ValueError(f'law: must be one of {LAWS}, got {law!r}')
    a = cp.adaptive
    if law == 'paper':
        a = replace(a, robust=replace(a.robust, enabled=False))
    elif law == 'sigma':
        if not (sigma_per_s is not None and np.isfinite(sigma_per_s) and sigma_per_s > 0):
            raise ValueError(f'law sigma: sigma_per_s must be > 0, got {sigma_per_s}')
        a = replace(a, robust=replace(a.robust, enabled=True, sigma_per_s=float(sigma_per_s)))
    return replace(cp, adaptive=a)


def settled_at(t_end_s, v_hat, alpha, v0, alpha0, threshold: float = 0.01):
    """The settling rule of the module docstring on window-end samples: ``v_hat`` (W+1, nc),
    ``alpha`` (W+1, nc, m+1) at the window edges ``t_end_s`` (W+1,) (the first: the start);
    returns (t_s or None, the normalised change per window (W,))."""
    v_hat, alpha = np.asarray(v_hat), np.asarray(alpha)
    mp1 = alpha.shape[-1]
    bp = B_REF_T ** np.arange(mp1)
    a_scale = np.max(np.abs(np.asarray(alpha0, float)) * bp)
    dv = np.abs(np.diff(v_hat, axis=0)) / abs(v0)
    da = np.abs(np.diff(alpha, axis=0)) * bp / a_scale
    change = np.maximum(dv.max(axis=1), da.max(axis=(1, 2)))
    ok = change < threshold
    for w in range(len(ok)):
        if ok[w:].all():
            return float(t_end_s[w]), change
    return None, change


def _windows(t, duration_s, window_s):
    edges = np.arange(0.0, duration_s + 1e-9, window_s)
    return [(lo, hi, (t >= lo) & (t < hi)) for lo, hi in zip(edges[:-1], edges[1:])]


def adaptation_run(scenario: str, variant: str = 'as_made', law: str = 'default', *,
                   sigma_per_s: float | None = None, duration_s: float = 180.0,
                   window_s: float = 10.0, seed: int = 0, threshold: float = 0.01,
                   with_pid: bool = True, keep_series: bool = False) -> dict:
    """One run of the adaptation report (module docstring): a JSON-able dict; with
    ``keep_series`` also '_series' (the decimated parameters, for the plot)."""
    if variant not in VARIANTS:
        raise ValueError(f'variant: must be one of {VARIANTS}, got {variant!r}')
    sc = dep.scenario_for(get_scenario(scenario), 'paper')
    pp0 = load_plant_params()
    if variant == 'narrow_loop':
        pp0 = narrow_loop(pp0)
    cal = (true_calibration(sc.plant, pp0) if variant in ('true_curve', 'true_curve_no_noise',
                                                          'narrow_loop')
           else calibrate(sc.plant, seed=seed, plant_params=pp0))
    pp = noiseless(pp0) if variant in ('no_noise', 'true_curve_no_noise', 'narrow_loop') else pp0
    cp0 = dep.controller_params_for(load_controller_params(
        plant=sc.plant, section=sc.controller_section or None), 'paper')
    cp = law_params(cp0, law, sigma_per_s)
    res = run_closed_loop(sc, 'adaptive', seed=seed, duration_s=duration_s, plant_params=pp,
                          controller_params=cp, calibration=cal)
    pid = None
    if with_pid:
        pid = run_closed_loop(sc, 'pid', seed=seed, duration_s=duration_s, plant_params=pp,
                              controller_params=cp0, calibration=cal,
                              pid_gains=load_pid_gains(dep.pid_key(scenario, 'paper')))
    names = list(CLUTCHES) if sc.plant == 'arm' else ['bench']
    t = res.t_s
    ref = np.broadcast_to(res.desired_nm, res.measured_nm.shape)[0]
    e_lc = res.measured_nm[0] - ref
    e_pid = None if pid is None else pid.measured_nm[0] - ref
    e_hat = res.clutch_desired_nm[0] - res.estimate_nm[0]          # (N, nc): e_T of eq. 6
    e_true = res.clutch_desired_nm[0] - res.clutch_true_nm[0]
    tp, vh, al = res.t_params_s, res.v_hat[0], res.alpha[0]
    wins = []
    edges_v, edges_a, edges_t = [vh[0]], [al[0]], [0.0]       # the prior, then window means
    for lo, hi, m in _windows(t, duration_s, window_s):
        k = min(np.searchsorted(tp, hi) - 1, len(tp) - 1)
        mp = (tp >= lo) & (tp < hi)
        # the window's mean: alpha_hat swings within each period of the reference (it follows
        # the loop's branch), so the drift is the mean's
        edges_v.append(vh[mp].mean(axis=0))
        edges_a.append(al[mp].mean(axis=0))
        edges_t.append(hi)
        w = {'t0_s': lo, 't1_s': hi,
             'adaptive_rmse_nm': float(np.sqrt(np.mean(e_lc[m] ** 2))),
             'pid_rmse_nm': None if e_pid is None else float(np.sqrt(np.mean(e_pid[m] ** 2))),
             'e_T_rms_nm': dict(zip(names, np.sqrt(np.mean(e_hat[m] ** 2, axis=0)).tolist())),
             'true_error_rms_nm': dict(zip(names,
                                           np.sqrt(np.mean(e_true[m] ** 2, axis=0)).tolist())),
             'v_hat_end': dict(zip(names, vh[k].tolist())),
             'alpha_end': dict(zip(names, al[k].tolist())),
             'v_hat_mean': dict(zip(names, edges_v[-1].tolist())),
             'alpha_mean': dict(zip(names, edges_a[-1].tolist())),
             'alpha_min': dict(zip(names, al[mp].min(axis=0).tolist())),
             'alpha_max': dict(zip(names, al[mp].max(axis=0).tolist()))}
        wins.append(w)
    a = cp.adaptive
    # the rule on the windows' means, from the first window's (the start is the prior)
    t_set, change = settled_at(edges_t[1:], edges_v[1:], edges_a[1:], a.v_hat0, a.alpha0,
                               threshold)
    for w, c in zip(wins[1:], change):
        w['param_change'] = float(c)

    def span(lo, hi=None):
        m = (t >= lo) & (t < (hi if hi is not None else np.inf))
        out = {'t0_s': lo, 't1_s': hi if hi is not None else duration_s,
               'adaptive_rmse_nm': float(np.sqrt(np.mean(e_lc[m] ** 2)))}
        if e_pid is not None:
            out['pid_rmse_nm'] = float(np.sqrt(np.mean(e_pid[m] ** 2)))
            out['ratio'] = out['adaptive_rmse_nm'] / out['pid_rmse_nm']
        out['e_T_rms_nm'] = dict(zip(names, np.sqrt(np.mean(e_hat[m] ** 2, axis=0)).tolist()))
        return out

    r = a.robust
    out = {'scenario': scenario, 'variant': variant, 'law': law, 'seed': seed,
           'duration_s': duration_s, 'window_s': window_s, 'clutches': names,
           'robust': {'enabled': r.enabled, 'projection': r.projection,
                      'v_hat_bounds_a_s_t': [r.v_hat_min, r.v_hat_max],
                      'alpha_abs_max': list(r.alpha_abs_max), 'sigma_per_s': r.sigma_per_s},
           'prior': {'v_hat0': a.v_hat0, 'alpha0': list(a.alpha0)},
           'settle_rule': {'threshold': threshold, 'b_ref_t': B_REF_T, 'settled_at_s': t_set},
           'short': span(sc.settle_s, sc.duration_s),
           'long': span(min(60.0, duration_s / 3), None),
           'after_settled': None if t_set is None else span(max(t_set, sc.settle_s), None),
           'windows': wins,
           'final': {'v_hat': dict(zip(names, vh[-1].tolist())),
                     'alpha': dict(zip(names, al[-1].tolist())),
                     'v_hat_mean': wins[-1]['v_hat_mean'], 'alpha_mean': wins[-1]['alpha_mean']}}
    if keep_series:
        out['_series'] = {'t_params_s': tp, 'v_hat': vh, 'alpha': al}
    return out


def adaptation_figure(path, runs: list, title: str):
    """One column per clutch: v_hat, alpha_0, alpha_1 ... over time, one line per run; the last
    row the windowed tracking RMSE (adaptive, solid; PID, dotted) and e_T RMS (dashed). ``runs``:
    adaptation_run results with '_series'. Returns the path."""
    from ..analysis.plots import _plt
    from pathlib import Path
    plt = _plt()
    names = runs[0]['clutches']
    mp1 = runs[0]['_series']['alpha'].shape[-1]
    nrow = 2 + mp1
    fig, axes = plt.subplots(nrow, len(names), figsize=(4.2 * len(names), 1.9 * nrow),
                             squeeze=False, sharex=True)
    colors = plt.rcParams['axes.prop_cycle'].by_key()['color']
    for i, run in enumerate(runs):
        s, col = run['_series'], colors[i % len(colors)]
        label = f'{run["variant"]}, {run["law"]}'
        tw = [0.5 * (w['t0_s'] + w['t1_s']) for w in run['windows']]
        dec = max(1, len(s['t_params_s']) // 2000)
        for c, name in enumerate(names):
            axes[0, c].plot(s['t_params_s'][::dec], s['v_hat'][::dec, c], color=col, lw=0.8,
                            label=label)
            for k in range(mp1):
                # alpha_hat swings within each period: its window's range and mean
                ax = axes[1 + k, c]
                ax.fill_between(tw, [w['alpha_min'][name][k] for w in run['windows']],
                                [w['alpha_max'][name][k] for w in run['windows']], color=col,
                                alpha=0.15, lw=0)
                ax.plot(tw, [w['alpha_mean'][name][k] for w in run['windows']], color=col,
                        lw=1.0)
            axes[-1, c].plot(tw, [w['e_T_rms_nm'][name] for w in run['windows']], '--',
                             color=col, lw=0.8)
        axes[-1, 0].plot(tw, [w['adaptive_rmse_nm'] for w in run['windows']], '-o', ms=2,
                         color=col, lw=1.0)
        if run['windows'][0]['pid_rmse_nm'] is not None:
            axes[-1, 0].plot(tw, [w['pid_rmse_nm'] for w in run['windows']], ':', color=col,
                             lw=1.0)
    for c, name in enumerate(names):
        axes[0, c].set_title(f'{name}: v_hat (eq. 15), A*s/T', fontsize=9)
        for k in range(mp1):
            axes[1 + k, c].set_title(f'alpha_hat_{k} (eq. 16), T/s per T^{k}: window mean, '
                                     'range', fontsize=8)
        axes[-1, c].set_title('e_T RMS (dashed)' + (
            '; joint RMSE: adaptive (o), PID (dotted)' if c == 0 else ''), fontsize=8)
        axes[-1, c].set_ylabel('N*m')
        axes[-1, c].set_xlabel('time (s)')
        for r in range(nrow):
            axes[r, c].grid(True, lw=0.3)
    axes[0, 0].legend(fontsize=6)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return Path(path)
