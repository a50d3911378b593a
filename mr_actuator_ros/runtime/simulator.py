"""What arm_sim runs, without ROS: the arm plant (model.ArmPlant) and the coil commands it takes,
in a core that knows no timing (:class:`SimCore`, as a ros2_control hardware component) and a
driver per timing that owns the clock:

- :class:`RealtimeSim` (wall clock): :meth:`RealtimeSim.realtime_steps` once per timer callback
  latches the commands (timing.CommandLatch), applies the command timeout joint by joint, and
  steps every period due (timing.CatchUp), each sample stamped with its own time
  (timing.burst_stamps_ns);
- :class:`LockstepSim` (simulated time): step k+1 once every clutch answered step k
  (timing.StepBarrier); a joint that does not answer within ``lockstep_timeout_s`` is passive
  (0 A) meanwhile.

:func:`sim_runtime` builds the one a node's ``timing`` names. Times: ``now_s`` monotonic wall
time, s; stamps int ns.
"""
from __future__ import annotations

import math

import numpy as np

from ..model import CLUTCHES, ArmPlant
from ..model.clutch import CLUTCH_JOINT
from ..timing import (CatchUp, CommandLatch, StepBarrier, burst_stamps_ns, step_stamp_ns,
                      paused_s)
from . import ERROR, OK, WARN

JOINT_OF_CLUTCH = CLUTCH_JOINT.tolist()   # joint1_pos, joint1_neg -> joint 1; joint2 -> joint 2
TIMINGS = ('realtime', 'lockstep')
CHECK_PERIOD_S = 0.01  # arm_sim's lockstep check
STALL_GAP_S = 0.5      # checks this far apart: this process was held (not mere jitter)


class SimCore:
    """The plant and its coil commands, told nothing of time but its period: commands checked
    against the clutches' limits (:meth:`take`), one period integrated per :meth:`step`, and the
    per-clutch counts the diagnostics report."""

    def __init__(self, arm, *, seed: int, mode: str):
        # compile the plant's kernels on a throwaway copy: a cold first step takes seconds
        warm = ArmPlant(arm, n=1, seed=seed, mode=mode)
        for _ in range(3):
            warm.step(np.full((1, len(CLUTCHES)), 1.0))
            warm.measure(), warm.truth()
        self.plant = ArmPlant(arm, n=1, seed=seed, mode=mode)
        self.dt_s = arm.dt_s
        self.dt_ns = round(self.dt_s * 1e9)
        self.limits_a = [c.current_limit_a for c in arm.clutches]
        n = len(CLUTCHES)
        self.command_a = np.zeros((1, n))      # the commands of the next step, A
        self.refused = [0] * n
        self.clipped = [0] * n
        self.timeouts = [0] * n

    def take(self, k: int, value_a: float) -> tuple[str | None, float | None]:
        """A current command for clutch k, A: (``'refused'`` non-finite / ``'clipped'`` beyond
        the clutch's limit / None, the value to apply: None when refused)."""
        if not math.isfinite(value_a):
            self.refused[k] += 1
            return 'refused', None
        if abs(value_a) > self.limits_a[k]:
            self.clipped[k] += 1
            return 'clipped', math.copysign(self.limits_a[k], value_a)
        return None, value_a

    def step(self) -> None:
        """Integrate the plant over one period with :attr:`command_a`."""
        self.plant.step(self.command_a)

    def values(self) -> dict:
        return {'mode': self.plant.mode, 'motor_speed_rad_s': self.plant.motor_speed_rad_s}

    def clutch_diagnostics(self, timed_out: list[bool]) -> list[tuple[int, str, dict]]:
        """Each clutch's (level, message, values); ``timed_out``: its commands stopped."""
        out = []
        for k in range(len(CLUTCHES)):
            out.append((WARN if (timed_out[k] or self.refused[k]) else OK,
                        'command timeout: coil at 0 A' if timed_out[k] else 'OK',
                        {'command_a': float(self.command_a[0, k]),
                         'refused_non_finite': self.refused[k], 'clipped': self.clipped[k],
                         'timeouts': self.timeouts[k]}))
        return out


class _Driver:
    """What both drivers share: the core, whose plant, period, commands and counts they read
    through (properties: one owner of each)."""

    def __init__(self, core: SimCore):
        self.core = core

    plant = property(lambda self: self.core.plant)
    dt_s = property(lambda self: self.core.dt_s)
    dt_ns = property(lambda self: self.core.dt_ns)
    command_a = property(lambda self: self.core.command_a, doc='(1, 3) next commands, A')
    refused = property(lambda self: self.core.refused, doc='non-finite commands per clutch')
    clipped = property(lambda self: self.core.clipped, doc='clipped commands per clutch')
    timeouts = property(lambda self: self.core.timeouts, doc='command timeouts per clutch')

    def start_clock(self, now_s: float) -> None:
        """The wall clock's t = 0."""

    def command(self, k: int, value_a: float, now_s: float) -> tuple[str | None, bool]:
        raise NotImplementedError

    def commands(self, values, now_s: float) -> tuple[list[tuple[int, float]], bool]:
        """Several clutches' commands of one message, ``values`` [(k, A)]: (the (k, value)
        refused as non-finite, True when they complete the step's answers), as
        :meth:`command` one by one."""
        refused, ready = [], False
        for k, value_a in values:
            note, done = self.command(k, value_a, now_s)
            ready |= done
            if note == 'refused':
                refused.append((k, value_a))
        return refused, ready


class RealtimeSim(_Driver):
    """The wall clock's driver: a timer callback steps every period due."""

    def __init__(self, core: SimCore, *, command_timeout_s: float, max_catch_up_steps: int):
        super().__init__(core)
        n = len(CLUTCHES)
        self.timeout_s = command_timeout_s
        self.max_catch_up_steps = max_catch_up_steps
        self.last_command_s = [-math.inf] * n
        self.timed_out = [True] * n
        self.last_stamp_ns = 0                 # the last sample's stamp
        self.t0_s = None                       # the wall clock's t = 0 (start_clock), s
        self._overruns_reported = 0

    def start_clock(self, now_s: float) -> None:
        """The wall clock's t = 0: steps fall due from here."""
        self.t0_s = now_s
        self.catch_up = CatchUp(self.dt_s, max_steps=self.max_catch_up_steps, t0_s=now_s)
        self.latch = CommandLatch(len(CLUTCHES), self.dt_s, now_s)

    def command(self, k: int, value_a: float, now_s: float) -> tuple[str | None, bool]:
        """A current command for clutch k, A: (note as :meth:`SimCore.take`, False). A refused
        one is dropped; the others are latched for the next tick."""
        note, value_a = self.core.take(k, value_a)
        if value_a is None:
            return note, False
        self.last_command_s[k] = now_s
        self.timed_out[k] = False
        self.latch.receive(k, value_a, now_s)
        return note, False

    def check_timeouts(self, now_s: float) -> list[int]:
        """The clutches whose commands stopped for ``command_timeout_s`` just now."""
        new = []
        for k in range(len(CLUTCHES)):
            if not self.timed_out[k] and now_s - self.last_command_s[k] > self.timeout_s:
                self.timed_out[k] = True
                self.timeouts[k] += 1
                new.append(k)
        return new

    def realtime_steps(self, now_s: float, wall_ns: int):
        """Step every period due; yields each sample's stamp after its step. A clutch without
        commands takes every clutch of its joint to 0 A (one antagonist alone would swing the
        joint by its partner's whole torque)."""
        self.latch.latch(now_s, self.command_a[0])
        off = {JOINT_OF_CLUTCH[k] for k in range(len(CLUTCHES)) if self.timed_out[k]}
        for k in range(len(CLUTCHES)):
            if JOINT_OF_CLUTCH[k] in off:
                self.command_a[0, k] = 0.0
        for stamp_ns in burst_stamps_ns(wall_ns, self.catch_up.due(now_s), self.dt_ns,
                                        self.last_stamp_ns):
            self.core.step()
            self.last_stamp_ns = stamp_ns
            yield stamp_ns

    def diagnostics(self, now_s: float) -> tuple[tuple[int, str, dict],
                                                 list[tuple[int, str, dict]]]:
        """(the plant's (level, message, values), each clutch's)."""
        c = self.catch_up
        # WARN while overruns happen: over the last report's window, not once and forever
        recent = c.overruns - self._overruns_reported
        self._overruns_reported = c.overruns
        values = {**self.core.values(), 'command_timeout_s': self.timeout_s,
                  'timing': 'realtime', 'steps': c.done,
                  'real_time_factor': c.done * self.dt_s / max(now_s - self.t0_s, 1e-9),
                  'overruns': c.overruns, 'overruns_last_window': recent,
                  'steps_given_up': c.skipped}
        level, message = (WARN, f'{recent} overruns in the last second') if recent else (OK, 'OK')
        return (level, message, values), self.core.clutch_diagnostics(self.timed_out)


class LockstepSim(_Driver):
    """Simulated time's driver: step k+1 once every joint answered step k."""

    def __init__(self, core: SimCore, *, command_timeout_s: float, lockstep_timeout_s: float,
                 real_time_factor: float, end_time_s: float):
        super().__init__(core)
        self.timeout_s = command_timeout_s     # reported; the barrier's timeout rules here
        self.barrier = StepBarrier(JOINT_OF_CLUTCH, lockstep_timeout_s)
        self.rtf = real_time_factor
        self.end_step = round(end_time_s / self.dt_s) if end_time_s > 0 else None
        self.k = -1                            # the step whose samples are out (-1: not started)
        self.finished = False
        self.wall_start_s = None
        self.passive = CatchUp(self.dt_s, max_steps=10)   # stepping while no joint answers
        self._checked_s = None
        self.stale_commands = 0                # stamped answers to another step

    def command(self, k: int, value_a: float, now_s: float) -> tuple[str | None, bool]:
        """A current command for clutch k, A: (note as :meth:`SimCore.take`, True when it
        completes the step's answers). A refused command answers the step with 0 A."""
        note, value_a = self.core.take(k, value_a)
        if value_a is None:
            value_a = 0.0
        ready = (self.k >= 0 and not self.finished and self.barrier.receive(k, value_a)
                 and self.barrier.ready())
        return note, ready

    def commands(self, values, now_s: float) -> tuple[list[tuple[int, float]], bool]:
        """:meth:`_Driver.commands` with one readiness check for the message: the answers only
        accumulate within a step, so the step is complete after some command taken iff it is
        after the last one."""
        refused, taken = [], False
        live = self.k >= 0 and not self.finished
        for k, value_a in values:
            note, value = self.core.take(k, value_a)
            if value is None:
                refused.append((k, value_a))
                value = 0.0
            if live and self.barrier.receive(k, value):
                taken = True
        return refused, taken and self.barrier.ready()

    def awaits(self, stamp_ns: int) -> bool:
        """A command stamped ``stamp_ns`` answers the step whose samples are out."""
        return self.k >= 0 and stamp_ns == step_stamp_ns(self.k, self.dt_ns)

    def begin_step(self, now_s: float) -> tuple[int, list[int]]:
        """Step k's samples go out now (the first call starts at k = 0): (its stamp ns, the
        joints re-armed)."""
        if self.k < 0:
            self.k, self.wall_start_s = 0, now_s
        return step_stamp_ns(self.k, self.dt_ns), self.barrier.begin(self.k, now_s)

    def advance(self) -> bool:
        """Apply the answers to step k over [t_k, t_k+1) and integrate; False once ``end_time_s``
        is reached (the simulation stops), else step k+1 is to go out."""
        self.command_a[0, :] = self.barrier.commands()
        self.core.step()
        self.k += 1
        if self.end_step is not None and self.k >= self.end_step:
            self.finished = True
        return not self.finished

    def pace_s(self, now_s: float) -> float:
        """How long to wait before step k goes out to keep ``real_time_factor`` (0: none), s."""
        if self.rtf <= 0:
            return 0.0
        return max(self.wall_start_s + self.k * self.dt_s / self.rtf - now_s, 0.0)

    def check_lockstep(self, now_s: float) -> tuple[list[int], int]:
        """The wall-clock check: (joints faulted now, steps to take now). Steps on when every
        joint still answering has answered; at the wall clock's pace when none answers."""
        if self.k < 0 or self.finished:
            return [], 0
        prev = self._checked_s
        paused = paused_s(prev, now_s, CHECK_PERIOD_S, STALL_GAP_S)
        self._checked_s = now_s
        if paused:
            # this process (or the machine) did not run: the pause does not count toward the
            # controller's timeout, and commands that came meanwhile are still queued
            if self.barrier.started_s <= prev:
                self.barrier.started_s += paused
            return [], 0
        faulted = self.barrier.check_timeout(now_s)
        if not self.barrier.ready():
            self.passive.t0_s, self.passive.done = None, 0
            return faulted, 0
        return faulted, self.passive.due(now_s) if all(self.barrier.faulted) else 1

    def diagnostics(self, now_s: float) -> tuple[tuple[int, str, dict],
                                                 list[tuple[int, str, dict]]]:
        """(the plant's (level, message, values), each clutch's)."""
        b = self.barrier
        steps = max(self.k, 0)
        rtf = (steps * self.dt_s / max(now_s - self.wall_start_s, 1e-9)
               if self.wall_start_s is not None else 0.0)
        values = {**self.core.values(), 'command_timeout_s': self.timeout_s,
                  'timing': 'lockstep', 'steps': steps, 'sim_time_s': steps * self.dt_s,
                  'real_time_factor': rtf, 'lockstep_faults': b.faults,
                  'lockstep_fault_steps': b.fault_steps, 'commands_ignored': b.ignored,
                  'extra_commands': b.extra, 'finished': self.finished}
        if b.any_faulted:
            level, message = ERROR, 'lockstep timeout: ' + ', '.join(
                f'joint{j + 1}' for j, f in enumerate(b.faulted) if f) + ' at 0 A'
        elif self.k < 0:
            level, message = OK, 'waiting for subscribers and the controller'
        else:
            level, message = OK, 'finished' if self.finished else 'OK'
        timed_out = [b.faulted[JOINT_OF_CLUTCH[k]] for k in range(len(CLUTCHES))]
        return (level, message, values), self.core.clutch_diagnostics(timed_out)


def sim_runtime(arm, *, timing: str, seed: int, mode: str, command_timeout_s: float,
                max_catch_up_steps: int, lockstep_timeout_s: float, real_time_factor: float,
                end_time_s: float) -> RealtimeSim | LockstepSim:
    """The core for ``arm`` in the driver of ``timing`` ('realtime' | 'lockstep')."""
    if timing not in TIMINGS:
        raise ValueError(f'timing: must be one of {TIMINGS}, got {timing!r}')
    core = SimCore(arm, seed=seed, mode=mode)
    if timing == 'lockstep':
        return LockstepSim(core, command_timeout_s=command_timeout_s,
                           lockstep_timeout_s=lockstep_timeout_s,
                           real_time_factor=real_time_factor, end_time_s=end_time_s)
    return RealtimeSim(core, command_timeout_s=command_timeout_s,
                       max_catch_up_steps=max_catch_up_steps)
