"""What torque_controller runs, without ROS: the arm's torque loops (control.ArmTorqueLoop) fed
by the latest samples, in a core that knows no timing (:class:`ControllerRuntime`) and a driver
per timing that decides when a control sample is taken:

- :class:`RealtimeController` (wall clock): :meth:`RealtimeController.tick` once per timer
  callback takes the samples due since the last one (timing.CatchUp), holds the loops of a stale
  field (timing.StaleHold) and resamples the setpoints and load cells at the tick
  (control.SetpointStream);
- :class:`LockstepController` (simulated time): one control sample once a step's samples are
  all in (timing.SampleSetBarrier), :meth:`LockstepController.lockstep_sample`.

While a calibration runs (:attr:`ControllerRuntime.calibration`, runtime/calibration.py) its
procedure gives the currents of each control sample instead of the loops, which are not stepped.

Times: ``now_s`` monotonic wall time, ``wall_s`` the system clock (the samples' stamps), s.
"""
from __future__ import annotations

import math

import numpy as np

from ..control import load_controller_params, load_pid_gains
from ..control.arm_loop import ArmTorqueLoop, warm_up
from ..control.calibration import load_calibration
from ..control.deployment import Deployment
from ..control.pid import PidGains
from ..control.setpoint_stream import SetpointStream
from ..loop_stats import LoopStats
from ..model import CLUTCHES, load_plant_params
from ..model.clutch import CLUTCH_DIR, CLUTCH_JOINT
from ..timing import CatchUp, SampleSetBarrier, StaleHold, paused_s
from . import ERROR, OK, WARN

# each clutch's slip w_motor - dir * w_joint, as model.clutch.clutch_slip (plain floats: 1 kHz)
_SLIP = tuple(zip(CLUTCH_DIR.tolist(), CLUTCH_JOINT.tolist()))
ADAPTIVE_GAINS = ('a_per_s', 'nu', 'kappa')
# a calibration that ends with its coils driven (canceled, aborted, interrupted) ramps them down
# at this rate, for at most HANDOVER_MAX_S, before the loops take over from 0 A (chosen here: the
# loops at rest, as at start; 3 A at once into the loops' first sample can trip the supervisor)
HANDOVER_A_PER_S = 30.0
HANDOVER_MAX_S = 0.1
# realtime: a joint's setpoint, once its fields are fresh after a hold (at start, or after a
# stale field), scaled up from 0 over this long: many periods of the blocked joint's ~85 Hz
# load-cell mode, which a faster start rings with a realtime loop's sensor delay
START_RAMP_S = 0.5
PID_GAINS = ('kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm')


def default_gains(p, lockstep: bool) -> dict:
    """The deployment and its gains' values in controller.yaml and pid_gains.yaml, from the
    parameters ``p`` as given (``deployment`` None or '' = the timing's,
    control.deployment.Deployment.of_timing): the defaults torque_controller declares its gains
    with."""
    dep = (Deployment.parse(p['deployment']) if p.get('deployment')
           else Deployment.of_timing(lockstep))
    ad = load_controller_params(p['controller_config'] or None, plant='arm').adaptive
    gains = {'a_per_s': ad.a_per_s, 'nu': ad.nu, 'kappa': ad.kappa}
    gains.update(dep.adaptive_gains(p['controller_config'] or None))
    pid = load_pid_gains(dep.pid_key(p['pid_scenario']), p['pid_gains_file'] or None)
    gains.update(kp_a_per_nm=pid.kp_a_per_nm, ki_a_per_nm_s=pid.ki_a_per_nm_s,
                 kd_a_s_per_nm=pid.kd_a_s_per_nm)
    return {'deployment': dep.value, **{k: float(v) for k, v in gains.items()}}


class LoopFactory:
    """The node's loops from its settings (nodes.common.Settings): a fresh ArmTorqueLoop per
    mode, and the run-time changes checked (:meth:`check`) then applied (:meth:`apply`)."""

    def __init__(self, p):
        """``p``: the node's settings (plant_config, controller_config)."""
        self.arm = load_plant_params(p['plant_config'] or None).arm
        self.ctrl = load_controller_params(p['controller_config'] or None, plant='arm')
        self.dt_s = self.calibration = None
        self.preloaded = None                   # (path, Calibration) just written: not re-read
        self._pending = None                    # (path, Calibration) checked, not yet applied

    def warm(self, p, dt_s: float, calibration) -> ArmTorqueLoop:
        """Compile every kernel either mode can reach (arm_loop.warm_up), then a fresh loop of
        ``p['mode']`` (exactly the state the offline runner starts from)."""
        self.dt_s, self.calibration = dt_s, calibration
        warm_up(self.arm, self.ctrl, dt_s, PidGains(*(p[k] for k in PID_GAINS)))
        return self.make(p['mode'], p)

    def make(self, mode: str, p) -> ArmTorqueLoop:
        gains = PidGains(*(p[k] for k in PID_GAINS)) if mode == 'pid' else None
        loop = ArmTorqueLoop(mode, self.arm, self.ctrl, self.dt_s, n=1, pid_gains=gains,
                             calibration=self.calibration)
        loop.set_gains(**{k: p[k] for k in (ADAPTIVE_GAINS if mode == 'adaptive' else PID_GAINS)})
        if loop.supervisor is not None:
            loop.supervisor.enabled = p['supervisor']
        return loop

    def check(self, rt: ControllerRuntime, p, changes: dict) -> None:
        """Whether run-time ``changes`` (``p`` the settings after them) can be applied to the
        running runtime: ValueError with the reason if not (no restart while tripped or
        calibrating, a malformed calibration file, which is read here)."""
        self._pending = None
        recal = 'calibration_file' in changes
        if p['mode'] != rt.loop.mode or recal:
            what = 'calibration_file' if recal else 'mode'
            sup = rt.loop.supervisor
            if sup is not None and sup.tripped.any():
                raise ValueError(f'{what}: not changed while the supervisor is tripped '
                                 f'({sup.reason()}); call ~/rearm first')
            if rt.calibration is not None:
                raise ValueError(f'{what}: not changed while a calibration runs')
        if recal:
            path = p['calibration_file']
            pre, self.preloaded = self.preloaded, None
            cal = pre[1] if pre is not None and pre[0] == path else (
                load_calibration(path, 'arm') if path else None)
            if cal is not None:
                cal.for_clutches(CLUTCHES)      # every clutch's curve, or refused here
            self._pending = (path, cal)

    def apply(self, rt: ControllerRuntime, p, changes: dict) -> bool:
        """Apply ``changes`` that :meth:`check` took; True if the loops restarted (a mode
        switch, another calibration file)."""
        loop = rt.loop
        if 'calibration_file' in changes:
            self.calibration = self._pending[1]
        self._pending = None
        if p['mode'] != loop.mode or 'calibration_file' in changes:
            loop = self.make(p['mode'], p)      # kernels warm: no compile here
        else:
            mine = ADAPTIVE_GAINS if loop.mode == 'adaptive' else PID_GAINS
            loop.set_gains(**{k: v for k, v in changes.items() if k in mine})
        switched = loop is not rt.loop
        rt.loop = loop
        rt.stale_hold.timeout_s = p['field_timeout_s']
        rt.setpoint_timeout_s = p['setpoint_timeout_s']
        if loop.supervisor is not None:
            loop.supervisor.enabled = p['supervisor']
        return switched


class ControllerRuntime:
    """The mode-free core of the loops: the latest inputs, the running ArmTorqueLoop (n=1; swap
    it with :attr:`loop`) or calibration, their outputs and diagnostics. A timing's driver
    (:class:`LockstepController`, :class:`RealtimeController`) decides when a control sample
    is taken and from which inputs; :func:`controller_runtime` builds the one a node runs."""

    timing = ''

    def __init__(self, loop: ArmTorqueLoop, dt_s: float, *, field_timeout_s: float,
                 setpoint_timeout_s: float, start_s: float):
        nc = len(CLUTCHES)
        self.loop = loop
        self.dt_s = dt_s
        self.field_t = np.zeros((1, nc))        # T
        self.field_stamp_s = [-math.inf] * nc   # the sample's header stamp (system clock), s
        self.slip = np.zeros((1, nc))           # rad/s
        self.load_cell = np.zeros((1, 2))       # N*m
        self.setpoint = np.zeros((1, 2))        # the last control sample's joint setpoints, N*m
        self.setpoint_now = np.zeros((1, 2))    # the stream sampled at this tick, N*m
        self.stale_hold = StaleHold(nc, field_timeout_s)
        self.setpoint_timeout_s = setpoint_timeout_s
        self.non_finite_inputs = 0              # sensor values not taken (held)
        self.held_nm = [0.0, 0.0]               # Float64 setpoints, applied from the next step
        self.samples = 0                        # control periods (realtime: taken + given up)
        self.ticks = 0
        self.refused_setpoints = 0
        self.stats = [LoopStats() for _ in CLUTCHES]
        self._last_rate = (start_s, 0)
        self.calibration = None                 # the running CalibrationRun, if any
        self.calibration_ended = None           # the run that ended at the last sample
        self.handover = None                    # after a run: the currents still to ramp, A
        self._calibration_a = np.zeros(nc)      # the run's last command, A

    # ------------------------------------------------------------------ what a driver defines
    def stale_sensors(self) -> str:
        """Why the sensors are not usable now ('' if they are)."""
        raise NotImplementedError

    def await_streams(self, n: int) -> None:
        """The loops' next samples wait for the first setpoint of ``n`` streams (lockstep)."""

    def setpoints_pending(self, j: int) -> bool:
        """Setpoints of joint j received for samples still to come."""
        return False

    def _take_sample(self, stamp_ns: int) -> bool:
        return True

    def _take_load_cell(self, j: int, value_nm: float, stamp_s: float) -> None:
        raise NotImplementedError

    def _sampled(self, stamp_ns: int, now_s: float) -> None:
        pass

    def _status(self, k: int) -> tuple[int, str] | None:
        """This timing's (level, text) of clutch k, or None: healthy as far as it knows."""
        return None

    def _timing_values(self) -> dict:
        return {}

    # ------------------------------------------------------------------ the core
    def _calibration_step(self):
        """The running calibration's currents (1, nc) of this sample, or None (none running).
        The sample it ends at (its last observation, or an abort) sets
        :attr:`calibration_ended` and answers the first sample of the handover: its last command
        ramped down to 0 A at HANDOVER_A_PER_S (HANDOVER_MAX_S at most; 0 A at once where it
        ended below one step of it, as a finished run does); the loops answer from the sample
        after the handover's 0 A, on whatever curve the node applies in between (deterministic
        in lockstep)."""
        run = self.calibration
        if run is None:
            return self._handover_step()
        cur = run.step(self.field_t[0], self.load_cell[0], self.non_finite_inputs)
        if cur is None:
            self.calibration, self.calibration_ended = None, run
            self.await_streams(run.await_streams)
            last = self._calibration_a
            steps = max(1, min(math.ceil(float(np.max(np.abs(last)))
                                         / (HANDOVER_A_PER_S * self.dt_s)),
                               round(HANDOVER_MAX_S / self.dt_s)))
            self.handover = [last * (1.0 - k / steps) for k in range(1, steps + 1)]
            self._calibration_a = np.zeros(len(CLUTCHES))
            return self._handover_step()
        self._calibration_a = np.asarray(cur, dtype=float).reshape(-1).copy()
        return self._calibration_a.reshape(1, -1)

    def _handover_step(self):
        """The next current (1, nc) of the handover after a calibration, or None (the loops
        answer)."""
        if not self.handover:
            self.handover = None
            return None
        cur = self.handover.pop(0)
        if not self.handover:
            self.handover = None
        return cur.reshape(1, -1)

    def sensors(self, field_t, vel, load_cell_nm, stamp_s: float, stamp_ns: int,
                now_s: float) -> int:
        """One hardware sample (interface.SENSORS): each clutch's field (T), the joint1, joint2
        and motor velocities (rad/s), the two load cells (N*m). A value that is not finite is
        not taken (the last one is held; a clutch's field then goes stale in realtime);
        returns how many were not. In lockstep the sample completes its step either way, and a
        sample of a step already answered is not taken at all (-1: a second publisher)."""
        if not self._take_sample(stamp_ns):
            return -1
        bad = 0
        isfinite = math.isfinite
        if isfinite(field_t[0]) and isfinite(field_t[1]) and isfinite(field_t[2]):
            self.field_t[0] = field_t           # the common case: one row, not three items
            for k in range(len(CLUTCHES)):
                self.stale_hold.receive(k, now_s)
                self.field_stamp_s[k] = stamp_s
        else:
            for k in range(len(CLUTCHES)):
                z = field_t[k]
                if isfinite(z):
                    self.field_t[0, k] = z
                    self.stale_hold.receive(k, now_s)
                    self.field_stamp_s[k] = stamp_s
                else:
                    bad += 1
        q0, q1, wm = vel[0], vel[1], vel[2]
        if isfinite(q0) and isfinite(q1) and isfinite(wm):
            q = (q0, q1)
            self.slip[0] = [wm - d * q[j] for d, j in _SLIP]
        else:
            bad += 1
        for j in (0, 1):
            v = load_cell_nm[j]
            if not isfinite(v):
                bad += 1
            else:
                self._take_load_cell(j, v, stamp_s)
        self._sampled(stamp_ns, now_s)
        self.non_finite_inputs += bad
        return bad

    def setpoint_in(self, j: int, value_nm: float, now_s: float) -> bool:
        """A Float64 setpoint of joint j; False (refused, counted) if not finite."""
        if not math.isfinite(value_nm):
            self.refused_setpoints += 1
            return False
        self._setpoint_received(j, value_nm, now_s)
        self.held_nm[j] = value_nm
        return True

    def _setpoint_received(self, j: int, value_nm: float, now_s: float) -> None:
        pass

    def state_rows(self, current, n_alpha: int) -> list[list[float]]:
        """Per clutch: torque_desired, torque_estimate, error (N*m), current_command (A), v_hat
        (A*s/T), alpha_0..alpha_m (``n_alpha`` of them; NaN in PID mode); then one row of the
        joints' desired torques (N*m), as interface.state_names orders them."""
        loop = self.loop
        des, est = loop.clutch_des_nm[0].tolist(), loop.estimate_nm[0].tolist()
        v_hat, alpha = loop.parameters
        v_hat, cur = v_hat[0].tolist(), current[0].tolist()
        rows = []
        for k in range(len(CLUTCHES)):
            a = alpha[0, k].tolist() if alpha.shape[-1] else [math.nan] * n_alpha
            rows.append([des[k], est[k], des[k] - est[k], cur[k], v_hat[k]] + a)
        rows.append(loop.joint_des_nm[0].tolist())
        return rows

    def diagnostics(self, now_s: float) -> list[tuple[int, str, dict]]:
        """Per clutch (level, message, values): health, timing and the running gains."""
        last_t, last_n = self._last_rate
        rate = (self.samples - last_n) / (now_s - last_t) if now_s > last_t else math.nan
        self._last_rate = (now_s, self.samples)
        sup = self.loop.supervisor
        tripped = sup is not None and bool(sup.tripped[0])
        band_peak = sup.take_band_peak_nm()[0] if sup is not None else None
        out = []
        for k in range(len(CLUTCHES)):
            s = self.stats[k].summary()
            status = None if tripped else self._status(k)
            if tripped:
                level, text = ERROR, f'supervisor tripped: {sup.reason()}: 0 A until ~/rearm'
            elif status is not None:
                level, text = status
            elif s.get('saturated_fraction', 0.0) > 0.5:
                level, text = WARN, 'current saturated'
            else:
                level, text = OK, 'OK'
            values = {'mode': self.loop.mode, 'timing': self.timing}
            values.update({key.replace('age_', 'field_age_'): v for key, v in s.items()})
            values['refused_setpoints'] = self.refused_setpoints
            values['non_finite_inputs'] = self.non_finite_inputs
            values.update(self._timing_values())
            values.update(self.loop.gains)          # read back from the running loop
            values['field_timeout_s'] = self.stale_hold.timeout_s
            values['setpoint_timeout_s'] = self.setpoint_timeout_s
            if sup is not None:
                values['supervisor'] = 'on' if sup.enabled else 'off'
                values['supervisor_tripped'] = tripped
                values['supervisor_trips'] = sup.trips
                # the tracking error's RMS in the oscillation band: peak since the last report
                values['error_band_rms_peak_nm'] = float(band_peak[(0, 0, 1)[k]])
            values['control_samples'] = self.samples
            values['sample_rate_hz'] = rate
            values.update(self._sample_counts())
            out.append((level, text, values))
        return out

    def _sample_counts(self) -> dict:
        return {}


WATCHDOG_PERIOD_S = 0.1   # the node's watchdog timer
WATCHDOG_GAP_S = 0.5      # checks this far apart: this process was held (not mere jitter)


class LockstepController(ControllerRuntime):
    """Simulated time: one control sample once a step's samples are all in
    (timing.SampleSetBarrier), :meth:`lockstep_sample`; a watchdog on the wall clock for a
    simulation that stopped answering."""

    timing = 'lockstep'

    def __init__(self, loop, dt_s, *, watchdog_s: float, **kw):
        super().__init__(loop, dt_s, **kw)
        self.barrier = SampleSetBarrier(1, 2)   # one source: interface.SENSORS
        self.stale_samples = 0                  # samples of steps already answered
        self.watchdog_s = watchdog_s
        self.last_sample_s = None               # wall time of the newest sample (watchdog), s
        self.watchdog_tripped = False
        self._checked_s = None                  # the watchdog's previous check, s

    def stale_sensors(self) -> str:
        """The simulation stopped answering (before its first sample they are awaited)."""
        return 'the simulation stopped answering (no samples)' if self.watchdog_tripped else ''

    def await_streams(self, n: int) -> None:
        for j in range(n):
            self.barrier.await_stream(j)

    def setpoints_pending(self, j: int) -> bool:
        return any(v != 0.0 for v in self.barrier.setpoints[j].values())

    def _take_sample(self, stamp_ns: int) -> bool:
        if stamp_ns <= self.barrier.last:
            self.stale_samples += 1
            return False
        return True

    def _take_load_cell(self, j: int, value_nm: float, stamp_s: float) -> None:
        self.load_cell[0, j] = value_nm

    def _sampled(self, stamp_ns: int, now_s: float) -> None:
        self.last_sample_s = now_s
        self.barrier.sample(0, stamp_ns)

    def stamped_setpoint(self, j: int, stamp_ns: int, value_nm: float) -> bool:
        """A stamped setpoint: applies at the step stamped ``stamp_ns``."""
        if not math.isfinite(value_nm):
            self.refused_setpoints += 1
            return False
        self.barrier.setpoint(j, stamp_ns, value_nm)
        return True

    def lockstep_sample(self, now_s: float):
        """(currents (1, 3) A, stamp ns) once the step's samples are all in, else None."""
        s = self.barrier.due()
        if s is None:
            return None
        self.watchdog_tripped = False
        self.setpoint[0, :] = self.barrier.take(s, self.held_nm)
        current = self._calibration_step()
        if current is None:
            current = self.loop.step(self.setpoint, self.field_t, self.slip, self.load_cell)
        self.samples += 1
        self.ticks += 1
        for st, sat in zip(self.stats, self.loop.saturated[0].tolist()):
            st.tick(now_s, 0.0, sat)
        return current, s

    def watchdog(self, now_s: float) -> bool:
        """True while no sample came for ``watchdog_s`` (the simulation stopped): command 0 A.
        Checked every 0.1 s; a check far later than that (this process, or the machine, was
        paused) does not count the pause: samples that came meanwhile are still queued."""
        prev = self._checked_s
        paused = paused_s(prev, now_s, WATCHDOG_PERIOD_S, WATCHDOG_GAP_S)
        self._checked_s = now_s
        if paused and self.last_sample_s is not None and self.last_sample_s <= prev:
            self.last_sample_s += paused
        if self.last_sample_s is None or now_s - self.last_sample_s <= self.watchdog_s:
            return False
        self.watchdog_tripped = True
        return True

    def _status(self, k: int):
        if self.watchdog_tripped:
            return ERROR, 'simulation stopped answering: commanding 0 A'
        if self.last_sample_s is None:
            return OK, 'waiting for the simulation'
        return None

    def _timing_values(self) -> dict:
        return {'stale_samples': self.stale_samples}

    def _sample_counts(self) -> dict:
        return {'caught_up_samples': 0, 'overruns': 0, 'dropped_samples': 0}


class RealtimeController(ControllerRuntime):
    """The wall clock: :meth:`tick` once per timer callback takes the samples due since the last
    one (timing.CatchUp), holds the loops of a stale field (timing.StaleHold) and resamples the
    setpoints and load cells at the tick (control.SetpointStream)."""

    timing = 'realtime'

    def __init__(self, loop, dt_s, *, max_catch_up_steps: int, **kw):
        super().__init__(loop, dt_s, **kw)
        nc = len(CLUTCHES)
        self.hold = np.zeros((1, nc), dtype=bool)
        self.catch_up = CatchUp(dt_s, max_steps=max_catch_up_steps, lead=1)  # sample 0 at tick 0
        self.setpoint_rx_s = [-math.inf, -math.inf]
        self.stream = SetpointStream(2)         # jitter-free resampling of setpoints at the ticks
        # the load cells (PID feedback, supervisor input) resampled at the tick from their stamps:
        # a tick seeing one sample twice then two new ones spikes the PID's derivative at 88 Hz
        self.lc_stream = SetpointStream(2, step_nm=1e3, max_extrapolation_s=dt_s)
        self.caught_up = 0                      # samples taken late, in a later callback
        self.fresh_since_s = [math.nan, math.nan]   # per joint: since when unheld (monotonic s)

    def stale_sensors(self) -> str:
        """A field or the load cells stale or never received, as of the last tick."""
        stale = [CLUTCHES[k] for k, st in enumerate(self.stale_hold.stale) if st]
        if stale:
            return f'field data stale (> {self.stale_hold.timeout_s:g} s): {", ".join(stale)}'
        if not all(math.isfinite(t) for t in self.lc_stream.t_last):
            return 'no load-cell samples yet'
        return ''

    def _calibration_step(self):
        run = self.calibration
        if run is not None and not run.abort_reason:
            stale = self.stale_sensors()
            if stale:
                run.abort_reason = stale
        return super()._calibration_step()

    def _take_load_cell(self, j: int, value_nm: float, stamp_s: float) -> None:
        self.lc_stream.receive(j, value_nm, stamp_s)

    def _setpoint_received(self, j: int, value_nm: float, now_s: float) -> None:
        self.stream.receive(j, value_nm, now_s)
        self.setpoint_rx_s[j] = now_s

    def tick(self, now_s: float, wall_s: float):
        """One timer callback: the control samples due since the last one; returns (currents
        (1, 3) A of the newest, clutches gone stale, clutches fresh again).

        Every elapsed period is one sample of the discrete-time loops (their dt): a late callback
        first takes the samples it missed (the setpoint spread from the last sample's to the
        newest, the sensors held) up to ``max_catch_up_steps``, beyond that they are dropped and
        counted. A late tick would otherwise double dT_d/dt and halve the adaptation's time base.
        """
        due = self.catch_up.due(now_s)
        for j in (0, 1):
            if (self.setpoint_timeout_s > 0
                    and now_s - self.setpoint_rx_s[j] > self.setpoint_timeout_s):
                self.stream.reset(j, 0.0)
            self.setpoint_now[0, j] = self.stream.sample(j, now_s)
        went, back = self.stale_hold.update(now_s)
        self.hold[0, :] = self.stale_hold.stale
        # a held joint (a stale field, or none yet: before the first sample) commands 0 A, so
        # its loops track 0 N*m meanwhile; once fresh, the stream's value reaches them scaled up
        # from 0 over START_RAMP_S (a soft start), instead of as the whole setpoint in e_T at once
        # (eq. 12's a*e_T: a current kick that rang the blocked joint into a supervisor trip
        # within ~10-50 ms when a reference streamed before the fields; a 30 ms step transition
        # still did, with the sensor delays of a realtime start)
        for j, held in enumerate((self.hold[0, 0] or self.hold[0, 1], self.hold[0, 2])):
            if held:
                self.fresh_since_s[j] = math.nan
            elif math.isnan(self.fresh_since_s[j]):
                self.fresh_since_s[j] = now_s
            ramp = 0.0 if held else min(1.0, (now_s - self.fresh_since_s[j]) / START_RAMP_S)
            if ramp < 1.0:
                self.setpoint_now[0, j] *= ramp
        self.load_cell[0, 0] = self.lc_stream.sample(0, wall_s)
        self.load_cell[0, 1] = self.lc_stream.sample(1, wall_s)
        prev = self.setpoint.copy() if due > 1 else None
        # a calibration takes one procedure step per callback: each command then has its sample
        current = self._calibration_step()
        for i in range(1, due + 1 if current is None else 1):
            if prev is None:
                self.setpoint[:] = self.setpoint_now
            else:
                self.setpoint[:] = prev + (self.setpoint_now - prev) * (i / due)
            current = self.loop.step(self.setpoint, self.field_t, self.slip, self.load_cell,
                                     hold=self.hold)
        self.samples = self.catch_up.done
        self.caught_up += due - 1
        self.ticks += 1
        sat = self.loop.saturated
        for k, st in enumerate(self.stats):
            # the sample's age from its own stamp: a backlog in the executor shows here
            st.tick(now_s, wall_s - self.field_stamp_s[k], bool(sat[0, k]))
        return current, went, back

    def _status(self, k: int):
        stale = self.stale_hold.stale
        if stale[k]:
            return ERROR, 'field data stale: its joint at 0 A'
        if k < 2 and stale[1 - k]:
            return ERROR, f'at 0 A: {CLUTCHES[1 - k]} of the same joint is stale'
        return None

    def _sample_counts(self) -> dict:
        return {'caught_up_samples': self.caught_up, 'overruns': self.catch_up.overruns,
                'dropped_samples': self.catch_up.skipped}


TIMINGS = ('realtime', 'lockstep')


def controller_runtime(loop: ArmTorqueLoop, dt_s: float, *, timing: str,
                       max_catch_up_steps: int, field_timeout_s: float,
                       setpoint_timeout_s: float, watchdog_s: float,
                       start_s: float) -> LockstepController | RealtimeController:
    """The loops' core in the driver of ``timing`` ('realtime' | 'lockstep')."""
    common = dict(field_timeout_s=field_timeout_s, setpoint_timeout_s=setpoint_timeout_s,
                  start_s=start_s)
    if timing == 'lockstep':
        return LockstepController(loop, dt_s, watchdog_s=watchdog_s, **common)
    if timing == 'realtime':
        return RealtimeController(loop, dt_s, max_catch_up_steps=max_catch_up_steps, **common)
    raise ValueError(f'timing: must be one of {TIMINGS}, got {timing!r}')
