"""What arm_sim runs, without ROS: the arm plant (model.ArmPlant) stepped on either timing, and
the coil commands it takes.

- realtime (wall clock): :meth:`SimRuntime.realtime_steps` once per timer callback latches the
  commands (timing.CommandLatch), applies the command timeout joint by joint, and steps every
  period due (timing.CatchUp), each sample stamped with its own time (timing.burst_stamps_ns);
- lockstep (simulated time): step k+1 once every clutch answered step k (timing.StepBarrier);
  a joint that does not answer within ``lockstep_timeout_s`` is passive (0 A) meanwhile.

Times: ``now_s`` monotonic wall time, s; stamps int ns.
"""
from __future__ import annotations

import math

import numpy as np

from ..model import CLUTCHES, ArmPlant
from ..model.clutch import CLUTCH_JOINT
from ..timing import CatchUp, CommandLatch, StepBarrier, burst_stamps_ns, step_stamp_ns
from . import ERROR, OK, WARN

JOINT_OF_CLUTCH = CLUTCH_JOINT.tolist()   # joint1_pos, joint1_neg -> joint 1; joint2 -> joint 2


class SimRuntime:
    def __init__(self, arm, *, seed: int, mode: str, lockstep: bool, command_timeout_s: float,
                 max_catch_up_steps: int, lockstep_timeout_s: float, real_time_factor: float,
                 end_time_s: float):
        # compile the plant's kernels on a throwaway copy: a cold first step takes seconds
        warm = ArmPlant(arm, n=1, seed=seed, mode=mode)
        for _ in range(3):
            warm.step(np.full((1, len(CLUTCHES)), 1.0))
            warm.measure(), warm.truth()
        self.plant = ArmPlant(arm, n=1, seed=seed, mode=mode)
        self.dt_s = arm.dt_s
        self.dt_ns = round(self.dt_s * 1e9)
        self.limits_a = [c.current_limit_a for c in arm.clutches]
        self.lockstep = lockstep
        self.timeout_s = command_timeout_s
        self.t0_s = None                       # the wall clock's t = 0 (start_clock), s
        n = len(CLUTCHES)
        self.command_a = np.zeros((1, n))
        self.last_command_s = [-math.inf] * n
        self.refused = [0] * n
        self.clipped = [0] * n
        self.timeouts = [0] * n
        self.timed_out = [True] * n
        self.last_stamp_ns = 0                 # the last sample's stamp
        self.end_step = None
        self.stale_commands = 0                # lockstep: stamped answers to another step
        if lockstep:
            self.barrier = StepBarrier(JOINT_OF_CLUTCH, lockstep_timeout_s)
            self.rtf = real_time_factor
            self.end_step = round(end_time_s / self.dt_s) if end_time_s > 0 else None
            self.k = -1                        # the step whose samples are out (-1: not started)
            self.finished = False
            self.wall_start_s = None
            self.passive = CatchUp(self.dt_s, max_steps=10)   # stepping while no joint answers
            self._checked_s = None
        else:
            self.max_catch_up_steps = max_catch_up_steps
        self._overruns_reported = 0

    def start_clock(self, now_s: float) -> None:
        """The wall clock's t = 0: realtime steps fall due from here."""
        self.t0_s = now_s
        if not self.lockstep:
            self.catch_up = CatchUp(self.dt_s, max_steps=self.max_catch_up_steps, t0_s=now_s)
            self.latch = CommandLatch(len(CLUTCHES), self.dt_s, now_s)

    # ------------------------------------------------------------------ commands
    def command(self, k: int, value_a: float, now_s: float) -> tuple[str | None, bool]:
        """A current command for clutch k, A: (``'refused'`` non-finite / ``'clipped'`` beyond
        the clutch's limit / None, True when it completes the step's answers in lockstep).
        A refused command answers the lockstep step with 0 A; in realtime it is dropped."""
        note = None
        if not math.isfinite(value_a):
            self.refused[k] += 1
            if not self.lockstep:
                return 'refused', False
            note, value_a = 'refused', 0.0
        elif abs(value_a) > self.limits_a[k]:
            self.clipped[k] += 1
            note, value_a = 'clipped', math.copysign(self.limits_a[k], value_a)
        self.last_command_s[k] = now_s
        self.timed_out[k] = False
        if not self.lockstep:
            self.latch.receive(k, value_a, now_s)
            return note, False
        ready = (self.k >= 0 and not self.finished and self.barrier.receive(k, value_a)
                 and self.barrier.ready())
        return note, ready

    def awaits(self, stamp_ns: int) -> bool:
        """Lockstep: a command stamped ``stamp_ns`` answers the step whose samples are out."""
        return self.k >= 0 and stamp_ns == step_stamp_ns(self.k, self.dt_ns)

    # ------------------------------------------------------------------ realtime
    def check_timeouts(self, now_s: float) -> list[int]:
        """Realtime: the clutches whose commands stopped for ``command_timeout_s`` just now."""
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
            self.plant.step(self.command_a)
            self.last_stamp_ns = stamp_ns
            yield stamp_ns

    # ------------------------------------------------------------------ lockstep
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
        self.plant.step(self.command_a)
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
        late = now_s - (self._checked_s if self._checked_s is not None else now_s)
        self._checked_s = now_s
        if late > 0.5:
            # this process did not run (stalled): commands that came meanwhile are still
            # queued, so judge at the next check, after them
            return [], 0
        faulted = self.barrier.check_timeout(now_s)
        if not self.barrier.ready():
            self.passive.t0_s, self.passive.done = None, 0
            return faulted, 0
        return faulted, self.passive.due(now_s) if all(self.barrier.faulted) else 1

    # ------------------------------------------------------------------ diagnostics
    def diagnostics(self, now_s: float) -> tuple[tuple[int, str, dict],
                                                 list[tuple[int, str, dict]]]:
        """(the plant's (level, message, values), each clutch's)."""
        values = {'mode': self.plant.mode, 'motor_speed_rad_s': self.plant.motor_speed_rad_s,
                  'command_timeout_s': self.timeout_s}
        if self.lockstep:
            b = self.barrier
            steps = max(self.k, 0)
            rtf = (steps * self.dt_s / max(now_s - self.wall_start_s, 1e-9)
                   if self.wall_start_s is not None else 0.0)
            values.update({'timing': 'lockstep', 'steps': steps, 'sim_time_s': steps * self.dt_s,
                           'real_time_factor': rtf, 'lockstep_faults': b.faults,
                           'lockstep_fault_steps': b.fault_steps, 'commands_ignored': b.ignored,
                           'extra_commands': b.extra, 'finished': self.finished})
            if b.any_faulted:
                plant = ERROR, 'lockstep timeout: ' + ', '.join(
                    f'joint{j + 1}' for j, f in enumerate(b.faulted) if f) + ' at 0 A'
            elif self.k < 0:
                plant = OK, 'waiting for subscribers and the controller'
            else:
                plant = OK, 'finished' if self.finished else 'OK'
        else:
            c = self.catch_up
            # WARN while overruns happen: over the last report's window, not once and forever
            recent = c.overruns - self._overruns_reported
            self._overruns_reported = c.overruns
            values.update({'timing': 'realtime', 'steps': c.done,
                           'real_time_factor': c.done * self.dt_s / max(now_s - self.t0_s, 1e-9),
                           'overruns': c.overruns, 'overruns_last_window': recent,
                           'steps_given_up': c.skipped})
            plant = (WARN, f'{recent} overruns in the last second') if recent else (OK, 'OK')
        clutches = []
        for k in range(len(CLUTCHES)):
            timed_out = (self.barrier.faulted[JOINT_OF_CLUTCH[k]] if self.lockstep
                         else self.timed_out[k])
            clutches.append((WARN if (timed_out or self.refused[k]) else OK,
                             'command timeout: coil at 0 A' if timed_out else 'OK',
                             {'command_a': float(self.command_a[0, k]),
                              'refused_non_finite': self.refused[k], 'clipped': self.clipped[k],
                              'timeouts': self.timeouts[k]}))
        return (plant[0], plant[1], values), clutches
