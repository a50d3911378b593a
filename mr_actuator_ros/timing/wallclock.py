"""Realtime mode: the simulator and the controller each on their own wall-clock timer.

Pure Python. The pieces the nodes' timer callbacks use: how many steps are due (a late
callback catches up, within a bound), the command latch of the simulator, the stamps of a burst
of samples, and the stale-input hold of the controller.
"""
from __future__ import annotations

import math
from collections import deque


class CatchUp:
    """Steps due on a wall clock of period ``dt_s``: ``due(now_s)`` returns how many to take now
    (>= 1) and counts them as done. A callback that finds more than ``max_steps`` due takes
    ``max_steps`` and gives up the rest (``overruns`` callbacks, ``skipped`` steps). ``lead``
    = 1 when a sample is due at the very first call (the controller's sample 0)."""

    def __init__(self, dt_s: float, max_steps: int = 1, t0_s: float | None = None, lead: int = 0):
        self.dt_s = float(dt_s)
        self.max_steps = max(1, int(max_steps))
        self.t0_s = t0_s
        self.lead = int(lead)
        self.done = 0
        self.overruns = 0
        self.skipped = 0

    def due(self, now_s: float) -> int:
        if self.t0_s is None:
            self.t0_s = now_s
        n = int((now_s - self.t0_s) / self.dt_s) + self.lead - self.done
        if n > self.max_steps:
            self.overruns += 1
            self.skipped += n - self.max_steps
            self.done += n - self.max_steps
            n = self.max_steps
        n = max(n, 1)
        self.done += n
        return n


class CommandLatch:
    """The simulator's command latch in realtime mode: per clutch, the newest command that arrived
    before the latch point, half a period away from where commands usually arrive (their arrival
    phase averaged on the unit circle). Commands of a free-running controller then act from a
    consistent step instead of random 0/1-sample slips, which would ring the load-cell mount."""

    def __init__(self, n: int, dt_s: float, t0_s: float):
        self.dt_s = float(dt_s)
        self.t0_s = float(t0_s)
        self.pending = [deque(maxlen=8) for _ in range(n)]   # (receive time s, command A)
        self.phase_c, self.phase_s = 1.0, 0.0

    def receive(self, k: int, value_a: float, now_s: float) -> None:
        self.pending[k].append((now_s, value_a))
        ph = 2.0 * math.pi * ((now_s - self.t0_s) % self.dt_s) / self.dt_s
        self.phase_c += 0.01 * (math.cos(ph) - self.phase_c)
        self.phase_s += 0.01 * (math.sin(ph) - self.phase_s)

    def latch(self, now_s: float, out) -> None:
        """Write into ``out[k]`` the newest command of each clutch received before the latch."""
        dt = self.dt_s
        arrival = math.atan2(self.phase_s, self.phase_c) / (2.0 * math.pi) * dt
        latch_phase = (arrival + 0.5 * dt) % dt
        now_phase = (now_s - self.t0_s) % dt
        latch = now_s - ((now_phase - latch_phase) % dt)
        for k, q in enumerate(self.pending):
            while q and q[0][0] <= latch:
                out[k] = q.popleft()[1]


def burst_stamps_ns(now_ns: int, n: int, dt_ns: int, last_ns: int) -> list[int]:
    """Stamps of n samples taken in one late callback: spread back over the periods they stand
    for, strictly increasing after ``last_ns`` (1 us apart at least)."""
    out = []
    for i in range(n):
        last_ns = max(now_ns - (n - 1 - i) * dt_ns, last_ns + 1000)
        out.append(last_ns)
    return out


class StaleHold:
    """Inputs older than ``timeout_s`` are stale: their loops are held (0 A, no adaptation)."""

    def __init__(self, n: int, timeout_s: float):
        self.timeout_s = float(timeout_s)
        self.rx_s = [-math.inf] * n
        self.stale = [True] * n

    def receive(self, k: int, now_s: float) -> None:
        self.rx_s[k] = now_s

    def update(self, now_s: float) -> tuple[list[int], list[int]]:
        """Re-judge every input at ``now_s``; returns (went stale, fresh again) indices."""
        went, back = [], []
        for k, rx in enumerate(self.rx_s):
            s = now_s - rx > self.timeout_s
            if s != self.stale[k]:
                (went if s else back).append(k)
            self.stale[k] = s
        return went, back
