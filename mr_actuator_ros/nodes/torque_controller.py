"""torque_controller: one torque loop per MR clutch at 1 kHz (thin shell over control.ArmTorqueLoop).

Subscribes (raw CDR, parsed without building message objects):
  /mr_arm/clutch/<clutch>/field          sensor_msgs/MagneticField  T
  /joint_states                          sensor_msgs/JointState     joint and motor velocities (slip),
                                                                    load-cell efforts (PID mode)
  /mr_arm/joint1/torque_setpoint,
  /mr_arm/joint2/torque_setpoint         std_msgs/Float64           N*m (non-finite: refused)
Publishes:
  /mr_arm/clutch/<clutch>/current_command   std_msgs/Float64  A, every tick
  /mr_arm/clutch/<clutch>/controller_state  sensor_msgs/JointState used as a stamped named array:
      name = torque_desired, torque_estimate, error, current_command, v_hat, alpha_0..alpha_m;
      position = the values (N*m, N*m, N*m, A, A*s/T, T/s per T^i)
  /diagnostics                              per loop: rate, period jitter, field age, saturation
Service: ~/reset_adaptation (std_srvs/Trigger): adapted parameters back to their priors.

Timing. With ``use_sim_time`` false (realtime) a 1 kHz wall-clock timer ticks the loops. With
``use_sim_time`` true (arm_sim ``timing: lockstep``) the loops run on simulated time: one control
sample per simulation step, taken as soon as that step's samples are all in, and the setpoint of
that step where a stamped stream gives one (``/mr_arm/<joint>/torque_setpoint_stamped``,
sensor_msgs/JointState, effort = N*m at the header's stamp); a Float64 setpoint applies from the
next step. This is what a sim-time timer does, without the race between ``/clock`` and the
samples on other topics (timing/lockstep.py). A wall-clock watchdog (``sim_watchdog_timeout_s``)
gives ERROR and 0 A when the simulation stops answering.

One timer serves the three loops in a fixed order (joint1_pos, joint1_neg, joint2): the loops
share one batched kernel call, one sample of every sensor, and a third of the timer callbacks of
a timer-per-loop layout (README: measured figures).
"""
from __future__ import annotations

import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr
from mr_actuator_ros.control import load_controller_params, load_pid_gains
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop, warm_up
from mr_actuator_ros.control.pid import PidGains
from mr_actuator_ros.control.calibration import load_calibration
from mr_actuator_ros.control.setpoint_stream import SetpointStream
from mr_actuator_ros.experiments.deployment import pid_key_for, realtime_adaptive_gains
from mr_actuator_ros.loop_stats import LoopStats
from mr_actuator_ros.model import CLUTCHES, load_plant_params
from mr_actuator_ros.nodes.common import declare_parameters, run, status
from mr_actuator_ros.timing import CatchUp, SampleSetBarrier, StaleHold

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# stamped setpoints are published ahead of the simulation; a late subscriber gets them too
STAMPED_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)  # as arm_sim's: 1 s of repair
ADAPTIVE_GAINS = ('a_per_s', 'nu', 'kappa')
PID_GAINS = ('kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm')


class TorqueController(Node):
    def __init__(self):
        super().__init__('torque_controller')
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        p = declare_parameters(self, 'torque_controller', resolve=self._default_gains,
                               apply=self._apply_parameters)
        self.p = p
        self.dt_s = 1.0 / p['control_rate_hz']
        # `mr_arm calibrate --plant arm`: per-clutch curves and Hall zeros (ValueError if malformed)
        self.calibration = (load_calibration(p['calibration_file'], 'arm')
                            if p['calibration_file'] else None)
        self._warm_up()
        self.setpoint_timeout_s = p['setpoint_timeout_s']
        self.divider = p['state_publish_divider']

        nc = len(CLUTCHES)
        self.field_t = np.zeros((1, nc))
        self.field_stamp_s = [-math.inf] * nc   # the sample's header stamp (system clock), s
        self.slip = np.zeros((1, nc))
        self.load_cell = np.zeros((1, 2))
        self.setpoint = np.zeros((1, 2))       # the last control sample's joint setpoints, N*m
        self.setpoint_now = np.zeros((1, 2))   # the stream sampled at this callback, N*m
        # realtime: samples due on the wall clock (sample 0 at the first tick), stale-field hold
        self.catch_up = CatchUp(self.dt_s, max_steps=int(p['max_catch_up_steps']), lead=1)
        self.stale_hold = StaleHold(nc, p['field_timeout_s'])
        self.samples = 0                       # control samples taken (callbacks + catch-up)
        self.caught_up = 0                     # samples taken late, in a later callback
        self._last_diag = (time.monotonic(), 0)
        self.setpoint_rx_s = [-math.inf, -math.inf]
        self.stream = SetpointStream(2)   # jitter-free resampling of setpoint streams at the ticks
        # The load cells (the PID's feedback, the supervisor's input), resampled at the tick time from their samples' stamps: the
        # simulator's and this timer's clocks are independent, and a tick that sees the same
        # sample twice and then two new ones turns the PID's derivative of a signal ringing at
        # the mount's 88 Hz into 0 / 2x spikes (measured: unstable over ROS at any ki with kd > 0).
        self.lc_stream = SetpointStream(2, step_nm=1e3, max_extrapolation_s=1.0 / p['control_rate_hz'])
        self.refused_setpoints = 0
        self.js_index = None
        self.hold = np.zeros((1, nc), dtype=bool)
        self.ticks = 0
        self.stats = [LoopStats() for _ in CLUTCHES]

        # lockstep (use_sim_time): the sample-set barrier; sources 0-2 the fields, 3 /joint_states
        self.barrier = SampleSetBarrier(nc + 1, 2)
        self.held_nm = [0.0, 0.0]               # Float64 setpoints, applied from the next step
        self.last_sample_s = None               # wall time of the newest sample (watchdog), s
        self.watchdog_tripped = False
        self.watchdog_s = float(p['sim_watchdog_timeout_s'])
        self.cmd_pubs = [self.create_publisher(Float64, f'mr_arm/clutch/{c}/current_command',
                                               PUB_QOS) for c in CLUTCHES]
        self.state_pubs = [self.create_publisher(JointState, f'mr_arm/clutch/{c}/controller_state',
                                                 PUB_QOS) for c in CLUTCHES]
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        m = self.ctrl.adaptive.m
        self.state_names = (['torque_desired', 'torque_estimate', 'error', 'current_command',
                             'v_hat'] + [f'alpha_{i}' for i in range(m + 1)])
        raw = serialize_message(JointState(name=list(self.state_names),
                                           position=[0.0] * len(self.state_names)))
        self.state_tpl = [cdr.Template(raw, cdr.joint_state_layout(raw)) for _ in CLUTCHES]
        self.create_service(Trigger, '~/reset_adaptation', self._reset_cb)
        self.create_service(Trigger, '~/rearm', self._rearm_cb)
        self.tripped_reported = False
        self.trip_stamp_s = math.nan           # time of the last trip (ROS time), s
        # subscriptions last: a simulator waiting for this node starts once the loops are warm
        for k, c in enumerate(CLUTCHES):
            self.create_subscription(MagneticField, f'mr_arm/clutch/{c}/field', self._field_cb(k), QOS, raw=True)
        self.create_subscription(JointState, 'joint_states', self._js_cb, QOS, raw=True)
        for j, joint in enumerate(('joint1', 'joint2')):
            self.create_subscription(Float64, f'mr_arm/{joint}/torque_setpoint',
                                     self._setpoint_cb(j), QOS, raw=True)
            if self.sim_time:
                self.create_subscription(JointState, f'mr_arm/{joint}/torque_setpoint_stamped',
                                         self._stamped_setpoint_cb(j), STAMPED_QOS, raw=True)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if self.sim_time:
            self.create_timer(0.1, self._watchdog, clock=wall)
        else:
            self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics, clock=wall)
        self.get_logger().info(f"torque_controller: mode={p['mode']} gains={p['gain_set']} "
                               f"{'on simulated time (lockstep)' if self.sim_time else 'at ' + format(p['control_rate_hz'], 'g') + ' Hz'}")

    # ------------------------------------------------------------------ construction, parameters
    def _default_gains(self, p: dict) -> dict:
        """The gains' defaults: the gain set's values in controller.yaml and pid_gains.yaml
        (resolves ``gain_set`` '' too)."""
        if p['gain_set'] == '':
            p['gain_set'] = 'paper' if self.sim_time else 'realtime'
        self.arm = load_plant_params(p['plant_config'] or None).arm
        self.ctrl = load_controller_params(p['controller_config'] or None, plant='arm')
        ad = self.ctrl.adaptive
        gains = {'a_per_s': ad.a_per_s, 'nu': ad.nu, 'kappa': ad.kappa}
        if p['gain_set'] == 'realtime':
            gains.update(realtime_adaptive_gains(p['controller_config'] or None))
        pid = load_pid_gains(pid_key_for(p['pid_scenario'], p['gain_set']),
                             p['pid_gains_file'] or None)
        gains.update(kp_a_per_nm=pid.kp_a_per_nm, ki_a_per_nm_s=pid.ki_a_per_nm_s,
                     kd_a_s_per_nm=pid.kd_a_s_per_nm)
        return {k: float(v) for k, v in gains.items()}

    def _make_loop(self, mode: str, p: dict | None = None) -> ArmTorqueLoop:
        p = self.p if p is None else p
        gains = PidGains(p['kp_a_per_nm'], p['ki_a_per_nm_s'], p['kd_a_s_per_nm']) \
            if mode == 'pid' else None
        loop = ArmTorqueLoop(mode, self.arm, self.ctrl, self.dt_s, n=1, pid_gains=gains,
                             calibration=self.calibration)
        loop.set_gains(**{k: p[k] for k in (ADAPTIVE_GAINS if mode == 'adaptive' else PID_GAINS)})
        if loop.supervisor is not None:
            loop.supervisor.enabled = p['supervisor']
        return loop

    def _warm_up(self):
        """Compile every kernel either mode can reach before the first tick (arm_loop.warm_up),
        then start from a fresh loop (exactly the state the offline runner starts from)."""
        warm_up(self.arm, self.ctrl, self.dt_s,
                PidGains(*(self.p[k] for k in PID_GAINS)))
        self.loop = self._make_loop(self.p['mode'])

    def _apply_parameters(self, changes: dict) -> None:
        """``ros2 param set`` (values already checked against their declarations): applied to
        the running loops, or ValueError with the reason and nothing changed."""
        p = {**self.p, **changes}
        loop = self.loop
        if p['mode'] != loop.mode:
            if loop.supervisor is not None and loop.supervisor.tripped.any():
                raise ValueError('mode: not switched while the supervisor is tripped '
                                 f'({loop.supervisor.reason()}); call ~/rearm first')
            loop = self._make_loop(p['mode'], p)      # kernels warm: no compile here
        else:
            mine = ADAPTIVE_GAINS if loop.mode == 'adaptive' else PID_GAINS
            loop.set_gains(**{k: v for k, v in changes.items() if k in mine})
        if loop is not self.loop:
            self.loop = loop
            self.get_logger().info(f"torque_controller: mode switched to {p['mode']}")
        self.stale_hold.timeout_s = p['field_timeout_s']
        self.setpoint_timeout_s = p['setpoint_timeout_s']
        self.divider = p['state_publish_divider']
        if loop.supervisor is not None:
            loop.supervisor.enabled = p['supervisor']

    def _reset_cb(self, request, response):
        self.loop.reset()
        self.tripped_reported = False
        response.success = True
        response.message = f'{self.loop.mode}: parameters reset to their priors, supervisor re-armed'
        return response

    def _rearm_cb(self, request, response):
        sup = self.loop.supervisor
        was = sup.reason() if sup is not None else ''
        self.loop.rearm()
        self.tripped_reported = False
        response.success = True
        response.message = f're-armed (was: {was})' if was else 'not tripped: nothing to re-arm'
        if was:
            self.get_logger().info(f'supervisor re-armed (was: {was})')
        return response

    def _check_supervisor(self, stamp_ns: int):
        """Log a trip once, when it happens (its ERROR stays on /diagnostics until re-armed);
        ``stamp_ns``: the control sample's time (simulated in lockstep, else the system clock)."""
        sup = self.loop.supervisor
        if sup is not None and sup.tripped[0] and not self.tripped_reported:
            self.tripped_reported = True
            self.trip_stamp_s = stamp_ns * 1e-9
            self.get_logger().error(f'supervisor tripped: {sup.reason()}: every clutch at 0 A '
                                    'until ~/rearm or ~/reset_adaptation')

    # ------------------------------------------------------------------ inputs
    def _field_cb(self, k: int):
        def cb(raw: bytes):
            stamp, _, _, z = cdr.magnetic_field(raw)
            if math.isfinite(z):
                self.field_t[0, k] = z
                self.stale_hold.receive(k, time.monotonic())
                self.field_stamp_s[k] = stamp
                if self.sim_time:
                    self.barrier.sample(k, cdr.stamp_ns(raw))
                    self._lockstep_tick()
        return cb

    def _js_cb(self, raw: bytes):
        stamp, names, _, vel, eff = cdr.joint_state(raw)
        if self.js_index is None or len(names) != len(self.js_index[3]) or \
                names != self.js_index[3]:
            try:
                self.js_index = (names.index('joint1'), names.index('joint2'),
                                 names.index('motor'), names)
            except ValueError:
                self.get_logger().error(f'/joint_states without joint1/joint2/motor: {names}',
                                        throttle_duration_sec=5.0)
                self.js_index = None
                return
        i1, i2, im, _ = self.js_index
        wm, q1, q2 = vel[im], vel[i1], vel[i2]
        self.slip[0, 0] = wm - q1
        self.slip[0, 1] = wm + q1
        self.slip[0, 2] = wm - q2
        if self.sim_time:
            if len(eff) > max(i1, i2):
                self.load_cell[0, 0] = eff[i1]
                self.load_cell[0, 1] = eff[i2]
            self.last_sample_s = time.monotonic()
            self.barrier.sample(len(CLUTCHES), cdr.stamp_ns(raw))
            self._lockstep_tick()
        elif len(eff) > max(i1, i2):
            self.lc_stream.receive(0, eff[i1], stamp)
            self.lc_stream.receive(1, eff[i2], stamp)

    def _setpoint_cb(self, j: int):
        joint = ('joint1', 'joint2')[j]

        def cb(raw: bytes):
            value = cdr.float64(raw)
            if not math.isfinite(value):
                self.refused_setpoints += 1
                self.get_logger().error(f'{joint}: refused non-finite torque setpoint {value}',
                                        throttle_duration_sec=1.0)
                return
            now = time.monotonic()
            self.stream.receive(j, value, now)
            self.setpoint_rx_s[j] = now
            self.held_nm[j] = value
        return cb

    def _stamped_setpoint_cb(self, j: int):
        joint = ('joint1', 'joint2')[j]

        def cb(raw: bytes):
            _, names, _, _, eff = cdr.joint_state(raw)
            value = eff[names.index(joint)] if joint in names and len(eff) == len(names) else \
                (eff[0] if len(eff) == 1 else math.nan)
            if not math.isfinite(value):
                self.refused_setpoints += 1
                self.get_logger().error(f'{joint}: refused stamped setpoint without a finite '
                                        f'effort for {joint}: {names} {eff}',
                                        throttle_duration_sec=1.0)
                return
            self.barrier.setpoint(j, cdr.stamp_ns(raw), value)
            self._lockstep_tick()
        return cb

    # ------------------------------------------------------------------ lockstep (simulated time)
    def _lockstep_tick(self):
        """One control sample once the step's samples (and stamped setpoints) are all in."""
        s = self.barrier.due()
        if s is None:
            return
        if self.watchdog_tripped:
            self.watchdog_tripped = False
            self.get_logger().info('simulation answering again: loops resumed')
        self.setpoint[0, :] = self.barrier.take(s, self.held_nm)
        current = self.loop.step(self.setpoint, self.field_t, self.slip, self.load_cell)
        self._publish_commands(current)
        self._check_supervisor(s)
        self.samples += 1
        self.ticks += 1
        now = time.monotonic()
        sat = self.loop.saturated
        for k, st in enumerate(self.stats):
            st.tick(now, 0.0, bool(sat[0, k]))
        if self.ticks % self.divider == 0:
            self._publish_state(current, s)

    def _publish_commands(self, current):
        for k, value in enumerate(current[0].tolist()):
            self.cmd_pubs[k].publish(cdr.float64_bytes(value))

    def _watchdog(self):
        """Wall-clock watchdog of the lockstep loop: no sample for ``sim_watchdog_timeout_s``
        (the simulation died or stopped) -> ERROR and 0 A on every clutch, every 0.1 s."""
        if self.last_sample_s is None or \
                time.monotonic() - self.last_sample_s <= self.watchdog_s:
            return
        if not self.watchdog_tripped:
            self.watchdog_tripped = True
            self.get_logger().error(f'no samples from the simulation for {self.watchdog_s:g} s '
                                    '(sim_watchdog_timeout_s): commanding 0 A')
        zero = cdr.float64_bytes(0.0)
        for pub in self.cmd_pubs:
            pub.publish(zero)

    # ------------------------------------------------------------------ the 1 kHz tick
    def _tick(self):
        """One timer callback: the control samples due since the last one, then one command.

        The loops are discrete-time controllers at ``control_rate_hz``: every elapsed period is
        one sample of the prefilter, the allocator and eq. 6-16 (their dt). A callback that
        comes late (a busy or preempted machine: rclpy then skips the missed calls) first takes
        the samples it missed, the setpoint spread evenly from the last sample's to the newest,
        the sensors as they are now (held), up to ``max_catch_up_steps``; only the newest
        command is published. Beyond that the missed samples are dropped and counted
        (``overruns``). Without this, a late tick would double dT_d/dt and halve the
        adaptation's time base -- torque spikes that ring the load-cell mount's 88 Hz mode.
        """
        now = time.monotonic()
        due = self.catch_up.due(now)
        for j in (0, 1):
            if self.setpoint_timeout_s > 0 and now - self.setpoint_rx_s[j] > self.setpoint_timeout_s:
                self.stream.reset(j, 0.0)
            self.setpoint_now[0, j] = self.stream.sample(j, now)
        hold = self.hold
        went, back = self.stale_hold.update(now)
        for k in went:
            self.get_logger().error(f'{CLUTCHES[k]}: field data stale (> '
                                    f'{self.stale_hold.timeout_s:g} s): every clutch of its '
                                    f'joint at 0 A')
        for k in back:
            self.get_logger().info(f'{CLUTCHES[k]}: field data fresh again')
        hold[0, :] = self.stale_hold.stale
        wall = time.time()
        # the PID's feedback, and the supervisor's input in both modes
        self.load_cell[0, 0] = self.lc_stream.sample(0, wall)
        self.load_cell[0, 1] = self.lc_stream.sample(1, wall)
        prev = self.setpoint.copy() if due > 1 else None
        for i in range(1, due + 1):
            if prev is None:
                self.setpoint[:] = self.setpoint_now
            else:
                self.setpoint[:] = prev + (self.setpoint_now - prev) * (i / due)
            current = self.loop.step(self.setpoint, self.field_t, self.slip, self.load_cell,
                                     hold=hold)
        self.samples = self.catch_up.done
        self.caught_up += due - 1
        self._publish_commands(current)
        self._check_supervisor(time.time_ns())
        self.ticks += 1
        sat = self.loop.saturated
        for k, st in enumerate(self.stats):
            # sample age: from the sample's own stamp (the sensor's time), not from when this
            # process got to it -- a backlog in the executor shows here
            st.tick(now, wall - self.field_stamp_s[k], bool(sat[0, k]))
        if self.ticks % self.divider == 0:
            self._publish_state(current)

    def _publish_state(self, current, stamp_ns: int | None = None):
        if stamp_ns is None:
            stamp_ns = self.get_clock().now().nanoseconds
        loop = self.loop
        des, est = loop.clutch_des_nm[0].tolist(), loop.estimate_nm[0].tolist()
        v_hat, alpha = loop.parameters
        v_hat, cur = v_hat[0].tolist(), current[0].tolist()
        m1 = len(self.state_names) - 5
        for k, pub in enumerate(self.state_pubs):
            a = alpha[0, k].tolist() if alpha.shape[-1] else [math.nan] * m1
            pub.publish(self.state_tpl[k].fill(
                stamp_ns, position=[des[k], est[k], des[k] - est[k], cur[k], v_hat[k]] + a))

    # ------------------------------------------------------------------ diagnostics
    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        # control samples per second since the last report (callbacks + caught-up samples): the
        # loops' discrete-time rate; 'rate_hz' is the callback (= published command) rate
        now = time.monotonic()
        last_t, last_n = self._last_diag
        sample_rate = (self.samples - last_n) / (now - last_t) if now > last_t else math.nan
        self._last_diag = (now, self.samples)
        sup = self.loop.supervisor
        tripped = sup is not None and bool(sup.tripped[0])
        band_peak = sup.take_band_peak_nm()[0] if sup is not None else None
        for k, c in enumerate(CLUTCHES):
            s = self.stats[k].summary()
            if tripped:
                level, text = DiagnosticStatus.ERROR, (f'supervisor tripped: {sup.reason()}: '
                                                       '0 A until ~/rearm')
            elif self.sim_time and self.watchdog_tripped:
                level, text = DiagnosticStatus.ERROR, 'simulation stopped answering: commanding 0 A'
            elif self.sim_time and self.last_sample_s is None:
                level, text = DiagnosticStatus.OK, 'waiting for the simulation'
            elif self.stale_hold.stale[k] and not self.sim_time:
                level, text = DiagnosticStatus.ERROR, 'field data stale: its joint at 0 A'
            elif not self.sim_time and k < 2 and self.stale_hold.stale[1 - k]:
                level, text = DiagnosticStatus.ERROR, (f'at 0 A: {CLUTCHES[1 - k]} of the same '
                                                       'joint is stale')
            elif s.get('saturated_fraction', 0.0) > 0.5:
                level, text = DiagnosticStatus.WARN, 'current saturated'
            else:
                level, text = DiagnosticStatus.OK, 'OK'
            values = {'mode': self.loop.mode, 'gain_set': self.p['gain_set'],
                      'calibration': self.p['calibration_file'] or 'none (datasheet curve)',
                      'timing': 'lockstep' if self.sim_time else 'realtime'}
            values.update({key.replace('age_', 'field_age_'): v for key, v in s.items()})
            values['refused_setpoints'] = self.refused_setpoints
            # the gains the running loop uses (read back from it, not from the parameters)
            values.update(self.loop.gains)
            values['field_timeout_s'] = self.stale_hold.timeout_s
            values['setpoint_timeout_s'] = self.setpoint_timeout_s
            values['state_publish_divider'] = self.divider
            if sup is not None:
                values['supervisor'] = 'on' if sup.enabled else 'off'
                values['supervisor_tripped'] = tripped
                values['supervisor_trips'] = sup.trips
                values['supervisor_tripped_at_s'] = self.trip_stamp_s
                # the tracking error's RMS in the oscillation band: peak over the last report
                values['error_band_rms_peak_nm'] = float(band_peak[(0, 0, 1)[k]])
            values['scheduling'] = getattr(self, 'scheduling', 'SCHED_OTHER')
            values['control_samples'] = self.samples
            values['sample_rate_hz'] = sample_rate
            values['caught_up_samples'] = self.caught_up
            values['overruns'] = self.catch_up.overruns
            values['dropped_samples'] = self.catch_up.skipped
            arr.status.append(status(f'torque_controller: loop {c}', c, level, text, values))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(TorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
