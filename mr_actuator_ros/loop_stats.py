"""Timing statistics of a periodic loop: achieved rate, period jitter, sample age.

Pure Python/numpy (no rclpy): the torque controller feeds it one call per loop tick and reports
the summary on /diagnostics once a second; the ROS benchmark uses the same summary.
"""
from __future__ import annotations

from collections import deque

import numpy as np


class LoopStats:
    """Sliding window of a loop's tick times (s) and the age (s) of the sample each tick used."""

    def __init__(self, window: int = 2000):
        self.period_s: deque[float] = deque(maxlen=window)
        self.age_s: deque[float] = deque(maxlen=window)
        self.saturated: deque[bool] = deque(maxlen=window)
        self.last_tick_s: float | None = None
        self.ticks = 0

    def tick(self, now_s: float, sample_age_s: float = float('nan'), saturated: bool = False):
        if self.last_tick_s is not None:
            self.period_s.append(now_s - self.last_tick_s)
        self.last_tick_s = now_s
        self.age_s.append(sample_age_s)
        self.saturated.append(bool(saturated))
        self.ticks += 1

    def summary(self) -> dict:
        """rate_hz, period_p50/p99/max_s, jitter_s (std of period), age_p50/p99_s, saturated_fraction."""
        per = np.asarray(self.period_s, dtype=float)
        age = np.asarray(self.age_s, dtype=float)
        age = age[np.isfinite(age)]
        out = {'ticks': self.ticks}
        if per.size:
            out.update(rate_hz=1.0 / float(np.mean(per)), period_p50_s=float(np.percentile(per, 50)),
                       period_p99_s=float(np.percentile(per, 99)), period_max_s=float(per.max()),
                       jitter_s=float(np.std(per)))
        if age.size:
            out.update(age_p50_s=float(np.percentile(age, 50)),
                       age_p99_s=float(np.percentile(age, 99)))
        if self.saturated:
            out['saturated_fraction'] = float(np.mean(self.saturated))
        return out
