"""torque_controller: one torque loop per MR clutch at 1 kHz (thin shell over
control.ArmTorqueLoop).

Subscribes (raw CDR, parsed without building message objects; interface.py has the layouts):
  mr_arm/sensors                       sensor_msgs/JointState  the hardware sample: Hall fields T,
                                                               velocities rad/s (slip), load cells
                                                               N*m
  mr_arm/torque_setpoint               sensor_msgs/JointState  name = joints, effort = N*m at the
                                                               stamp (lockstep: the step it
                                                               applies at)
  mr_arm/joint_command                 sensor_msgs/JointState  name = joints, effort = N*m, held
                                                               from the next sample (a topic-based
                                                               ros2_control system's commands)
  mr_arm/joint1/torque_setpoint,
  mr_arm/joint2/torque_setpoint        std_msgs/Float64        N*m, by hand (non-finite: refused)
Publishes:
  mr_arm/current_command      sensor_msgs/JointState  name = clutches, effort = A, every sample
  mr_arm/controller_state     sensor_msgs/JointState  a stamped named array, <clutch>/<quantity>:
      torque_desired, torque_estimate, error, current_command, v_hat, alpha_0..alpha_m;
      position = the values (N*m, N*m, N*m, A, A*s/T, T/s per T^i); every state_publish_divider
  /diagnostics                per loop: rate, period jitter, field age, saturation, refused input,
                              the calibration in use and the calibrate action's state
Also subscribes to /diagnostics (arm_sim's mode: are the outputs blocked?).
Services: ~/reset_adaptation, ~/rearm (std_srvs/Trigger).
Action: ~/calibrate (mr_actuator_interfaces/action/Calibrate): the clutch calibration through
these topics, with the outputs blocked (runtime/calibration.py); on success the loops restart on
the new curve (the ``calibration_file`` parameter is set to the file written).

Timing (runtime/controller.py): with ``use_sim_time`` false (realtime) a 1 kHz wall-clock timer
ticks the loops; with it true (arm_sim ``timing: lockstep``) one control sample per simulation
step, once that step's sample is in, with the setpoint of that step where a stamped stream gives
one. A wall-clock watchdog (``sim_watchdog_timeout_s``) gives ERROR and 0 A when the simulation
stops answering. One timer serves the three loops (one batched kernel call). Every subscription
refuses and counts bytes it cannot parse (nodes.common.RawInputs).
"""
from __future__ import annotations

import math
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from pathlib import Path

from rclpy.action import ActionServer, CancelResponse
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr, interface
from mr_actuator_ros.control.calibration import file_sha256, load_calibration
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.nodes.common import (RawInputs, StepLink, declare_parameters, run,
                                          spin_until_stopped, status)
from mr_actuator_ros.runtime.calibration import (CalibrationRun, default_output, figures,
                                                 goal_settings, refusal)
from mr_actuator_ros.runtime.controller import (HANDOVER_MAX_S, LoopFactory, controller_runtime,
                                                default_gains)

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# stamped setpoints are published ahead of the simulation; a late subscriber gets them too
STAMPED_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
# as arm_sim's: 1 s of repair
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


class TorqueController(Node):
    def __init__(self, link: StepLink | None = None, **node_options):
        """``node_options``: rclpy Node keywords (arm_composed sets its clock). ``link``
        (arm_composed): the samples come from arm_sim, and the commands go back to it, by a call
        (nodes.common.StepLink) rather than a subscription."""
        super().__init__('torque_controller', **node_options)
        self.link = link
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        p = declare_parameters(self, 'torque_controller',
                               defaults=lambda given: default_gains(given, self.sim_time),
                               validate=self._check_parameters, apply=self._apply_parameters)
        self.p = p
        self.factory = LoopFactory(p)
        self.dt_s = 1.0 / p['control_rate_hz']
        # `mr_arm calibrate --plant arm`: per-clutch curves and Hall zeros (ValueError if
        # malformed)
        self.calibration = (load_calibration(p['calibration_file'], 'arm')
                            if p['calibration_file'] else None)
        self.calibration_values = self._calibration_values(p['calibration_file'])
        self.divider = p['state_publish_divider']
        self.rt = controller_runtime(
            self.factory.warm(p, self.dt_s, self.calibration), self.dt_s,
            timing='lockstep' if self.sim_time else 'realtime',
            max_catch_up_steps=int(p['max_catch_up_steps']), field_timeout_s=p['field_timeout_s'],
            setpoint_timeout_s=p['setpoint_timeout_s'],
            watchdog_s=float(p['sim_watchdog_timeout_s']),
            start_s=time.monotonic())
        self.cmd_pub = self.create_publisher(JointState, interface.CURRENT_COMMAND, PUB_QOS)
        self.state_pub = self.create_publisher(JointState, interface.CONTROLLER_STATE, PUB_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        m = self.factory.ctrl.adaptive.m
        self.n_alpha = m + 1
        names = interface.state_names(self.n_alpha)
        raw = serialize_message(JointState(name=names, position=[0.0] * len(names)))
        self.state_tpl = cdr.Template(raw, cdr.joint_state_layout(raw))
        raw = serialize_message(JointState(name=list(CLUTCHES), effort=[0.0] * len(CLUTCHES)))
        self.cmd_tpl = cdr.Template(raw, cdr.joint_state_layout(raw))
        self.sensors_reader, self.setpoint_reader = cdr.NamedReader(), cdr.NamedReader()
        self.command_reader = cdr.NamedReader()
        self.sensor_index = None
        self.create_service(Trigger, '~/reset_adaptation', self._reset_cb)
        self.create_service(Trigger, '~/rearm', self._rearm_cb)
        self.tripped_reported = False
        self.trip_stamp_s = math.nan           # time of the last trip (ROS time), s
        self.arm_mode = None                   # arm_sim's mode from /diagnostics
        self.calibrate_state = 'idle'
        self.cal_handle = self.cal_future = None
        self.Calibrate = None
        self.calibrate_at_start = bool(p['calibrate_at_start'])
        if self.sim_time and not self.calibrate_at_start:
            # the streams that begin at step 0 (an impedance reference answers each sample)
            self.rt.await_streams(int(p['await_setpoint_streams']))
        self._calibrate_server()
        # subscriptions last: a simulator waiting for this node starts once the loops are warm
        self.inputs = RawInputs(self)
        if link is not None:
            link.to_controller_cb = self.inputs.guard(interface.SENSORS, self._sensors_cb)
        else:
            self.inputs.subscribe(JointState, interface.SENSORS, self._sensors_cb, QOS)
        self.inputs.subscribe(JointState, interface.TORQUE_SETPOINT, self._setpoints_cb,
                              STAMPED_QOS if self.sim_time else QOS)
        # held commands at their sender's rate: best effort matches reliable and best-effort
        # publishers (topic_based_ros2_control's are reliable, depth 1); each is read in turn
        self.inputs.subscribe(JointState, interface.JOINT_COMMAND, self._joint_command_cb,
                              QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
        for j, joint in enumerate(interface.JOINTS):
            self.inputs.subscribe(Float64, interface.joint_setpoint_topic(joint),
                                  self._setpoint_cb(j), QOS)
        self.inputs.subscribe(DiagnosticArray, 'diagnostics', self._diagnostics_in,
                              QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if self.sim_time:
            self.create_timer(0.1, self._watchdog, clock=wall)
        else:
            self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics, clock=wall)
        self.get_logger().info(f"torque_controller: mode={p['mode']} deployment={p['deployment']} "
                               + ('on simulated time (lockstep)' if self.sim_time
                                  else 'at ' + format(p['control_rate_hz'], 'g') + ' Hz'))

    # ------------------------------------------------------------------ parameters, services
    def _check_parameters(self, p, changes: dict) -> None:
        """``ros2 param set`` (values already checked against their declarations): ValueError
        with the reason if the running loops cannot take ``changes`` now."""
        self.factory.check(self.rt, p, changes)

    def _apply_parameters(self, p, changes: dict) -> None:
        """The changes checked, applied to the running loops from the next control sample."""
        self.p = p
        if self.factory.apply(self.rt, p, changes):
            if 'calibration_file' in changes:
                self.calibration = self.factory.calibration
                self.calibration_values = self._calibration_values(p['calibration_file'])
                self.get_logger().info('torque_controller: loops restarted on the calibration '
                                       f"{p['calibration_file'] or 'none (datasheet curve)'}")
            else:
                self.get_logger().info(f"torque_controller: mode switched to {p['mode']}")
        self.divider = p['state_publish_divider']

    def _reset_cb(self, request, response):
        self.rt.loop.reset()
        self.tripped_reported = False
        response.success = True
        response.message = (f'{self.rt.loop.mode}: parameters reset to their priors, '
                            'supervisor re-armed')
        return response

    def _rearm_cb(self, request, response):
        sup = self.rt.loop.supervisor
        was = sup.reason() if sup is not None else ''
        self.rt.loop.rearm()
        self.tripped_reported = False
        response.success = True
        response.message = f're-armed (was: {was})' if was else 'not tripped: nothing to re-arm'
        if was:
            self.get_logger().info(f'supervisor re-armed (was: {was})')
        return response

    def _check_supervisor(self, stamp_ns: int):
        """Log a trip once, when it happens (its ERROR stays on /diagnostics until re-armed);
        ``stamp_ns``: the control sample's time (simulated in lockstep, else the system clock)."""
        sup = self.rt.loop.supervisor
        if sup is not None and sup.tripped[0] and not self.tripped_reported:
            self.tripped_reported = True
            self.trip_stamp_s = stamp_ns * 1e-9
            self.get_logger().error(f'supervisor tripped: {sup.reason()}: every clutch at 0 A '
                                    'until ~/rearm or ~/reset_adaptation')

    # ------------------------------------------------------------------ calibrate action
    def _calibrate_server(self):
        """~/calibrate, if mr_actuator_interfaces is installed (it is built beside this
        package)."""
        try:
            from mr_actuator_interfaces.action import Calibrate
        except ImportError:
            self.get_logger().warning('mr_actuator_interfaces is not installed: no ~/calibrate '
                                      'action (build it with this package, docs/usage.md)')
            return
        self.Calibrate = Calibrate
        self.cal_server = ActionServer(self, Calibrate, '~/calibrate', self._calibrate,
                                       cancel_callback=lambda _: CancelResponse.ACCEPT)

    async def _calibrate(self, handle):
        """A goal: refused with the reason (aborted, success false), or run sample by sample
        (_calibration_progress) until it succeeds, is canceled or aborts."""
        g = handle.request
        try:
            settings = goal_settings(g.ramp_s, g.demag_s, g.zero_s)
            out = Path(g.output_file).expanduser().resolve() if g.output_file else default_output()
            reason = refusal(self.rt, self.p['outputs'], self.arm_mode, out,
                             self.rt.calibration is not None or self.cal_future is not None
                             or self.rt.handover is not None)
        except ValueError as exc:
            reason = str(exc)
        if reason:
            self.get_logger().warning(f'calibrate: refused: {reason}')
            handle.abort()
            return self.Calibrate.Result(success=False, message=f'refused: {reason}')
        self.cal_handle, self.cal_future = handle, Future()
        self._start_run(out, **settings)
        outcome, result = await self.cal_future
        self.cal_handle = self.cal_future = None
        getattr(handle, outcome)()                  # succeed, canceled or abort
        self.calibrate_state = f'idle (last: {outcome}: {result.message})'
        # one call site per severity: rclpy refuses a site whose severity changes between calls
        if outcome == 'succeed':
            self.get_logger().info(f'calibrate: {result.message}')
        else:
            self.get_logger().warning(f'calibrate: {result.message}')
        return result

    def _start_run(self, out: Path, await_streams: int = 0, **settings):
        run = CalibrationRun(self.factory.arm, self.dt_s, out, await_streams=await_streams,
                             non_finite_inputs=self.rt.non_finite_inputs, **settings)
        self.rt.calibration = run
        self.calibrate_state = 'running'
        self.get_logger().info(f'calibrate: started ({run.proc.total_steps} control samples), '
                               f'writing {out}')

    def _calibrate_now(self):
        """calibrate_at_start: once the sensors are usable (lockstep: before sample 0 is
        answered, so the run starts there), the procedure at its defaults, or ERROR and the
        loops uncalibrated, with the reason."""
        if self.rt.stale_sensors():
            return
        self.calibrate_at_start = False
        out = Path(self.p['calibration_output']).expanduser().resolve() \
            if self.p['calibration_output'] else default_output()
        reason = refusal(self.rt, self.p['outputs'], self.arm_mode, out, False)
        if reason:
            self.calibrate_state = f'idle (calibrate_at_start refused: {reason})'
            self.get_logger().error(f'calibrate_at_start: refused: {reason}: the loops run '
                                    'uncalibrated')
            self.rt.await_streams(int(self.p['await_setpoint_streams']))
            return
        self._start_run(out, await_streams=int(self.p['await_setpoint_streams']))

    def _calibration_progress(self):
        """After each control sample: cancel, feedback, or the end of the run."""
        run = self.rt.calibration
        if run is not None and self.cal_handle is None:
            if run.feedback_due():
                p = run.proc
                self.calibrate_state = f'running: {p.phase} {p.clutch}, ' \
                                       f'{100 * p.fraction_done:.0f} %'
        elif run is not None:
            if self.cal_handle.is_cancel_requested:
                # the run ends at the next sample, which starts its currents' handover ramp
                run.abort_reason = 'canceled'
            elif run.feedback_due():
                p = run.proc
                self.cal_handle.publish_feedback(self.Calibrate.Feedback(
                    phase=p.phase, clutch=p.clutch, fraction_done=p.fraction_done,
                    elapsed_s=run.samples * self.dt_s))
                self.calibrate_state = f'running: {p.phase} {p.clutch}, ' \
                                       f'{100 * p.fraction_done:.0f} %'
        run, self.rt.calibration_ended = self.rt.calibration_ended, None
        if run is None:
            return
        outcome, result = self._calibration_outcome(run)
        if self.cal_future is not None:
            self.cal_future.set_result((outcome, result))
        else:                                   # calibrate_at_start: no goal to answer
            self.calibrate_state = f'idle (last: {outcome}: {result.message})'
            if outcome == 'succeed':            # one call site per severity (as above)
                self.get_logger().info(f'calibrate_at_start: {result.message}')
            else:
                self.get_logger().error(f'calibrate_at_start: {result.message}')

    def _calibration_outcome(self, run) -> tuple:
        R = self.Calibrate.Result if self.Calibrate is not None else _Result
        kept = f"the loops keep their curve ({self.p['calibration_file'] or 'datasheet'})"
        if run.abort_reason == 'canceled':
            return 'canceled', R(success=False, message=f'canceled: {kept}')
        if run.abort_reason:
            return 'abort', R(success=False, message=f'aborted: {run.abort_reason}: {kept}')
        try:
            cal, sha = run.finish(dt_s=self.dt_s)
            self.factory.preloaded = (str(run.output), cal)      # applied as it is, not re-read
            done = self.set_parameters([Parameter('calibration_file', value=str(run.output))])[0]
        except (ValueError, OSError) as exc:
            return 'abort', R(success=False, message=f'aborted: {exc}: {kept}')
        if not done.successful:
            return 'abort', R(success=False, file=str(run.output), sha256=sha,
                              message=f'wrote {run.output} but did not apply it: {done.reason}')
        return 'succeed', R(success=True, file=str(run.output), sha256=sha,
                            message=f'wrote {run.output}; the loops run on it',
                            clutches=list(CLUTCHES), **figures(cal, CLUTCHES))

    def _diagnostics_in(self, raw: bytes):
        """arm_sim's mode (blocked or free) from its /diagnostics status."""
        try:
            arr = deserialize_message(raw, DiagnosticArray)
        except RuntimeError:
            raise ValueError('not a DiagnosticArray') from None
        for st in arr.status:
            if st.hardware_id == 'arm_sim' and st.name == 'arm_sim: plant':
                for kv in st.values:
                    if kv.key == 'mode':
                        self.arm_mode = kv.value

    # ------------------------------------------------------------------ inputs
    def _sensors_cb(self, raw: bytes):
        stamp_ns, index, pos, _, _ = self.sensors_reader.read(raw)
        if self.sensor_index is None or index is not self.sensor_index[0]:
            try:
                i = [index[n] for n in interface.SENSOR_NAMES]
            except KeyError as e:
                self.sensor_index = None
                raise ValueError(f'no {e} in its names') from None
            # (field, velocity, load cell) index groups of this layout
            self.sensor_index = (index, i[interface.FIELD], i[interface.VELOCITY],
                                 i[interface.LOAD_CELL])
        if len(pos) != len(index):
            raise ValueError(f'{len(pos)} values for {len(index)} names')
        _, fi, vi, li = self.sensor_index
        self.rt.sensors([pos[k] for k in fi], [pos[k] for k in vi], [pos[k] for k in li],
                        stamp_ns * 1e-9, stamp_ns, time.monotonic())
        if self.sim_time:
            self._lockstep_tick()

    def _setpoints_cb(self, raw: bytes):
        """A JointState of joint setpoints. In lockstep its stamp is the step it applies at (a
        joint that has one is then waited for at every step: by hand, use the Float64 topics)."""
        stamp_ns, index, effort = self.setpoint_reader.named_efforts(raw, interface.JOINTS)
        for name, i in index.items():
            j = interface.JOINTS.index(name)
            if self.sim_time:
                ok = self.rt.stamped_setpoint(j, stamp_ns, effort[i])
            else:
                ok = self.rt.setpoint_in(j, effort[i], time.monotonic())
            if not ok:
                self.get_logger().error(f'{name}: refused non-finite torque setpoint {effort[i]}',
                                        throttle_duration_sec=1.0)
        if self.sim_time:
            self._lockstep_tick()

    def _joint_command_cb(self, raw: bytes):
        """Joint effort commands (a topic-based ros2_control system): held, as the Float64
        setpoints, from the next sample on; the stamp is not a step."""
        _, index, effort = self.command_reader.named_efforts(raw, interface.JOINTS)
        now = time.monotonic()
        for name, i in index.items():
            if not self.rt.setpoint_in(interface.JOINTS.index(name), effort[i], now):
                self.get_logger().error(f'{name}: refused non-finite joint command {effort[i]}',
                                        throttle_duration_sec=1.0)

    def _setpoint_cb(self, j: int):
        joint = interface.JOINTS[j]

        def cb(raw: bytes):
            value = cdr.float64(raw)
            if not self.rt.setpoint_in(j, value, time.monotonic()):
                self.get_logger().error(f'{joint}: refused non-finite torque setpoint {value}',
                                        throttle_duration_sec=1.0)
        return cb

    # ------------------------------------------------------------------ timing
    def _lockstep_tick(self):
        """One control sample once the step's samples (and stamped setpoints) are all in."""
        if self.calibrate_at_start:
            self._calibrate_now()
        was_tripped = self.rt.watchdog_tripped
        out = self.rt.lockstep_sample(time.monotonic())
        if out is None:
            return
        if was_tripped:
            self.get_logger().info('simulation answering again: loops resumed')
        current, stamp_ns = out
        self._publish(current, stamp_ns)
        self._calibration_progress()

    def _watchdog(self):
        """Lockstep, on the wall clock: no sample for ``sim_watchdog_timeout_s`` -> ERROR and 0 A
        on every clutch, every 0.1 s."""
        was_tripped = self.rt.watchdog_tripped
        if not self.rt.watchdog(time.monotonic()):
            return
        if not was_tripped:
            self.get_logger().error(f'no samples from the simulation for {self.rt.watchdog_s:g} s '
                                    '(sim_watchdog_timeout_s): commanding 0 A')
        run = self.rt.calibration
        if run is not None:
            run.abort_reason = 'the simulation stopped answering (no samples)'
            self.rt.calibration, self.rt.calibration_ended = None, run
            self._calibration_progress()
        self.cmd_pub.publish(self.cmd_tpl.fill(time.time_ns(), effort=(0.0,) * len(CLUTCHES)))

    def _tick(self):
        """Realtime: the control samples due since the last callback, then one command."""
        if self.calibrate_at_start:
            self._calibrate_now()
        current, went, back = self.rt.tick(time.monotonic(), time.time())
        for k in went:
            self.get_logger().error(f'{CLUTCHES[k]}: field data stale (> '
                                    f'{self.rt.stale_hold.timeout_s:g} s): every clutch of its '
                                    f'joint at 0 A')
        for k in back:
            self.get_logger().info(f'{CLUTCHES[k]}: field data fresh again')
        self._publish(current, time.time_ns())
        self._calibration_progress()

    def spin(self, executor, stop):
        """nodes.common.run's loop. At SIGINT/SIGTERM a calibration still running is aborted
        and its currents ramp down (the runtime's handover, HANDOVER_MAX_S at most; lockstep: as
        the samples come) before the node stops; then 0 A once."""
        spin_until_stopped(executor, stop)
        run = self.rt.calibration
        if run is None and self.rt.handover is None:
            return
        if run is not None and not run.abort_reason:
            run.abort_reason = 'interrupted (SIGINT/SIGTERM)'
        end = time.monotonic() + HANDOVER_MAX_S + 0.2
        while (self.rt.calibration is not None or self.rt.handover is not None) \
                and time.monotonic() < end and rclpy.ok():
            executor.spin_once(timeout_sec=0.01)
        if rclpy.ok():
            self.cmd_pub.publish(self.cmd_tpl.fill(time.time_ns(),
                                                   effort=(0.0,) * len(CLUTCHES)))

    # ------------------------------------------------------------------ outputs
    def _publish(self, current, stamp_ns: int):
        """The commands; the supervisor's trip logged once; controller_state every divider."""
        command = self.cmd_tpl.fill(stamp_ns, effort=current[0].tolist())
        self.cmd_pub.publish(command)
        if self.link is not None:
            self.link.to_simulator(command)
        self._check_supervisor(stamp_ns)
        if self.rt.ticks % self.divider == 0:
            stamp = stamp_ns if self.sim_time else self.get_clock().now().nanoseconds
            row = [v for r in self.rt.state_rows(current, self.n_alpha) for v in r]
            self.state_pub.publish(self.state_tpl.fill(stamp, position=row))

    def _calibration_values(self, path: str) -> list:
        """Per clutch, what /diagnostics says of the curve in use: the file, its SHA-256 and the
        clutch's fit residual (N*m), or that the datasheet curve runs uncalibrated."""
        if self.calibration is None:
            return [{'calibration': 'none (datasheet curve)'} for _ in CLUTCHES]
        sha = file_sha256(path)
        return [{'calibration': path, 'calibration_sha256': sha,
                 'calibration_fit_residual_nm': cc.figures.get('fit_residual_nm', math.nan)}
                for cc in self.calibration.for_clutches(CLUTCHES)]

    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for k, (level, text, values) in enumerate(self.rt.diagnostics(time.monotonic())):
            values.update({'deployment': self.p['deployment'], **self.calibration_values[k],
                           'calibrate': self.calibrate_state, 'outputs': self.p['outputs'],
                           'arm_sim_mode': self.arm_mode or 'unknown',
                           'state_publish_divider': self.divider,
                           'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER'),
                           'composition': getattr(self, 'composition', 'separate'),
                           **self.inputs.values()})
            if self.rt.loop.supervisor is not None:
                values['supervisor_tripped_at_s'] = self.trip_stamp_s
            arr.status.append(status(f'torque_controller: loop {CLUTCHES[k]}', CLUTCHES[k],
                                     level, text, values))
        self.diag_pub.publish(arr)


class _Result:
    """The action's result fields, where mr_actuator_interfaces is not installed."""

    def __init__(self, **fields):
        self.__dict__.update(fields)
        self.message = fields.get('message', '')


def main(args=None) -> int:
    return run(TorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
