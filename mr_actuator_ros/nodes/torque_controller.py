"""torque_controller: one torque loop per MR clutch at 1 kHz (thin shell over control.ArmTorqueLoop).

Subscribes (raw CDR, parsed without building message objects; interface.py has the layouts):
  mr_arm/sensors                       sensor_msgs/JointState  the hardware sample: Hall fields T,
                                                               velocities rad/s (slip), load cells N*m
  mr_arm/torque_setpoint               sensor_msgs/JointState  name = joints, effort = N*m at the
                                                               stamp (lockstep: the step it applies at)
  mr_arm/joint1/torque_setpoint,
  mr_arm/joint2/torque_setpoint        std_msgs/Float64        N*m, by hand (non-finite: refused)
Publishes:
  mr_arm/current_command      sensor_msgs/JointState  name = clutches, effort = A, every sample
  mr_arm/controller_state     sensor_msgs/JointState  a stamped named array, <clutch>/<quantity>:
      torque_desired, torque_estimate, error, current_command, v_hat, alpha_0..alpha_m;
      position = the values (N*m, N*m, N*m, A, A*s/T, T/s per T^i); every state_publish_divider
  /diagnostics                per loop: rate, period jitter, field age, saturation, refused input
Service: ~/reset_adaptation, ~/rearm (std_srvs/Trigger).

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

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr, interface
from mr_actuator_ros.control.calibration import file_sha256, load_calibration
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.nodes.common import RawInputs, declare_parameters, run, status
from mr_actuator_ros.runtime.controller import ControllerRuntime, LoopFactory

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# stamped setpoints are published ahead of the simulation; a late subscriber gets them too
STAMPED_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)  # as arm_sim's: 1 s of repair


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
        self.calibration_values = self._calibration_values()
        self.divider = p['state_publish_divider']
        self.rt = ControllerRuntime(
            self.factory.warm(p, self.dt_s, self.calibration), self.dt_s, lockstep=self.sim_time,
            max_catch_up_steps=int(p['max_catch_up_steps']), field_timeout_s=p['field_timeout_s'],
            setpoint_timeout_s=p['setpoint_timeout_s'], watchdog_s=float(p['sim_watchdog_timeout_s']),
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
        self.sensor_index = None
        self.create_service(Trigger, '~/reset_adaptation', self._reset_cb)
        self.create_service(Trigger, '~/rearm', self._rearm_cb)
        self.tripped_reported = False
        self.trip_stamp_s = math.nan           # time of the last trip (ROS time), s
        # subscriptions last: a simulator waiting for this node starts once the loops are warm
        self.inputs = RawInputs(self)
        self.inputs.subscribe(JointState, interface.SENSORS, self._sensors_cb, QOS)
        self.inputs.subscribe(JointState, interface.TORQUE_SETPOINT, self._setpoints_cb,
                              STAMPED_QOS if self.sim_time else QOS)
        for j, joint in enumerate(interface.JOINTS):
            self.inputs.subscribe(Float64, interface.joint_setpoint_topic(joint),
                                  self._setpoint_cb(j), QOS)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if self.sim_time:
            self.create_timer(0.1, self._watchdog, clock=wall)
        else:
            self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics, clock=wall)
        self.get_logger().info(f"torque_controller: mode={p['mode']} gains={p['gain_set']} "
                               f"{'on simulated time (lockstep)' if self.sim_time else 'at ' + format(p['control_rate_hz'], 'g') + ' Hz'}")

    # ------------------------------------------------------------------ parameters, services
    def _default_gains(self, p: dict) -> dict:
        self.factory = LoopFactory(p, self.sim_time)
        return self.factory.default_gains()

    def _apply_parameters(self, changes: dict) -> None:
        """``ros2 param set`` (values already checked against their declarations): applied to
        the running loops, or ValueError with the reason and nothing changed."""
        p = {**self.p, **changes}
        if self.factory.apply(self.rt, p, changes):
            self.get_logger().info(f"torque_controller: mode switched to {p['mode']}")
        self.divider = p['state_publish_divider']

    def _reset_cb(self, request, response):
        self.rt.loop.reset()
        self.tripped_reported = False
        response.success = True
        response.message = f'{self.rt.loop.mode}: parameters reset to their priors, supervisor re-armed'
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
        was_tripped = self.rt.watchdog_tripped
        out = self.rt.lockstep_sample(time.monotonic())
        if out is None:
            return
        if was_tripped:
            self.get_logger().info('simulation answering again: loops resumed')
        current, stamp_ns = out
        self._publish(current, stamp_ns)

    def _watchdog(self):
        """Lockstep, on the wall clock: no sample for ``sim_watchdog_timeout_s`` -> ERROR and 0 A
        on every clutch, every 0.1 s."""
        was_tripped = self.rt.watchdog_tripped
        if not self.rt.watchdog(time.monotonic()):
            return
        if not was_tripped:
            self.get_logger().error(f'no samples from the simulation for {self.rt.watchdog_s:g} s '
                                    '(sim_watchdog_timeout_s): commanding 0 A')
        self.cmd_pub.publish(self.cmd_tpl.fill(time.time_ns(), effort=(0.0,) * len(CLUTCHES)))

    def _tick(self):
        """Realtime: the control samples due since the last callback, then one command."""
        current, went, back = self.rt.tick(time.monotonic(), time.time())
        for k in went:
            self.get_logger().error(f'{CLUTCHES[k]}: field data stale (> '
                                    f'{self.rt.stale_hold.timeout_s:g} s): every clutch of its '
                                    f'joint at 0 A')
        for k in back:
            self.get_logger().info(f'{CLUTCHES[k]}: field data fresh again')
        self._publish(current, time.time_ns())

    # ------------------------------------------------------------------ outputs
    def _publish(self, current, stamp_ns: int):
        """The commands; the supervisor's trip logged once; controller_state every divider."""
        self.cmd_pub.publish(self.cmd_tpl.fill(stamp_ns, effort=current[0].tolist()))
        self._check_supervisor(stamp_ns)
        if self.rt.ticks % self.divider == 0:
            stamp = stamp_ns if self.sim_time else self.get_clock().now().nanoseconds
            row = [v for r in self.rt.state_rows(current, self.n_alpha) for v in r]
            self.state_pub.publish(self.state_tpl.fill(stamp, position=row))

    def _calibration_values(self) -> list:
        """Per clutch, what /diagnostics says of the curve in use: the file, its SHA-256 and the
        clutch's fit residual (N*m), or that the datasheet curve runs uncalibrated."""
        if self.calibration is None:
            return [{'calibration': 'none (datasheet curve)'} for _ in CLUTCHES]
        sha = file_sha256(self.p['calibration_file'])
        return [{'calibration': self.p['calibration_file'], 'calibration_sha256': sha,
                 'calibration_fit_residual_nm': cc.figures.get('fit_residual_nm', math.nan)}
                for cc in self.calibration.for_clutches(CLUTCHES)]

    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for k, (level, text, values) in enumerate(self.rt.diagnostics(time.monotonic())):
            values.update({'gain_set': self.p['gain_set'], **self.calibration_values[k],
                           'state_publish_divider': self.divider,
                           'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER'),
                           **self.inputs.values()})
            if self.rt.loop.supervisor is not None:
                values['supervisor_tripped_at_s'] = self.trip_stamp_s
            arr.status.append(status(f'torque_controller: loop {CLUTCHES[k]}', CLUTCHES[k],
                                     level, text, values))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(TorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
