"""SetpointStream: the setpoint a control tick sees, from samples that arrive with jitter.

Why: a 1 kHz setpoint stream and a 1 kHz control timer run on independent clocks. A tick may
find the same sample twice and then two new ones; fed to the prefilter as they are, these slips
turn dT_d/dt of eq. 12 into spikes of 0 and 2x its value (188 N*m/s at 5 Hz, 6 N*m).

What each tick takes: the newest sample, extrapolated to the tick time along the stream's slope
(v2 - v1) / period, at most ``max_extrapolation_s`` ahead. The period is a running mean of the
arrival gaps, starting at ``nominal_period_s``, clamped to [``min_period_s``, ``max_gap_s``].

Held as they are, not extrapolated (so that steps reach the prefilter as steps):

- a jump: the second difference of the last three samples above ``step_nm`` (a smooth stream's
  is ~acceleration * period^2, 0.006 N*m for 6 N*m at 5 Hz), and an increment over three times
  the previous one (a skipped sample doubles one increment and is not a jump);
- the samples right after a jump, and a single sample;
- samples further apart than ``max_gap_s`` (``ros2 topic pub --once``, a slow node).

Pure Python, used per tick by the node. The offline runner's samples arrive exactly on the
ticks, where it changes nothing.
"""
from __future__ import annotations

import math


class SetpointStream:
    """Per joint: ``receive(j, value_nm, t_s)`` on each sample, ``sample(j, t_s)`` per tick."""

    def __init__(self, n: int, *, max_extrapolation_s: float = 0.002, max_gap_s: float = 0.005,
                 step_nm: float = 0.05, nominal_period_s: float = 0.001,
                 min_period_s: float = 0.0005):
        if not (max_extrapolation_s >= 0 and max_gap_s > 0 and step_nm > 0):
            raise ValueError('SetpointStream: need max_extrapolation_s >= 0, max_gap_s > 0, '
                             'step_nm > 0')
        self.max_ext = float(max_extrapolation_s)
        self.max_gap = float(max_gap_s)
        self.step = float(step_nm)
        self.v = [[0.0, 0.0, 0.0] for _ in range(n)]   # v0, v1, v2 (newest last)
        self.count = [0] * n                           # consecutive stream samples seen
        self.t_last = [-math.inf] * n
        self.nominal = float(nominal_period_s)
        self.min_period = float(min_period_s)
        self.period = [self.nominal] * n

    def receive(self, j: int, value_nm: float, t_s: float):
        gap = t_s - self.t_last[j]
        v = self.v[j]
        v[0], v[1], v[2] = v[1], v[2], value_nm
        if not (0.0 < gap <= self.max_gap):
            self.count[j] = 1                          # a fresh start: not (yet) a stream
        else:
            self.count[j] += 1
            # running mean of the gaps, clamped: a burst (a backlog delivered at once) must not
            # make the period, and so the slope, explode
            p = self.period[j] + 0.05 * (gap - self.period[j])
            self.period[j] = min(max(p, self.min_period), self.max_gap)
            inc, prev = abs(v[2] - v[1]), abs(v[1] - v[0])
            if self.count[j] >= 3 and abs(v[2] - 2.0 * v[1] + v[0]) > self.step \
                    and inc > 3.0 * prev + self.step:
                self.count[j] = 1                      # a jump: hold it, restart the stream
        self.t_last[j] = t_s

    def reset(self, j: int, value_nm: float = 0.0):
        """Forget joint j's stream and hold ``value_nm`` (the node's setpoint timeout)."""
        self.v[j] = [value_nm] * 3
        self.count[j] = 0
        self.t_last[j] = -math.inf

    def sample(self, j: int, t_s: float) -> float:
        v = self.v[j]
        ahead = t_s - self.t_last[j]
        if self.count[j] < 3 or ahead > self.max_gap:
            return v[2]
        ahead = min(max(ahead, 0.0), self.max_ext)
        return v[2] + (v[2] - v[1]) / self.period[j] * ahead
