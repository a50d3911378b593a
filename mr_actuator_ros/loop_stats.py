"""Timing statistics of a periodic loop: achieved rate, period jitter, sample age.

Pure Python/numpy (no rclpy). The torque controller calls ``tick()`` once per loop tick (cheap:
two list appends) and ``summary()`` once a second for /diagnostics; the summary covers the
interval since the previous one *and* everything since start (percentiles from a cumulative
histogram with 5 us bins), so a benchmark can read whole-run figures off the last report.
"""
from __future__ import annotations

import numpy as np

BIN_S = 5e-6                 # histogram bin width, s
MAX_S = 0.1                  # values above land in the last bin (reported max is exact)
_EDGES = np.arange(0.0, MAX_S + BIN_S, BIN_S)


def _hist_percentile(counts: np.ndarray, q: float) -> float:
    total = counts.sum()
    if total == 0:
        return float('nan')
    k = np.searchsorted(np.cumsum(counts), q / 100.0 * total)
    return float(_EDGES[min(k + 1, len(_EDGES) - 1)])   # upper edge of the bin: conservative


class LoopStats:
    """Tick times (s) of one loop and the age (s) of the sample each tick used."""

    def __init__(self):
        self._period: list[float] = []
        self._age: list[float] = []
        self._sat = 0
        self._n = 0
        self.last_tick_s: float | None = None
        self.first_tick_s: float | None = None
        self.ticks = 0
        self.saturated_ticks = 0
        self.period_max_s = 0.0
        self._period_hist = np.zeros(len(_EDGES) - 1, dtype=np.int64)
        self._age_hist = np.zeros(len(_EDGES) - 1, dtype=np.int64)

    def tick(self, now_s: float, sample_age_s: float = float('nan'), saturated: bool = False):
        if self.last_tick_s is not None:
            self._period.append(now_s - self.last_tick_s)
        else:
            self.first_tick_s = now_s
        self.last_tick_s = now_s
        self._age.append(sample_age_s)
        self._sat += bool(saturated)
        self._n += 1

    def summary(self) -> dict:
        """Interval figures (rate_hz, period_p50/p99/max_s, jitter_s, age_p50/p99_s,
        saturated_fraction) and whole-run ones (prefix ``total_``)."""
        per = np.asarray(self._period, dtype=float)
        age = np.asarray(self._age, dtype=float)
        age = age[np.isfinite(age)]
        out: dict = {}
        if per.size:
            out.update(rate_hz=1.0 / float(np.mean(per)), period_p50_s=float(np.median(per)),
                       period_p99_s=float(np.percentile(per, 99)), period_max_s=float(per.max()),
                       jitter_s=float(np.std(per)))
            self.period_max_s = max(self.period_max_s, float(per.max()))
            self._period_hist += np.histogram(np.clip(per, 0, MAX_S - BIN_S / 2), _EDGES)[0]
        if age.size:
            out.update(age_p50_s=float(np.median(age)), age_p99_s=float(np.percentile(age, 99)))
            self._age_hist += np.histogram(np.clip(age, 0, MAX_S - BIN_S / 2), _EDGES)[0]
        if self._n:
            out['saturated_fraction'] = self._sat / self._n
        self.ticks += self._n
        self.saturated_ticks += self._sat
        self._period.clear()
        self._age.clear()
        self._sat = self._n = 0
        out['total_ticks'] = self.ticks
        if self.ticks > 1:
            span = self.last_tick_s - self.first_tick_s
            out['total_rate_hz'] = (self.ticks - 1) / span if span > 0 else float('nan')
            out['total_period_p50_s'] = _hist_percentile(self._period_hist, 50)
            out['total_period_p99_s'] = _hist_percentile(self._period_hist, 99)
            out['total_period_max_s'] = self.period_max_s
            out['total_age_p50_s'] = _hist_percentile(self._age_hist, 50)
            out['total_age_p99_s'] = _hist_percentile(self._age_hist, 99)
        return out
