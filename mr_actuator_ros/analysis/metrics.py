"""Tracking metrics shared by the offline experiments and the bag analysis.

The RMSE excludes the first ``settle_s`` seconds (the adaptation transient), the same window for
every controller so the comparison is fair. The window is this package's choice (scenarios.yaml
``settle_s``): the paper reports RMSEs but states no window.
"""
from __future__ import annotations

import numpy as np

# The load-cell RMSE is also split at this frequency (band_rms): below it, how the 1-5 Hz
# references are followed; above it, mostly the ringing of the load-cell mount's 88 Hz mode.
TRACKING_BAND_HZ = 20.0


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
    # contiguous rows: each row's mean is numpy's pairwise sum of that row alone, the same
    # for a lane whatever the batch around it (err[..., mask] comes out in Fortran order)
    out = np.sqrt(np.mean(np.ascontiguousarray(err[..., mask]) ** 2, axis=-1))
    return float(out) if np.ndim(out) == 0 else out


def band_rms(t_s, error, cutoff_hz: float) -> tuple[float, float]:
    """Split a tracking error into (RMS below ``cutoff_hz``, RMS above), N*m: the error resampled
    on a uniform grid at the median sample spacing (linear interpolation), then split at the
    cutoff in the Fourier domain (Parseval: the two squares sum to the total's square).

    Separates how well a 1-5 Hz reference is followed (below ~20 Hz) from the ringing of the
    load-cell mount's 88 Hz mode (plant.yaml), which a controller's command jitter excites and
    which a load cell reads as torque error too.
    """
    t = np.asarray(t_s, dtype=float)
    e = np.asarray(error, dtype=float)
    ok = np.isfinite(t) & np.isfinite(e)
    t, e = t[ok], e[ok]
    if t.size < 8:
        raise ValueError(f'band_rms: need >= 8 finite samples, got {t.size}')
    if not np.all(np.diff(t) > 0):
        order = np.argsort(t, kind='stable')
        t, e = t[order], e[order]
        keep = np.concatenate(([True], np.diff(t) > 0))
        t, e = t[keep], e[keep]
    if not (np.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise ValueError(f'band_rms: cutoff_hz must be > 0, got {cutoff_hz}')
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1], dt)
    eu = np.interp(grid, t, e)
    spec = np.fft.rfft(eu)
    f = np.fft.rfftfreq(eu.size, dt)
    power = np.abs(spec) ** 2
    power[1:] *= 2.0                              # one-sided: every bin but DC (and Nyquist)
    if eu.size % 2 == 0:
        power[-1] /= 2.0
    scale = 1.0 / eu.size ** 2
    low = float(np.sqrt(power[f < cutoff_hz].sum() * scale))
    high = float(np.sqrt(power[f >= cutoff_hz].sum() * scale))
    return low, high
