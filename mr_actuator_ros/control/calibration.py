"""A clutch calibration: what a lab measures once, with the load cell, before it runs sensorless.

For each clutch it holds
- ``hall_zero_t``: the Hall reading at zero current after demagnetisation (T), subtracted from
  every reading;
- a calibrated yield-stress curve tau_y(|B|) (Pa) on the controller's B grid, which replaces the
  datasheet curve in eq. 6 and eq. 12 (``TabulatedCurve.table()``: what the controllers read).

:func:`fit_curve` makes that curve from samples only: zeroed Hall readings and the yield stress
the load cell shows (the clutch torque over the known geometry factor p1 of eq. 5). The
procedure that produces the samples (current ramps, demagnetisation) is
experiments/calibrate.py. A calibration is stored as YAML (:meth:`Calibration.save`,
:func:`load_calibration`) and loaded by ``mr_arm experiment --calibration FILE`` and the
torque_controller's ``calibration_file`` parameter.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

FORMAT = 'mr_actuator_ros/calibration-1'


class TabulatedCurve:
    """A yield-stress curve given as a table: ``table()`` -> (b_grid_t, tau_pa, dtau_pa_t), the
    interface the controllers read (control/_curve.py). dtau is the table's slope (>= 0)."""

    def __init__(self, b_grid_t, tau_pa, name: str = 'calibrated'):
        b = np.ascontiguousarray(np.asarray(b_grid_t, dtype=np.float64))
        tau = np.ascontiguousarray(np.asarray(tau_pa, dtype=np.float64))
        if b.ndim != 1 or b.shape != tau.shape or b.size < 2:
            raise ValueError(f'{name}: b_grid_t and tau_pa must be 1-D of one length >= 2')
        if not (np.all(np.isfinite(b)) and np.all(np.isfinite(tau))):
            raise ValueError(f'{name}: NaN or inf in the table')
        if np.any(np.diff(b) <= 0) or np.any(np.diff(tau) < 0):
            raise ValueError(f'{name}: b must ascend and tau_y must not decrease')
        self.name = name
        self._b, self._tau = b, tau
        self._dtau = np.maximum(np.gradient(tau, b), 0.0)

    def table(self):
        return self._b.copy(), self._tau.copy(), self._dtau.copy()

    def tau_y(self, b_t):
        """tau_y(|B|), Pa (linear interpolation, held at the table's ends)."""
        return np.interp(np.abs(np.asarray(b_t, dtype=float)), self._b, self._tau)

    def __repr__(self):
        return f'TabulatedCurve({self.name!r}, {self._b.size} points to {self._b[-1]:g} T)'


@dataclass
class ClutchCalibration:
    """One clutch's calibration (module docstring). ``b_fit_max_t``: the highest |B| the ramp
    reached; beyond it the curve is the datasheet curve scaled to meet the fit there."""
    name: str
    hall_zero_t: float
    b_grid_t: np.ndarray
    tau_pa: np.ndarray
    b_fit_max_t: float
    figures: dict = field(default_factory=dict)

    def curve(self) -> TabulatedCurve:
        return TabulatedCurve(self.b_grid_t, self.tau_pa, f'{self.name} calibrated')


@dataclass
class Calibration:
    """Calibrations of a plant's clutches (``plant``: 'arm' or 'bench'), by clutch name."""
    plant: str
    clutches: dict
    procedure: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.plant not in ('arm', 'bench'):
            raise ValueError(f"calibration: plant must be 'arm' or 'bench', got {self.plant!r}")

    def for_clutches(self, names) -> list:
        """The ClutchCalibration of each name, in order; a missing one is an error naming it."""
        missing = [n for n in names if n not in self.clutches]
        if missing:
            raise ValueError(f'calibration ({self.plant}) has no clutch {missing} '
                             f'(it has {sorted(self.clutches)})')
        return [self.clutches[n] for n in names]

    def save(self, path) -> None:
        doc = {'format': FORMAT, 'plant': self.plant, 'procedure': self.procedure,
               'clutches': {}}
        for name, c in self.clutches.items():
            doc['clutches'][name] = {
                'hall_zero_t': float(c.hall_zero_t),
                'b_fit_max_t': float(c.b_fit_max_t),
                'figures': {k: float(v) if isinstance(v, (float, np.floating)) else v
                            for k, v in c.figures.items()},
                # full precision: a run from the file equals a run from this object
                'b_grid_t': [float(x) for x in c.b_grid_t],
                'tau_pa': [float(x) for x in c.tau_pa]}
        Path(path).write_text(
            '# mr_arm calibrate: per clutch, the Hall zero (T, subtracted from every '
            'reading) and\n'
            '# the calibrated yield stress tau_pa (Pa) on b_grid_t (|B|, T), which replaces the\n'
            '# datasheet curve in the controllers (control/calibration.py)\n'
            + yaml.safe_dump(doc, sort_keys=False, width=100, default_flow_style=None))


def file_sha256(path) -> str:
    """The hex SHA-256 of a file's bytes: which calibration a run used, in its diagnostics and
    bag."""
    import hashlib
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_calibration(path, plant: str | None = None) -> Calibration:
    """Read a calibration YAML; a malformed file is a ValueError naming the file and the key."""
    where = str(path)
    try:
        doc = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f'{where}: cannot read the calibration: {exc.strerror}') from None
    except yaml.YAMLError as exc:
        raise ValueError(f'{where}: not YAML: {exc}') from None
    if not isinstance(doc, dict) or doc.get('format') != FORMAT:
        raise ValueError(f'{where}: not a calibration file (format: {FORMAT!r} expected)')
    if plant is not None and doc.get('plant') != plant:
        raise ValueError(f'{where}: a calibration of the {doc.get("plant")!r} plant, '
                         f'not of the {plant!r} one')
    if not isinstance(doc.get('clutches'), dict) or not isinstance(doc.get('procedure', {}), dict):
        raise ValueError(f'{where}: clutches (and procedure) must be mappings')
    clutches = {}
    for name, c in doc['clutches'].items():
        key = f'{where}: clutches.{name}'
        if not isinstance(c, dict):
            raise ValueError(f'{key}: must be a mapping')
        try:
            zero = float(c['hall_zero_t'])
            bmax = float(c['b_fit_max_t'])
            cal = ClutchCalibration(name, zero, np.asarray(c['b_grid_t'], dtype=float),
                                    np.asarray(c['tau_pa'], dtype=float), bmax,
                                    dict(c.get('figures') or {}))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f'{key}: {exc!r}') from None
        if not (math.isfinite(zero) and abs(zero) < 0.1):
            raise ValueError(f'{key}.hall_zero_t: {zero!r} T is not a plausible zero (|x| < 0.1)')
        try:
            cal.curve()
        except ValueError as exc:
            raise ValueError(f'{key}: {exc}') from None
        clutches[name] = cal
    if not clutches:
        raise ValueError(f'{where}: no clutches')
    grids = [c.b_grid_t for c in clutches.values()]
    if any(g.shape != grids[0].shape or not np.array_equal(g, grids[0]) for g in grids[1:]):
        raise ValueError(f'{where}: every clutch must have the same b_grid_t (one table layout)')
    try:
        return Calibration(str(doc.get('plant')), clutches, dict(doc.get('procedure') or {}))
    except ValueError as exc:
        raise ValueError(f'{where}: {exc}') from None


def isotonic(y: np.ndarray, w: np.ndarray | None = None) -> np.ndarray:
    """The non-decreasing sequence nearest to y in weighted least squares (pool adjacent
    violators)."""
    y = np.asarray(y, dtype=float)
    w = np.ones_like(y) if w is None else np.asarray(w, dtype=float)
    vals, wts, lens = [], [], []
    for yi, wi in zip(y, w):
        vals.append(yi)
        wts.append(wi)
        lens.append(1)
        while len(vals) > 1 and vals[-2] > vals[-1]:
            v2, w2, l2 = vals.pop(), wts.pop(), lens.pop()
            v1, w1, l1 = vals.pop(), wts.pop(), lens.pop()
            wt = w1 + w2
            vals.append((v1 * w1 + v2 * w2) / wt)
            wts.append(wt)
            lens.append(l1 + l2)
    return np.repeat(vals, lens)


def fit_curve(b_t, tau_pa, rising, base_curve, bin_t: float = 0.01, min_samples: int = 5):
    """The calibrated tau_y table on ``base_curve``'s grid from ramp samples.

    ``b_t``: zeroed Hall readings (T; |B| is used); ``tau_pa``: the yield stress the load cell
    shows at those samples (Pa); ``rising``: bool per sample, True on the up-ramp. Each branch
    is averaged in bins of ``bin_t``; the calibrated value of a bin is the mean of its two
    branches (the hysteresis of the measurement chain cancels), of one where only one has
    samples. The bins are made non-decreasing (isotonic), interpolated on the grid from
    (0, 0), and beyond the highest bin continued as ``base_curve`` scaled to meet it.
    Returns (b_grid_t, tau_pa table, b_fit_max_t, fit residual RMS in Pa)."""
    b = np.abs(np.asarray(b_t, dtype=float))
    tau = np.asarray(tau_pa, dtype=float)
    up = np.asarray(rising, dtype=bool)
    if not (b.shape == tau.shape == up.shape and b.ndim == 1 and b.size >= 10):
        raise ValueError('fit_curve: b_t, tau_pa, rising must be 1-D of one length >= 10')
    grid, base_tau, _ = base_curve.table()
    edges = np.arange(0.0, b.max() + bin_t, bin_t)
    idx = np.clip(np.digitize(b, edges) - 1, 0, len(edges) - 2)
    nb = len(edges) - 1
    means = []
    for branch in (up, ~up):
        cnt = np.bincount(idx[branch], minlength=nb)
        s = np.bincount(idx[branch], weights=tau[branch], minlength=nb)
        with np.errstate(invalid='ignore', divide='ignore'):
            means.append(np.where(cnt >= min_samples, s / np.maximum(cnt, 1), np.nan))
    both = np.nanmean(np.vstack(means), axis=0) if nb else np.array([])
    centres = 0.5 * (edges[:-1] + edges[1:])
    ok = np.isfinite(both)
    if ok.sum() < 3:
        raise ValueError('fit_curve: the ramp covered fewer than 3 field bins')
    bc, tc = centres[ok], isotonic(both[ok], np.bincount(idx, minlength=nb)[ok])
    tc = np.maximum(tc, 0.0)
    b_max = float(bc[-1])
    xs, ys = np.concatenate([[0.0], bc]), np.concatenate([[0.0], tc])
    table = np.interp(grid, xs, ys)
    ref = float(np.interp(b_max, grid, base_tau))
    scale = tc[-1] / ref if ref > 0 else 1.0
    beyond = grid > b_max
    table[beyond] = np.maximum(base_tau[beyond] * scale, tc[-1])
    table = np.maximum.accumulate(table)
    resid = tau - np.interp(b, grid, table)
    return grid, table, b_max, float(np.sqrt(np.mean(resid[b <= b_max] ** 2)))
