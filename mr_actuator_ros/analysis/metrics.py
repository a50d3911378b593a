"""Tracking metrics shared by the offline experiments and the bag analysis.

The RMSE excludes the first ``settle_s`` seconds (the adaptation transient), the same window for
every controller so the comparison is fair (paper section V reports RMSE after the transient).
"""
from __future__ import annotations

import numpy as np


def settle_mask(t_s, settle_s: float) -> np.ndarray:
    """Boolean mask of the samples at or after ``t_s[0] + settle_s``."""
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError('settle_mask: t_s must be a non-empty 1-D array')
    if not (np.isfinite(settle_s) and settle_s >= 0):
        raise ValueError(f'settle_s: must be >= 0, got {settle_s}')
    mask = t >= t[0] + settle_s - 1e-12
    if not mask.any():
        raise ValueError(f'settle_s = {settle_s:g} s leaves no samples (run lasts '
                         f'{t[-1] - t[0]:g} s)')
    return mask


def rmse(t_s, desired, actual, settle_s: float = 0.0, axis: int = -1) -> np.ndarray | float:
    """Root-mean-square of (desired - actual) over the samples after ``settle_s``.

    ``desired`` and ``actual`` have time along ``axis`` (default last); extra leading axes (e.g. a
    batch of gain sets) give one RMSE each.
    """
    d = np.asarray(desired, dtype=float)
    a = np.asarray(actual, dtype=float)
    if d.shape != a.shape:
        raise ValueError(f'rmse: desired {d.shape} and actual {a.shape} differ in shape')
    mask = settle_mask(t_s, settle_s)
    err = np.moveaxis(d - a, axis, -1)
    if err.shape[-1] != mask.size:
        raise ValueError(f'rmse: time axis has {err.shape[-1]} samples, t_s has {mask.size}')
    out = np.sqrt(np.mean(err[..., mask] ** 2, axis=-1))
    return float(out) if np.ndim(out) == 0 else out


def max_abs(x, t_s=None, settle_s: float = 0.0) -> float:
    x = np.asarray(x, dtype=float)
    if t_s is not None:
        x = x[..., settle_mask(t_s, settle_s)]
    return float(np.max(np.abs(x))) if x.size else 0.0
