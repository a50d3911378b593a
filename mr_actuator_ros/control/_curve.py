"""Numba helpers on a tabulated fluid curve (the manufacturer/datasheet tau_y(B) given to
controllers).

A controller receives a ``FluidCurve`` (model/fluid.py) and uses only its ``table()``:
``(b_grid_t, tau_grid_pa, dtau_grid_pa_t)``, ascending in B >= 0. Lookups here are linear
interpolation of both tau_y and d tau_y/dB on that grid (binary search, so any ascending grid
works), clamped at the ends. The curve is even in B: callers pass |B|.

These are deliberately local to control/ so the controllers do not depend on the interpolation
details of the plant's own helper; both read the same table.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from ..jit import njit


class ClutchLanes(NamedTuple):
    """Per-lane (n,) constants both controllers' kernels read: eq. 6's p1 (m^3) and p2
    (N*m*s/rad), the current limits i_min, i_max (A), and delta (Pa/T), the floor of the
    regularised 1/g. The kernels take it as a plain tuple in this order."""
    p1: np.ndarray
    p2: np.ndarray
    i_min: np.ndarray
    i_max: np.ndarray
    delta: np.ndarray


class CurveTables(NamedTuple):
    """The datasheet curve on its grid (curve_tables): b_grid (g,) T, tau (k,g) Pa, dtau (k,g)
    Pa/T, rows (n,) int64, the row of each lane. The kernels take it as a plain tuple."""
    b_grid: np.ndarray
    tau_grid: np.ndarray
    dtau_grid: np.ndarray
    rows: np.ndarray


def curve_table(fluid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The (b_grid_t, tau_grid_pa, dtau_grid_pa_t) float64 arrays of a FluidCurve, checked."""
    if not hasattr(fluid, 'table'):
        raise TypeError('fluid curve must have a table() method (FluidCurve), '
                        f'got {type(fluid).__name__}')
    b, tau, dtau = (np.ascontiguousarray(np.asarray(x, dtype=np.float64)) for x in fluid.table())
    if b.ndim != 1 or b.shape != tau.shape or b.shape != dtau.shape or b.size < 2:
        raise ValueError('fluid table(): b, tau, dtau must be 1-D arrays of the same length >= 2')
    if not (np.all(np.isfinite(b)) and np.all(np.isfinite(tau)) and np.all(np.isfinite(dtau))):
        raise ValueError('fluid table(): contains NaN or inf')
    if np.any(np.diff(b) <= 0):
        raise ValueError('fluid table(): b grid must be strictly ascending')
    if np.any(np.diff(tau) < 0):
        raise ValueError('fluid table(): tau_y must be non-decreasing in |B| (cannot invert it)')
    return b, tau, dtau


def curve_tables(fluid, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Tables for n controller lanes: ``fluid`` is one curve for all lanes or a sequence of n
    (e.g. per-clutch calibrated curves, control/calibration.py) on one B grid. Returns
    (b_grid (g,), tau (k, g) Pa, dtau (k, g) Pa/T, rows (n,) int64: lane j uses row rows[j])."""
    curves = list(fluid) if isinstance(fluid, (list, tuple)) else [fluid]
    if len(curves) not in (1, n):
        raise ValueError(f'fluid: one curve or one per lane ({n}), got {len(curves)}')
    uniq, rows = [], []
    for c in curves:
        for k, u in enumerate(uniq):
            if u is c:
                rows.append(k)
                break
        else:
            rows.append(len(uniq))
            uniq.append(c)
    tabs = [curve_table(c) for c in uniq]
    b = tabs[0][0]
    for t in tabs[1:]:
        if t[0].shape != b.shape or not np.array_equal(t[0], b):
            raise ValueError('fluid: per-lane curves must share one B grid')
    tau = np.ascontiguousarray(np.stack([t[1] for t in tabs]))
    dtau = np.ascontiguousarray(np.stack([t[2] for t in tabs]))
    rows = np.asarray(rows * n if len(curves) == 1 else rows, dtype=np.int64)
    return b, tau, dtau, np.ascontiguousarray(rows)


@njit(cache=True, inline='always')
def _find(grid, x):
    """Index k with grid[k] <= x < grid[k+1] (clamped to 0 .. len-2)."""
    lo = 0
    hi = grid.shape[0] - 1
    if x <= grid[0]:
        return 0
    if x >= grid[hi]:
        return hi - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if grid[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True)
def curve_eval(b_abs, b_grid, tau_grid, dtau_grid):
    """(tau_y, d tau_y/d|B|) at |B| = b_abs by linear interpolation, clamped to the grid ends."""
    k = _find(b_grid, b_abs)
    b0 = b_grid[k]
    b1 = b_grid[k + 1]
    s = (b_abs - b0) / (b1 - b0)
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    tau = tau_grid[k] + s * (tau_grid[k + 1] - tau_grid[k])
    dtau = dtau_grid[k] + s * (dtau_grid[k + 1] - dtau_grid[k])
    return tau, dtau


@njit(cache=True)
def curve_inverse(tau, b_grid, tau_grid):
    """|B| with tau_y(|B|) = tau (linear interpolation of the inverse), clamped to the grid."""
    n = tau_grid.shape[0]
    if tau <= tau_grid[0]:
        return b_grid[0]
    if tau >= tau_grid[n - 1]:
        return b_grid[n - 1]
    k = _find(tau_grid, tau)
    t0 = tau_grid[k]
    t1 = tau_grid[k + 1]
    if t1 <= t0:
        return b_grid[k]
    return b_grid[k] + (tau - t0) / (t1 - t0) * (b_grid[k + 1] - b_grid[k])


@njit(cache=True, inline='always')
def saturate(i, i_min, i_max):
    """The amplifier's range: (i clipped to [i_min, i_max], at the upper limit, at the lower
    limit); a NaN command is held at the floor (i_min), flagged as neither."""
    if i > i_max:
        return i_max, True, False
    if i < i_min:
        return i_min, False, True
    if not (i == i):
        return i_min, False, False
    return i, False, False


def lane(x, n: int, name: str) -> np.ndarray:
    """A scalar or an (n,) array as a contiguous float64 (n,) array, finite (per-lane values of
    the batched controllers); the error names ``name``."""
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f'{name}: expected a scalar or shape ({n},), got shape {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise ValueError(f'{name}: must be finite')
    return np.ascontiguousarray(arr)
