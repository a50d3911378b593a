"""Alignment of recorded streams on one time base (log times or stamps, int64 ns).

- the desired value at a sample time t is the setpoint stream **linearly interpolated** at t
  (:func:`interp`; samples before the first or after the last setpoint are not used): the
  setpoint streams a continuous trajectory, and holding each sample for its period would add half
  a period of lag (0.5 ms: ~0.1 N*m on a 6 N*m, 5 Hz sine) that the offline runner, which compares
  at equal times, does not have.
- ground truth against an estimate: the zero-order hold (:func:`zoh`) of the ground truth at the
  estimate's time (both come from one tick).
- the **window** of a metric (:func:`window_mask`): samples with ``t0 + settle_ns <= t <= t_end``,
  ``settle_ns = round(settle_s * 1e9)``: the same settle window for every bag, nothing after the
  reference stopped.
"""
from __future__ import annotations

import math

import numpy as np

from .bag_loading import AnalysisError


def zoh(t_src_ns: np.ndarray, v_src: np.ndarray, t_query_ns: np.ndarray):
    """Zero-order hold: the last source value with log time <= each query time.

    Returns (values, valid) with valid False (value NaN) before the first source sample.
    """
    idx = np.searchsorted(np.asarray(t_src_ns), np.asarray(t_query_ns), side='right') - 1
    valid = idx >= 0
    v = np.asarray(v_src, dtype=float)
    out = np.full((len(idx),) + v.shape[1:], np.nan)
    out[valid] = v[idx[valid]]
    return out, valid


def interp(t_src_ns: np.ndarray, v_src: np.ndarray, t_query_ns: np.ndarray):
    """Linear interpolation of a sampled signal at query times (module rule).

    Returns (values, valid); valid is False (value NaN) outside [first, last] source time.
    Times are converted relative to the first source time before going to float, so no
    precision is lost on epoch nanoseconds.
    """
    ts = np.asarray(t_src_ns, dtype=np.int64)
    tq = np.asarray(t_query_ns, dtype=np.int64)
    valid = (tq >= ts[0]) & (tq <= ts[-1])
    out = np.full(tq.shape, np.nan)
    out[valid] = np.interp((tq[valid] - ts[0]).astype(float), (ts - ts[0]).astype(float),
                           np.asarray(v_src, dtype=float))
    return out, valid


def window_mask(t_ns: np.ndarray, t0_ns: int, settle_s: float, t_end_ns: int) -> np.ndarray:
    """``t0 + round(settle_s*1e9) <= t <= t_end`` (module docstring)."""
    if not (math.isfinite(settle_s) and settle_s >= 0):
        raise AnalysisError(f'settle_s: must be a finite number >= 0, got {settle_s}')
    start = int(t0_ns) + int(round(settle_s * 1e9))
    return (t_ns >= start) & (t_ns <= int(t_end_ns))
