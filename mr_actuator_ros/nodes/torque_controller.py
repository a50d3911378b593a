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

Timing (runtime/controller.py): with ``use_sim_time`` false (realtime) a 1 kHz wall-clock timer
ticks the loops; with it true (arm_sim ``timing: lockstep``) one control sample per simulation
step, once that step's samples are all in, with the setpoint of that step where a stamped stream
gives one (``mr_arm/<joint>/torque_setpoint_stamped``, sensor_msgs/JointState, effort = N*m at
the header's stamp). A wall-clock watchdog (``sim_watchdog_timeout_s``) gives ERROR and 0 A when
the simulation stops answering. One timer serves the three loops (one batched kernel call).
"""
from __future__ import annotations

import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr
from mr_actuator_ros.control.calibration import load_calibration
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.nodes.common import declare_parameters, run, status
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
        self.divider = p['state_publish_divider']
        self.rt = ControllerRuntime(
            self.factory.warm(p, self.dt_s, self.calibration), self.dt_s, lockstep=self.sim_time,
            max_catch_up_steps=int(p['max_catch_up_steps']), field_timeout_s=p['field_timeout_s'],
            setpoint_timeout_s=p['setpoint_timeout_s'], watchdog_s=float(p['sim_watchdog_timeout_s']),
            start_s=time.monotonic())
        self.cmd_pubs = [self.create_publisher(Float64, f'mr_arm/clutch/{c}/current_command',
                                               PUB_QOS) for c in CLUTCHES]
        self.state_pubs = [self.create_publisher(JointState, f'mr_arm/clutch/{c}/controller_state',
                                                 PUB_QOS) for c in CLUTCHES]
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        m = self.factory.ctrl.adaptive.m
        self.n_alpha = m + 1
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
    def _field_cb(self, k: int):
        def cb(raw: bytes):
            stamp, _, _, z = cdr.magnetic_field(raw)
            if self.rt.field(k, z, stamp, cdr.stamp_ns(raw), time.monotonic()) and self.sim_time:
                self._lockstep_tick()
        return cb

    def _js_cb(self, raw: bytes):
        stamp, names, _, vel, eff = cdr.joint_state(raw)
        if not self.rt.joint_state(names, vel, eff, stamp, cdr.stamp_ns(raw), time.monotonic()):
            self.get_logger().error(f'/joint_states without joint1/joint2/motor: {names}',
                                    throttle_duration_sec=5.0)
        elif self.sim_time:
            self._lockstep_tick()

    def _setpoint_cb(self, j: int):
        joint = ('joint1', 'joint2')[j]

        def cb(raw: bytes):
            value = cdr.float64(raw)
            if not self.rt.setpoint_in(j, value, time.monotonic()):
                self.get_logger().error(f'{joint}: refused non-finite torque setpoint {value}',
                                        throttle_duration_sec=1.0)
        return cb

    def _stamped_setpoint_cb(self, j: int):
        joint = ('joint1', 'joint2')[j]

        def cb(raw: bytes):
            _, names, _, _, eff = cdr.joint_state(raw)
            value = eff[names.index(joint)] if joint in names and len(eff) == len(names) else \
                (eff[0] if len(eff) == 1 else math.nan)
            if not self.rt.stamped_setpoint(j, cdr.stamp_ns(raw), value):
                self.get_logger().error(f'{joint}: refused stamped setpoint without a finite '
                                        f'effort for {joint}: {names} {eff}',
                                        throttle_duration_sec=1.0)
                return
            self._lockstep_tick()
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
        zero = cdr.float64_bytes(0.0)
        for pub in self.cmd_pubs:
            pub.publish(zero)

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
        for k, value in enumerate(current[0].tolist()):
            self.cmd_pubs[k].publish(cdr.float64_bytes(value))
        self._check_supervisor(stamp_ns)
        if self.rt.ticks % self.divider == 0:
            stamp = stamp_ns if self.sim_time else self.get_clock().now().nanoseconds
            for k, row in enumerate(self.rt.state_rows(current, self.n_alpha)):
                self.state_pubs[k].publish(self.state_tpl[k].fill(stamp, position=row))

    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        for k, (level, text, values) in enumerate(self.rt.diagnostics(time.monotonic())):
            values.update({'gain_set': self.p['gain_set'],
                           'calibration': self.p['calibration_file'] or 'none (datasheet curve)',
                           'state_publish_divider': self.divider,
                           'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER')})
            if self.rt.loop.supervisor is not None:
                values['supervisor_tripped_at_s'] = self.trip_stamp_s
            arr.status.append(status(f'torque_controller: loop {CLUTCHES[k]}', CLUTCHES[k],
                                     level, text, values))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(TorqueController, args)


if __name__ == '__main__':
    raise SystemExit(main())
