"""Sensitivity of the ranking (``mr_arm experiment --offline --sensitivity``): adaptive / PID
RMSE against the plant values nobody has validated, one axis at a time:

- ``damping``: the modal damping ratio of the outputs held on their load cells (plant.yaml
  ``blocked_damping_ratio``, shipped 0.03);
- ``stiffness``: the load cells' stiffness, as a factor on the shipped value (±50 %);
- ``curve_error``: the NET torque-curve error at the operating point, the x-axis: for clutch c
  with sign s_c, the true fluid is the controllers' curve scaled so that

      p1 * tau_true(B_op) / (p1 * tau_curve(B_op + hall_offset)) - 1 = s_c * e,

  where B_op is the field at which the curve gives the operating torque (the scenario's mean
  desired clutch torque) and hall_offset the clutch's Hall offset (the controllers read the raw
  Hall sensor: no calibration).

The true fluid of every point is the controllers' curve scaled (no shape difference), so the
axis is exactly the error the sensorless loop cannot see. On the mount axes every clutch has
|e| = ``base_error`` (BASE_ERROR: a calibrated clutch). Each point is the mean over ``draws``
random sign draws of the clutches' errors (seeded; the same draws at every point: common random
numbers), each with its own sensor-noise seed. Nothing
is re-tuned: the PID runs its pid_gains.yaml gains, the adaptive loop its controller.yaml gains.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..control import load_pid_gains
from ..control.calibration_procedure import OP_TORQUE_NM
from ..model import load_plant_params
from ..model.profiles import with_mount
from .calibrate import field_at_torque
from .offline import run_closed_loop
from ..scenarios import get_scenario

AXES = {'damping': (0.03, 0.05, 0.1, 0.2),
        'stiffness': (0.5, 0.75, 1.0, 1.5),
        'curve_error': (0.0, 0.005, 0.01, 0.02, 0.04, 0.08)}


def operating_field_t(clutch, op_torque_nm: float) -> float:
    """|B| at which the controllers' curve gives ``op_torque_nm`` (eq. 5 yield torque), T."""
    return field_at_torque(clutch, clutch.fluid_datasheet, op_torque_nm)


def clutch_with_net_error(clutch, net_error: float, op_torque_nm: float):
    """The clutch with a true fluid = its curve scaled to the net error at the operating point
    (module docstring)."""
    ds = clutch.fluid_datasheet
    b_op = operating_field_t(clutch, op_torque_nm)
    read = float(ds.tau_y(b_op + clutch.hall_offset_t))
    k = (1.0 + net_error) * read / float(ds.tau_y(b_op))
    true = ds.perturbed(k)                    # the curve has no shape of its own: none kept
    true.name = f'{clutch.name} true fluid (net error {net_error:+.3f})'
    return dataclasses.replace(clutch, fluid_true=true)


def plant_for(pp, plant: str, *, errors, damping=None, stiffness=1.0):
    """PlantParams with per-clutch net errors ``errors`` and the mount's damping / stiffness."""
    op = OP_TORQUE_NM[plant]
    pp = with_mount(pp, stiffness_factor=stiffness, damping_ratio=damping, plants=(plant,))
    if plant == 'arm':
        cl = tuple(clutch_with_net_error(c, e, op) for c, e in zip(pp.arm.clutches, errors))
        return dataclasses.replace(pp, arm=dataclasses.replace(pp.arm, clutches=cl))
    return dataclasses.replace(pp, bench=dataclasses.replace(
        pp.bench, clutch=clutch_with_net_error(pp.bench.clutch, errors[0], op)))


# |net error| of every clutch on the mount axes: a calibrated clutch (mr_arm calibrate leaves
# 0.1-0.3 % at the arm's operating point, docs/results.md; 0.5 % allows for some
# drift), chosen here
BASE_ERROR = 0.005


def sensitivity(scenario: str, *, draws: int = 4, seed: int = 0, base_error: float = BASE_ERROR,
                axes: dict | None = None, duration_s: float | None = None, log=print) -> dict:
    """Run both controllers over every axis value and sign draw; the JSON-able result."""
    sc = get_scenario(scenario)
    if draws < 1:
        raise ValueError(f'draws: must be >= 1, got {draws}')
    if not (np.isfinite(base_error) and 0 <= base_error < 0.5):
        raise ValueError(f'base_error: must be in [0, 0.5), got {base_error!r}')
    axes = axes or AXES
    pp0 = load_plant_params()
    nc = 3 if sc.plant == 'arm' else 1
    rng = np.random.default_rng(seed)
    signs = rng.choice([-1.0, 1.0], size=(draws, nc))
    gains = load_pid_gains(sc.name)
    clutches = pp0.arm.clutches if sc.plant == 'arm' else (pp0.bench.clutch,)
    op = OP_TORQUE_NM[sc.plant]
    t0 = time.perf_counter()
    out = {}
    for axis, values in axes.items():
        if axis not in AXES:
            raise ValueError(f'axis: one of {sorted(AXES)}, got {axis!r}')
        rows = []
        for v in values:
            ratios, ra, rp = [], [], []
            for d in range(draws):
                e = v if axis == 'curve_error' else base_error
                pp = plant_for(pp0, sc.plant, errors=signs[d] * e,
                               damping=v if axis == 'damping' else None,
                               stiffness=v if axis == 'stiffness' else 1.0)
                a = float(run_closed_loop(sc, 'adaptive', seed=seed + d, plant_params=pp,
                                          duration_s=duration_s, record_params=False).rmse_nm()[0])
                p = float(run_closed_loop(sc, 'pid', seed=seed + d, plant_params=pp,
                                          pid_gains=gains, duration_s=duration_s,
                                          record_params=False).rmse_nm()[0])
                ra.append(a)
                rp.append(p)
                ratios.append(a / p)
            row = {'value': v, 'adaptive_rmse_nm': float(np.mean(ra)),
                   'pid_rmse_nm': float(np.mean(rp)), 'ratio_mean': float(np.mean(ratios)),
                   'ratio_min': float(np.min(ratios)), 'ratio_max': float(np.max(ratios)),
                   'ratios': ratios,
                   # an RMSE above the reference's amplitude: that loop does not track at all
                   'pid_unstable': bool(np.max(rp) > sc.amplitude_nm),
                   'adaptive_unstable': bool(np.max(ra) > sc.amplitude_nm)}
            rows.append(row)
            log(f'  {axis} {v:g}: adaptive {row["adaptive_rmse_nm"]:.4f} PID '
                f'{row["pid_rmse_nm"]:.4f} N*m, ratio {row["ratio_mean"]:.2f} '
                f'({row["ratio_min"]:.2f}-{row["ratio_max"]:.2f})')
        out[axis] = rows
    return {'scenario': sc.name, 'plant': sc.plant, 'draws': draws, 'seed': seed,
            'signs': signs.tolist(), 'base_error': base_error,
            'operating_point': {'torque_nm': op, 'field_t': {
                c.name: operating_field_t(c, op) for c in clutches}},
            'axes_defined': {
                'damping': 'modal damping ratio of the outputs on their load cells (shipped '
                           f'''{pp0.arm.blocked_damping_ratio if sc.plant == "arm"
                                else pp0.bench.blocked_damping_ratio:g})''',
                'stiffness': 'load-cell stiffness / shipped',
                'curve_error': 'net error |e| of each clutch\'s torque at the operating point, '
                               'p1*tau_true(B_op) / (p1*tau_curve(B_op + hall_offset)) - 1, sign '
                               'drawn per clutch'},
            'metric': 'load-cell torque RMSE after the settle window (N*m); ratio = adaptive / '
                      'PID per draw, mean over draws',
            'axes': out, 'wall_s': time.perf_counter() - t0}


def holds_where(result: dict, limit: float = 1.0) -> dict:
    """Per axis, the values at which every draw has adaptive/PID < ``limit`` (a point where
    the PID does not track at all counts, and is listed by :func:`unstable_where`)."""
    return {axis: [r['value'] for r in rows if r['ratio_max'] < limit]
            for axis, rows in result['axes'].items()}


def unstable_where(result: dict) -> dict:
    """Per axis, the values at which a controller's RMSE exceeds the reference amplitude."""
    return {axis: [(r['value'], 'PID' if r['pid_unstable'] else 'adaptive') for r in rows
                   if r['pid_unstable'] or r['adaptive_unstable']]
            for axis, rows in result['axes'].items()}


def sensitivity_figure(path, results: list):
    """adaptive / PID against each axis (mean, and the range over the draws), one line per
    scenario. PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    axes = list(AXES)
    fig, subs = plt.subplots(1, len(axes), figsize=(4.2 * len(axes), 3.8))
    labels = {'damping': 'mount damping ratio', 'stiffness': 'load-cell stiffness / shipped',
              'curve_error': 'net curve error at the operating point |e|'}
    for ax, axis in zip(subs, axes):
        for res in results:
            all_rows = res['axes'].get(axis, [])
            rows = [r for r in all_rows if not r['pid_unstable']]
            x = [r['value'] * (100 if axis == 'curve_error' else 1) for r in rows]
            y = [r['ratio_mean'] for r in rows]
            lo = [r['ratio_mean'] - r['ratio_min'] for r in rows]
            hi = [r['ratio_max'] - r['ratio_mean'] for r in rows]
            line = ax.errorbar(x, y, yerr=[lo, hi], fmt='o-', capsize=3, label=res['scenario'])
            bad = [r['value'] * (100 if axis == 'curve_error' else 1)
                   for r in all_rows if r['pid_unstable']]
            if bad:
                ax.plot(bad, [0.0] * len(bad), 'x', ms=9, color=line[0].get_color(),
                        label=f'{res["scenario"]}: PID does not track (gains not re-tuned)')
        ax.axhline(1.0, color='0.5', lw=0.8)
        ax.axhline(0.81, color='tab:red', ls='--', lw=0.8, label='paper (0.81)')
        ax.set_xlabel(labels[axis] + (' (%)' if axis == 'curve_error' else ''))
        ax.set_ylabel('RMSE adaptive / PID')
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7)
    fig.suptitle('sensitivity of the ranking: curves scaled to a net error at the operating point '
                 f'(|e| = {results[0]["base_error"]:.1%} on the mount axes), mean and range over '
                 'sign draws')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
