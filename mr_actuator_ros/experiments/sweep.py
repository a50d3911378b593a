"""Sweep of the datasheet-curve calibration error (``mr_arm experiment --offline --sweep-fluid-error``).

The sensorless (adaptive) controller's accuracy rests on the fluid curve it is given (the
"datasheet"/calibrated curve, eq. 5-6); the plant's TRUE fluid of each clutch differs from it by a
calibrated error (config/plant.yaml clutches.<c>.fluid_error: tau_true(B) = tau_scale *
tau_ds(b_scale * B)). The sweep value ``e`` is the LARGEST yield-stress error |tau_scale - 1| among
the scenario plant's clutches; every clutch's errors (tau_scale - 1, b_scale - 1) are scaled by
``e / e_shipped``, keeping their signs and proportions (e = e_shipped reproduces the shipped plant,
e = 0 a perfectly calibrated curve). Nothing is re-tuned: the PID uses its gains of
config/pid_gains.yaml; it closes its loop on the load cell and depends on the curve only through
its datasheet feed-forward (control/pid.py), which the sweep does not change (the datasheet curve
given to both controllers is fixed; only the plant's true fluid moves). Each value runs both
controllers on ``lanes`` batched plants (independent sensor-noise realisations, one seed).
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..control import load_pid_gains
from ..model import load_plant_params
from .offline import run_closed_loop
from .scenarios import get_scenario


def shipped_error(clutches) -> float:
    """Largest |tau_scale - 1| of the clutches' true fluids (the sweep's reference value)."""
    return max(abs(c.fluid_true.tau_scale / c.fluid_datasheet.tau_scale - 1.0) for c in clutches)


def _scaled_clutch(c, s: float):
    ds = c.fluid_datasheet
    ts = c.fluid_true.tau_scale / ds.tau_scale
    bs = c.fluid_true.b_scale / ds.b_scale
    ft = ds.perturbed(1.0 + s * (ts - 1.0), 1.0 + s * (bs - 1.0))
    ft.name = f'{c.name} true fluid (error x{s:g})'
    return dataclasses.replace(c, fluid_true=ft)


def plant_with_fluid_error(pp, plant: str, error: float):
    """PlantParams whose ``plant`` ('arm'|'bench') clutches have their true-fluid errors scaled so
    that the largest |tau_scale - 1| equals ``error`` (see the module docstring)."""
    if not (np.isfinite(error) and error >= 0.0):
        raise ValueError(f'fluid error: must be a finite number >= 0, got {error!r}')
    if plant == 'arm':
        ref = shipped_error(pp.arm.clutches)
        s = error / ref
        arm = dataclasses.replace(pp.arm, clutches=tuple(_scaled_clutch(c, s) for c in pp.arm.clutches))
        return dataclasses.replace(pp, arm=arm), s
    ref = shipped_error([pp.bench.clutch])
    s = error / ref
    bench = dataclasses.replace(pp.bench, clutch=_scaled_clutch(pp.bench.clutch, s))
    return dataclasses.replace(pp, bench=bench), s


def fluid_error_sweep(scenario: str, errors, *, lanes: int = 4, seed: int = 0,
                      duration_s: float | None = None, log=print) -> dict:
    """Run both controllers at each fluid error; returns the JSON-able result (see module doc)."""
    sc = get_scenario(scenario)
    errors = [float(e) for e in errors]
    if not errors:
        raise ValueError('fluid error sweep: give at least one value')
    if lanes < 1:
        raise ValueError(f'lanes: must be >= 1, got {lanes}')
    pp0 = load_plant_params()
    clutches = pp0.arm.clutches if sc.plant == 'arm' else [pp0.bench.clutch]
    e_ship = shipped_error(clutches)
    gains = load_pid_gains(sc.name)
    t0 = time.perf_counter()
    rows = []
    for e in errors:
        pp, s = plant_with_fluid_error(pp0, sc.plant, e)
        cl = pp.arm.clutches if sc.plant == 'arm' else [pp.bench.clutch]
        row = {'fluid_error': e, 'scale_vs_shipped': s,
               'tau_scale': [c.fluid_true.tau_scale for c in cl],
               'b_scale': [c.fluid_true.b_scale for c in cl]}
        for ctl in ('adaptive', 'pid'):
            r = run_closed_loop(sc, ctl, n=lanes, seed=seed, duration_s=duration_s,
                                pid_gains=gains if ctl == 'pid' else None, plant_params=pp,
                                record_params=False)
            m, mt = r.rmse_nm(), r.rmse_true_nm()
            row[ctl] = {'rmse_nm': float(np.mean(m)), 'rmse_nm_lanes': m.tolist(),
                        'rmse_nm_std': float(np.std(m)), 'rmse_true_nm': float(np.mean(mt))}
        row['ratio_adaptive_over_pid'] = row['adaptive']['rmse_nm'] / row['pid']['rmse_nm']
        rows.append(row)
        log(f'  fluid error {e:6.3f} (x{s:.2f} shipped): adaptive {row["adaptive"]["rmse_nm"]:.4f} '
            f'PID {row["pid"]["rmse_nm"]:.4f} N*m  ratio {row["ratio_adaptive_over_pid"]:.2f}')
    return {'scenario': sc.name, 'plant': sc.plant, 'shipped_fluid_error': e_ship,
            'lanes': lanes, 'seed': seed, 'pid_gains': dataclasses.asdict(gains)
            if dataclasses.is_dataclass(gains) else str(gains),
            'metric': 'load-cell torque RMSE after the settle window, mean over lanes (N*m)',
            'rows': rows, 'wall_s': time.perf_counter() - t0}


def sweep_figure(path, result: dict):
    """RMSE of both controllers vs the fluid error (left) and their ratio (right). PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows = result['rows']
    e = np.array([r['fluid_error'] for r in rows]) * 100.0
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    for ctl, mk, col in (('adaptive', 'o-', 'tab:blue'), ('pid', 's-', 'tab:green')):
        y = np.array([r[ctl]['rmse_nm'] for r in rows])
        sd = np.array([r[ctl]['rmse_nm_std'] for r in rows])
        a1.errorbar(e, y, yerr=sd, fmt=mk, color=col, capsize=3, label=f'{ctl} (load cell)')
        yt = np.array([r[ctl]['rmse_true_nm'] for r in rows])
        a1.plot(e, yt, mk[0] + ':', color=col, alpha=0.5, label=f'{ctl} (true torque)')
    a1.axvline(result['shipped_fluid_error'] * 100.0, color='0.6', ls='--', lw=0.8, label='shipped')
    a1.set_xlabel('datasheet-curve error: max |tau_scale - 1| (%)')
    a1.set_ylabel('torque RMSE (N*m)')
    a1.grid(True, lw=0.3)
    a1.legend(fontsize=8)
    a2.plot(e, [r['ratio_adaptive_over_pid'] for r in rows], 'k^-')
    a2.axhline(1.0, color='0.5', lw=0.8)
    a2.axhline(0.81, color='tab:red', ls='--', lw=0.8, label='paper (0.81)')
    a2.set_xlabel('datasheet-curve error: max |tau_scale - 1| (%)')
    a2.set_ylabel('RMSE adaptive / PID')
    a2.grid(True, lw=0.3)
    a2.legend(fontsize=8)
    fig.suptitle(f'{result["scenario"]}: sensorless vs load-cell PID as the curve error grows')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
