"""Lockstep simulated time: the simulator and the controller take turns, one step at a time.

Step k (t_k = k * dt): the simulator publishes the sensor samples of t_k, stamped t_k, then
``/clock`` = t_k; the controller computes one control sample from exactly those samples (and the
setpoint of t_k) and answers with one current command per clutch; the simulator applies the
answers over [t_k, t_k+1), integrates, and publishes step k+1. This is the paper's platforms
(sample, compute and write within one period), the offline runner's ``delay_samples: 0``.

Which step a command answers: commands are ``std_msgs/Float64`` (no stamp). The controller sends
exactly one command per clutch per step, and only once that step's samples are all in
(:class:`SampleSetBarrier`); the simulator publishes step k+1 only after every answer to step k
(:class:`StepBarrier`), so the first command on a clutch after step k's samples went out is the
answer to step k. A joint whose answers do not come within ``timeout_s`` (wall clock) is faulted:
every clutch of it gets 0 A (a passive MR joint), the fault is counted per step, and commands that
arrive while it is faulted are not applied; it re-arms once every clutch of it has sent a command
during one step, and its commands count from the next step on.
"""
from __future__ import annotations

import math


def paused_s(last_s: float | None, now_s: float, period_s: float, gap_s: float) -> float:
    """How long this process did not run since a periodic check's previous run at ``last_s``
    (period ``period_s``), s: the time beyond the period when the checks were more than ``gap_s``
    apart (the process, or the whole machine, was held: nobody could answer meanwhile, so it
    does not count toward a timeout), else 0 (scheduling jitter counts)."""
    between = 0.0 if last_s is None else now_s - last_s
    return between - period_s if between > gap_s else 0.0


def step_stamp_ns(k: int, dt_ns: int) -> int:
    """Simulated time of step k, int ns (exact: no float accumulation)."""
    return int(k) * int(dt_ns)


class StepBarrier:
    """The simulator's side. ``joint_of`` maps each clutch index to its joint index."""

    def __init__(self, joint_of: list[int], timeout_s: float):
        if not (math.isfinite(timeout_s) and timeout_s > 0):
            raise ValueError(f'lockstep_timeout_s: must be a finite number > 0, got {timeout_s}')
        self.joint_of = list(joint_of)
        self.n = len(self.joint_of)
        self.n_joints = max(self.joint_of) + 1
        self.timeout_s = float(timeout_s)
        self.step = -1                       # the step whose answers are awaited
        self.started_s = -math.inf           # wall time its samples went out, s
        self.answered = [False] * self.n
        self.value_a = [0.0] * self.n
        self.faulted = [False] * self.n_joints
        self.seen = [False] * self.n         # commands of faulted joints during this step
        self.fault_steps = 0                 # steps taken with a joint faulted
        self.faults = 0                      # times a joint went into fault
        self.ignored = 0                     # commands not applied (faulted joint)
        self.extra = 0                       # a second command on a clutch within one step

    def begin(self, k: int, wall_s: float) -> list[int]:
        """Step k's samples are out: await its answers. Returns the joints re-armed now."""
        rearmed = []
        for j in range(self.n_joints):
            if self.faulted[j] and all(self.seen[c] for c in range(self.n)
                                       if self.joint_of[c] == j):
                self.faulted[j] = False
                rearmed.append(j)
        self.step = int(k)
        self.started_s = float(wall_s)
        for c in range(self.n):
            self.answered[c] = False
            self.seen[c] = False
        return rearmed

    def receive(self, c: int, value_a: float) -> bool:
        """A command on clutch c (A, already checked finite and clipped); True if it is taken
        as clutch c's answer to this step."""
        if self.faulted[self.joint_of[c]]:
            self.seen[c] = True
            self.ignored += 1
            return False
        if self.answered[c]:
            self.extra += 1
            return False
        self.answered[c] = True
        self.value_a[c] = float(value_a)
        return True

    def check_timeout(self, wall_s: float) -> list[int]:
        """Fault the joints still unanswered ``timeout_s`` after the step began; returns them."""
        if wall_s - self.started_s <= self.timeout_s:
            return []
        new = []
        for c in range(self.n):
            j = self.joint_of[c]
            if not self.answered[c] and not self.faulted[j]:
                self.faulted[j] = True
                self.faults += 1
                new.append(j)
        return new

    def ready(self) -> bool:
        """Every clutch of every joint that is not faulted has answered."""
        return all(self.answered[c] or self.faulted[self.joint_of[c]] for c in range(self.n))

    @property
    def any_faulted(self) -> bool:
        return any(self.faulted)

    def commands(self) -> list[float]:
        """The currents to apply over this step, A: the answers, 0 A on faulted joints.
        Counts the step as a fault step if any joint is faulted."""
        if self.any_faulted:
            self.fault_steps += 1
        return [0.0 if self.faulted[self.joint_of[c]] else self.value_a[c] for c in range(self.n)]


class SampleSetBarrier:
    """The controller's side: a control sample is due at stamp S once every sample source has
    delivered stamp S (S newer than the last one answered) and every joint with a stamped
    setpoint stream begun at or before S has its setpoint for S (a stream that begins ahead,
    after a calibration, holds no step before its first). Stamps are int ns."""

    def __init__(self, n_sources: int, n_joints: int, max_buffered: int = 10000):
        self.stamp = [-1] * n_sources
        self.last = -1                                  # the last stamp answered
        self.setpoints = [dict() for _ in range(n_joints)]   # stamp -> N*m
        self.stamped = [False] * n_joints               # joint has a stamped stream
        self.first = [None] * n_joints                  # the stamp its stream is awaited from
        self.max_buffered = int(max_buffered)

    def await_stream(self, j: int) -> None:
        """Joint j's stamped stream is awaited from the next step on (before its first
        setpoint arrives: a reference that begins there)."""
        self.stamped[j] = True
        self.first[j] = (self.last + 1 if self.first[j] is None
                         else min(self.first[j], self.last + 1))

    def _awaited(self, j: int, s: int) -> bool:
        return self.stamped[j] and s >= self.first[j]

    def sample(self, source: int, stamp_ns: int) -> None:
        self.stamp[source] = int(stamp_ns)

    def setpoint(self, j: int, stamp_ns: int, value_nm: float) -> None:
        """A stamped setpoint (applies at the step stamped ``stamp_ns``). One for a step already
        answered is dropped and does not make the joint's stream a stamped one."""
        buf = self.setpoints[j]
        if int(stamp_ns) > self.last:
            self.stamped[j] = True
            if self.first[j] is None or int(stamp_ns) < self.first[j]:
                self.first[j] = int(stamp_ns)
            buf[int(stamp_ns)] = float(value_nm)
            if len(buf) > self.max_buffered:        # a stream far ahead of the simulator
                del buf[min(buf)]

    def due(self) -> int | None:
        """The stamp of the control sample due now, or None."""
        s = self.stamp[0]
        if s <= self.last or any(x != s for x in self.stamp):
            return None
        for j, buf in enumerate(self.setpoints):
            if self._awaited(j, s) and s not in buf:
                return None
        return s

    def take(self, s: int, held_nm: list[float]) -> list[float]:
        """Mark stamp s answered; the setpoints of s (a joint without a stamped stream keeps
        its ``held_nm`` value). Older buffered setpoints are dropped."""
        self.last = int(s)
        out = []
        for j, buf in enumerate(self.setpoints):
            if self._awaited(j, s):
                out.append(buf.pop(s))
                for old in [t for t in buf if t < s]:
                    del buf[old]
            else:
                out.append(held_nm[j])
        return out
