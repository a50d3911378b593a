"""arm_sim: the simulated 2-DOF MR-clutch arm as ROS 2 hardware (thin shell over model.ArmPlant).

Publishes at ``rate_hz`` (1 kHz):
  /mr_arm/clutch/<clutch>/field   sensor_msgs/MagneticField  Hall reading, T (z = gap axis)
  /joint_states                   sensor_msgs/JointState     joint1, joint2: position rad, velocity
                                                             rad/s, effort = load cell N*m;
                                                             motor: position, velocity (effort NaN)
  /mr_arm/ground_truth/effort     sensor_msgs/JointState     simulation ground truth (evaluation only):
                                                             true joint and clutch torques, N*m
  /diagnostics                    diagnostic_msgs/DiagnosticArray, 1 Hz
Subscribes:
  /mr_arm/clutch/<clutch>/current_command  std_msgs/Float64  coil current, A. Non-finite: refused and
      counted; outside the amplifier's range: clipped and counted; none for ``command_timeout_s``:
      that coil goes to 0 A (as a hardware interface's command timeout would).
"""
from __future__ import annotations

import dataclasses
import math
import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64
from builtin_interfaces.msg import Time as TimeMsg

from mr_actuator_ros import cdr
from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.model import CLUTCHES, ArmPlant, load_plant_params
from mr_actuator_ros.nodes.common import declare_from_yaml, run, status

SENSOR_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# Publishers keep 1 s of samples at 1 kHz: a reliable reader that missed samples (a recorder
# whose receivers stalled, its transport buffer overflowing) gets them repaired from this
# history. Measured with test_record_sigint_counts_and_decoding (3000 samples per topic, a
# second participant joining mid-run): depth 10 lost 230 for good; 100 lost ~145 per topic in
# 1 run of 3 (a ~0.25 s stall of reception when the participant joins, with the receivers at
# SCHED_FIFO too); 500 lost 32 in 1 of 7; 1000 lost none in 6.
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
TRUTH_NAMES = ['joint1', 'joint2'] + [f'{c}_clutch' for c in CLUTCHES]


class ArmSim(Node):
    def __init__(self):
        super().__init__('arm_sim')
        p = declare_from_yaml(self, 'arm_sim.yaml')
        if p['mode'] not in ('blocked', 'free'):
            raise ConfigError(f"arm_sim: parameter mode: must be 'blocked' or 'free', got {p['mode']!r}")
        if not p['rate_hz'] > 0 or not p['command_timeout_s'] > 0:
            raise ConfigError('arm_sim: rate_hz and command_timeout_s must be > 0')
        params = load_plant_params(p['plant_config'] or None)
        arm = params.arm
        if p['motor_speed_rad_s'] != 0.0:
            arm = dataclasses.replace(arm, motor_speed_rad_s=float(p['motor_speed_rad_s']))
        self.dt_s = 1.0 / float(p['rate_hz'])
        if abs(self.dt_s - arm.dt_s) > 1e-12:
            arm = dataclasses.replace(arm, dt_s=self.dt_s)
        self.plant = ArmPlant(arm, n=1, seed=int(p['seed']), mode=p['mode'])
        self.limits_a = np.array([c.current_limit_a for c in arm.clutches])
        self.timeout_s = float(p['command_timeout_s'])
        self.max_catch_up = max(1, int(p['max_catch_up_steps']))
        self.publish_truth = bool(p['publish_ground_truth'])

        n = len(CLUTCHES)
        self.command_a = np.zeros((1, n))
        self.last_command_s = [-math.inf] * n
        self.refused = [0] * n
        self.clipped = [0] * n
        self.timeouts = [0] * n
        self.timed_out = [True] * n
        self.overruns = 0
        self.steps = 0
        self.pending = [deque(maxlen=8) for _ in CLUTCHES]   # (receive time s, command A)
        self.phase_c, self.phase_s = 1.0, 0.0

        self.field_pubs = [self.create_publisher(MagneticField, f'/mr_arm/clutch/{c}/field',
                                                 PUB_QOS) for c in CLUTCHES]
        self.js_pub = self.create_publisher(JointState, '/joint_states', PUB_QOS)
        self.truth_pub = self.create_publisher(JointState, '/mr_arm/ground_truth/effort', PUB_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        for k, c in enumerate(CLUTCHES):
            self.create_subscription(Float64, f'/mr_arm/clutch/{c}/current_command',
                                     self._command_cb(k), SENSOR_QOS, raw=True)

        self.field_msgs = []
        sigma = self.plant.hall_noise_std_t()
        for k, c in enumerate(CLUTCHES):
            m = MagneticField()
            m.header.frame_id = f'{c}_hall'
            m.magnetic_field_covariance = [0.0] * 9
            m.magnetic_field_covariance[8] = float(sigma[k]) ** 2  # z: the sensed (gap) axis
            self.field_msgs.append(m)
        self.js = JointState(name=['joint1', 'joint2', 'motor'])
        self.truth = JointState(name=TRUTH_NAMES)

        self.stamp = TimeMsg()
        self.t0_wall = time.monotonic()
        self.last_stamp_ns = 0                 # the last sample's stamp, ns (system clock)
        self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics)
        self.get_logger().info(f"arm_sim: mode={p['mode']} rate={p['rate_hz']:g} Hz "
                               f'motor={arm.motor_speed_rad_s:g} rad/s seed={p["seed"]}')

    def _command_cb(self, k: int):
        limit = self.limits_a[k]
        clutch = CLUTCHES[k]

        def cb(raw: bytes):
            value = cdr.float64(raw)
            if not math.isfinite(value):
                self.refused[k] += 1
                self.get_logger().warn(f'{clutch}: refused non-finite current command {value}',
                                       throttle_duration_sec=1.0)
                return
            if abs(value) > limit:
                self.clipped[k] += 1
                value = math.copysign(limit, value)
            now = time.monotonic()
            self.pending[k].append((now, value))
            self.last_command_s[k] = now
            self.timed_out[k] = False
            # arrival phase within the step period, averaged on the unit circle
            ph = 2.0 * math.pi * ((now - self.t0_wall) % self.dt_s) / self.dt_s
            self.phase_c += 0.01 * (math.cos(ph) - self.phase_c)
            self.phase_s += 0.01 * (math.sin(ph) - self.phase_s)
        return cb

    def _latch_commands(self, now: float):
        """Take, per clutch, the newest command that arrived before the latch point: half a
        period away from where commands usually arrive. Commands of a free-running controller
        then act from a consistent step (no random 0/1-sample slips, which would inject
        torque noise into the 88 Hz load-cell mode); where the answers arrive in the period
        decides whether that is the same step or the next, for the whole run."""
        arrival = math.atan2(self.phase_s, self.phase_c) / (2.0 * math.pi) * self.dt_s
        latch_phase = (arrival + 0.5 * self.dt_s) % self.dt_s
        now_phase = (now - self.t0_wall) % self.dt_s
        latch = now - ((now_phase - latch_phase) % self.dt_s)
        for k, q in enumerate(self.pending):
            while q and q[0][0] <= latch:
                self.command_a[0, k] = q.popleft()[1]

    def _tick(self):
        now = time.monotonic()
        for k in range(len(CLUTCHES)):
            if not self.timed_out[k] and now - self.last_command_s[k] > self.timeout_s:
                self.timed_out[k] = True
                self.timeouts[k] += 1
                self.get_logger().warn(f'{CLUTCHES[k]}: no current command for '
                                       f'{self.timeout_s:g} s, coil current set to 0 A')
        self._latch_commands(now)
        for k in range(len(CLUTCHES)):
            if self.timed_out[k]:
                self.command_a[0, k] = 0.0
        # Stay on wall-clock time: take the steps that are due (the arm does not wait for us).
        due = int((now - self.t0_wall) / self.dt_s) - self.steps
        if due > self.max_catch_up:
            self.overruns += 1
            self.steps += due - self.max_catch_up
            due = self.max_catch_up
        # Every step is one sample of the sensors, published with the step's own time: a late
        # callback delivers the samples it owes as a burst, as a late driver would, and the
        # streams (and bags) keep their 1 kHz content.
        due = max(1, due)
        now_ns = time.time_ns()
        dt_ns = round(self.dt_s * 1e9)
        for i in range(due):
            self.plant.step(self.command_a)
            self.steps += 1
            # the sample's time on the system clock: the steps of a burst spread back over the
            # periods they stand for, never before the previous sample (strictly increasing)
            stamp_ns = max(now_ns - (due - 1 - i) * dt_ns, self.last_stamp_ns + 1000)
            self.last_stamp_ns = stamp_ns
            self._publish(stamp_ns)

    def _publish(self, stamp_ns: int):
        stamp = self.stamp
        stamp.sec, stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        m = self.plant.measure()
        for k, pub in enumerate(self.field_pubs):
            msg = self.field_msgs[k]
            msg.header.stamp = stamp
            msg.magnetic_field.z = float(m.field_t[0, k])
            pub.publish(msg)
        js = self.js
        js.header.stamp = stamp
        js.position = [float(m.joint_pos_rad[0, 0]), float(m.joint_pos_rad[0, 1]),
                       float(m.motor_pos_rad[0])]
        js.velocity = [float(m.joint_vel_rad_s[0, 0]), float(m.joint_vel_rad_s[0, 1]),
                       float(m.motor_vel_rad_s[0])]
        js.effort = [float(m.load_cell_nm[0, 0]), float(m.load_cell_nm[0, 1]), math.nan]
        self.js_pub.publish(js)
        if self.publish_truth:
            t = self.plant.truth()
            self.truth.header.stamp = stamp
            self.truth.effort = [float(t.joint_torque_nm[0, 0]), float(t.joint_torque_nm[0, 1])] + \
                [float(x) for x in t.clutch_torque_nm[0]]
            self.truth_pub.publish(self.truth)

    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        sim_rt = self.steps * self.dt_s / max(time.monotonic() - self.t0_wall, 1e-9)
        level = DiagnosticStatus.WARN if self.overruns else DiagnosticStatus.OK
        arr.status.append(status('arm_sim: plant', 'arm_sim', level,
                                 'overruns' if self.overruns else 'OK',
                                 {'steps': self.steps, 'real_time_factor': sim_rt,
                                  'overruns': self.overruns,
                                  'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER')}))
        for k, c in enumerate(CLUTCHES):
            lvl = DiagnosticStatus.WARN if (self.timed_out[k] or self.refused[k]) else DiagnosticStatus.OK
            msg = 'command timeout: coil at 0 A' if self.timed_out[k] else 'OK'
            arr.status.append(status(f'arm_sim: clutch {c}', c, lvl, msg,
                                     {'command_a': float(self.command_a[0, k]),
                                      'refused_non_finite': self.refused[k],
                                      'clipped': self.clipped[k], 'timeouts': self.timeouts[k]}))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(ArmSim, args)


if __name__ == '__main__':
    raise SystemExit(main())
