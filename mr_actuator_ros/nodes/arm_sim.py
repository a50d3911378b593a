"""arm_sim: the simulated 2-DOF MR-clutch arm as ROS 2 hardware (thin shell over model.ArmPlant).

Publishes, every step (1 kHz of simulated time):
  /mr_arm/clutch/<clutch>/field   sensor_msgs/MagneticField  Hall reading, T (z = gap axis)
  /joint_states                   sensor_msgs/JointState     joint1, joint2: position rad, velocity
                                                             rad/s, effort = load cell N*m;
                                                             motor: position, velocity (effort NaN)
  /mr_arm/ground_truth/effort     sensor_msgs/JointState     simulation ground truth (evaluation only):
                                                             true joint and clutch torques, N*m
  /clock                          rosgraph_msgs/Clock        simulated time (``timing: lockstep``)
  /diagnostics                    diagnostic_msgs/DiagnosticArray, 1 Hz (wall clock)
Subscribes:
  /mr_arm/clutch/<clutch>/current_command  std_msgs/Float64  coil current, A. Non-finite: refused and
      counted; outside the amplifier's range: clipped and counted.

``timing``: ``realtime`` steps on the wall clock (hardware-like; a clutch with no command for
``command_timeout_s`` gets 0 A). ``lockstep`` owns the simulated clock and waits for every
clutch's answer to each step before integrating it (timing/lockstep.py); a joint whose answers do
not come within ``lockstep_timeout_s`` (wall clock) steps on with all its clutches at 0 A, with
ERROR on /diagnostics until its commands return.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

from mr_actuator_ros import cdr
from mr_actuator_ros.model import CLUTCHES, ArmPlant, load_plant_params
from mr_actuator_ros.nodes.common import declare_parameters, run, status
from mr_actuator_ros.timing import CatchUp, CommandLatch, StepBarrier, burst_stamps_ns, step_stamp_ns

SENSOR_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# 1 s of samples at 1 kHz: a reliable reader that stalled gets them repaired (docs/measurements.md)
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
TRUTH_NAMES = ['joint1', 'joint2'] + [f'{c}_clutch' for c in CLUTCHES]
JOINT_OF_CLUTCH = [0, 0, 1]            # joint1_pos, joint1_neg -> joint 1; joint2 -> joint 2
TIMINGS = ('realtime', 'lockstep')


def _template(msg, offsets) -> cdr.Template:
    raw = serialize_message(msg)
    return cdr.Template(raw, offsets(raw))


class ArmSim(Node):
    def __init__(self):
        super().__init__('arm_sim')
        p = declare_parameters(self, 'arm_sim', resolve=self._plant_defaults,
                               apply=self._apply_parameters)
        arm = dataclasses.replace(self._arm, motor_speed_rad_s=p['motor_speed_rad_s'])
        self.dt_s = 1.0 / float(p['rate_hz'])
        self.dt_ns = round(self.dt_s * 1e9)
        if abs(self.dt_s - arm.dt_s) > 1e-12:
            arm = dataclasses.replace(arm, dt_s=self.dt_s)
        # compile the plant's kernels on a throwaway copy: a cold first step takes seconds
        warm = ArmPlant(arm, n=1, seed=int(p['seed']), mode=p['mode'])
        for _ in range(3):
            warm.step(np.full((1, len(CLUTCHES)), 1.0))
            warm.measure(), warm.truth()
        self.plant = ArmPlant(arm, n=1, seed=int(p['seed']), mode=p['mode'])
        self.limits_a = np.array([c.current_limit_a for c in arm.clutches])
        self.timeout_s = float(p['command_timeout_s'])
        self.publish_truth = bool(p['publish_ground_truth'])
        self.lockstep = p['timing'] == 'lockstep'

        n = len(CLUTCHES)
        self.command_a = np.zeros((1, n))
        self.last_command_s = [-math.inf] * n
        self.refused = [0] * n
        self.clipped = [0] * n
        self.timeouts = [0] * n
        self.timed_out = [True] * n

        self.field_pubs = [self.create_publisher(MagneticField, f'mr_arm/clutch/{c}/field',
                                                 PUB_QOS) for c in CLUTCHES]
        self.js_pub = self.create_publisher(JointState, 'joint_states', PUB_QOS)
        self.truth_pub = self.create_publisher(JointState, 'mr_arm/ground_truth/effort', PUB_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.cmd_subs = [self.create_subscription(Float64, f'mr_arm/clutch/{c}/current_command',
                                                  self._command_cb(k), SENSOR_QOS, raw=True)
                         for k, c in enumerate(CLUTCHES)]

        # every message is serialized once and then patched in place (cdr.Template): no Python
        # message object is built or converted per sample
        self.field_tpl = []
        sigma = self.plant.hall_noise_std_t()
        for k, c in enumerate(CLUTCHES):
            m = MagneticField()
            m.header.frame_id = f'{c}_hall'
            m.magnetic_field_covariance = [0.0] * 9
            m.magnetic_field_covariance[8] = float(sigma[k]) ** 2  # z: the sensed (gap) axis
            self.field_tpl.append(_template(m, cdr.magnetic_field_layout))
        self.js_tpl = _template(JointState(name=['joint1', 'joint2', 'motor'], position=[0.0] * 3,
                                           velocity=[0.0] * 3, effort=[0.0] * 3),
                                cdr.joint_state_layout)
        self.truth_tpl = _template(JointState(name=TRUTH_NAMES, effort=[0.0] * len(TRUTH_NAMES)),
                                   cdr.joint_state_layout)
        self.t0_wall = time.monotonic()
        self.last_stamp_ns = 0                 # the last sample's stamp, ns
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            # transient-local: a reader whose match completes after step k's /clock went out
            # (a loaded machine) still gets the newest clocks; volatile, it got none until the
            # next step, which never came while the controller waited for its setpoints
            self.clock_pub = self.create_publisher(ClockMsg, '/clock', QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.clock_tpl = _template(ClockMsg(), cdr.header_only_layout)
            self.barrier = StepBarrier(JOINT_OF_CLUTCH, float(p['lockstep_timeout_s']))
            self.rtf = float(p['real_time_factor'])
            self.end_step = round(float(p['end_time_s']) / self.dt_s) if p['end_time_s'] > 0 else None
            self.wait_subs = int(p['wait_for_subscribers'])
            self.wait_clock_subs = int(p['wait_for_clock_subscribers'])
            self.k = -1                        # the step whose samples are out (-1: not started)
            self.finished = False
            self.ready_since = None
            self.passive = CatchUp(self.dt_s, max_steps=10)   # stepping while no joint answers
            self._start_timer = self.create_timer(0.02, self._lockstep_start, clock=wall)
            self.create_timer(0.01, self._lockstep_watchdog, clock=wall)
        else:
            self.catch_up = CatchUp(self.dt_s, max_steps=int(p['max_catch_up_steps']),
                                    t0_s=self.t0_wall)
            self.latch = CommandLatch(n, self.dt_s, self.t0_wall)
            self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics, clock=wall)
        self.get_logger().info(f"arm_sim: mode={p['mode']} timing={p['timing']} "
                               f"rate={p['rate_hz']:g} Hz motor={arm.motor_speed_rad_s:g} rad/s "
                               f"seed={p['seed']}")

    def _plant_defaults(self, p: dict) -> dict:
        """The motor speed's default: the plant file's."""
        self._arm = load_plant_params(p['plant_config'] or None).arm
        return {'motor_speed_rad_s': float(self._arm.motor_speed_rad_s)}

    def _apply_parameters(self, changes: dict) -> None:
        """``ros2 param set`` of a run-time parameter (already checked): applied from the next
        step."""
        if 'command_timeout_s' in changes:
            self.timeout_s = changes['command_timeout_s']
        if 'motor_speed_rad_s' in changes:
            self.plant.set_motor_speed(changes['motor_speed_rad_s'])
        if 'publish_ground_truth' in changes:
            self.publish_truth = changes['publish_ground_truth']

    # ------------------------------------------------------------------ commands
    def _command_cb(self, k: int):
        limit = self.limits_a[k]
        clutch = CLUTCHES[k]

        def cb(raw: bytes):
            value = cdr.float64(raw)
            if not math.isfinite(value):
                self.refused[k] += 1
                self.get_logger().warn(f'{clutch}: refused non-finite current command {value}',
                                       throttle_duration_sec=1.0)
                if not self.lockstep:
                    return
                value = 0.0          # lockstep: the step is answered, with the safe current
            elif abs(value) > limit:
                self.clipped[k] += 1
                value = math.copysign(limit, value)
            now = time.monotonic()
            self.last_command_s[k] = now
            self.timed_out[k] = False
            if self.lockstep:
                if self.k >= 0 and not self.finished:
                    if self.barrier.receive(k, value) and self.barrier.ready():
                        self._advance()
            else:
                self.latch.receive(k, value, now)
        return cb

    # ------------------------------------------------------------------ lockstep
    def _lockstep_start(self):
        """Step 0 goes out once every sample topic has ``wait_for_subscribers`` subscribers,
        /clock ``wait_for_clock_subscribers`` and every command topic a publisher, steadily for
        0.3 s (both ends of each match settled). A torque_reference whose /clock reader matches
        late streams only its first lead_steps setpoints, and the controller stalls there."""
        ok = all(pub.get_subscription_count() >= self.wait_subs
                 for pub in self.field_pubs + [self.js_pub]) and \
            self.clock_pub.get_subscription_count() >= self.wait_clock_subs and \
            all(sub.get_publisher_count() >= 1 for sub in self.cmd_subs)
        now = time.monotonic()
        if not ok:
            self.ready_since = None
            return
        if self.ready_since is None:
            self.ready_since = now
            return
        if now - self.ready_since < 0.3:
            return
        self._start_timer.cancel()
        self.wall_start = now
        self.get_logger().info('arm_sim: lockstep started (t = 0)')
        self.k = 0
        self._publish_step()

    def _publish_step(self):
        stamp_ns = step_stamp_ns(self.k, self.dt_ns)
        self._publish(stamp_ns)
        self.clock_pub.publish(self.clock_tpl.fill(stamp_ns))
        for j in self.barrier.begin(self.k, time.monotonic()):
            self.get_logger().info(f'joint{j + 1}: commands are back, lockstep re-armed')

    def _advance(self):
        """Apply the answers to step k over [t_k, t_k+1), integrate, publish step k+1."""
        self.command_a[0, :] = self.barrier.commands()
        self.plant.step(self.command_a)
        self.k += 1
        if self.end_step is not None and self.k >= self.end_step:
            self.finished = True
            self.get_logger().info(f'arm_sim: end_time_s reached at step {self.k}: '
                                   'simulation stopped')
            return
        if self.rtf > 0:
            ahead = self.wall_start + self.k * self.dt_s / self.rtf - time.monotonic()
            if ahead > 0:
                time.sleep(ahead)
        self._publish_step()

    def _lockstep_watchdog(self):
        if self.k < 0 or self.finished:
            return
        now = time.monotonic()
        late = now - getattr(self, '_watchdog_s', now)
        self._watchdog_s = now
        if late > 0.5:
            # this process itself did not run (stalled, descheduled): the commands that came
            # meanwhile are still queued, so judge at the next check, after them
            return
        for j in self.barrier.check_timeout(now):
            self.get_logger().error(f'joint{j + 1}: no current command for '
                                    f'{self.barrier.timeout_s:g} s (lockstep_timeout_s): its '
                                    'clutches at 0 A, the simulation steps on')
        if self.barrier.ready():
            if all(self.barrier.faulted):
                # nobody answers: step on at the wall clock's pace, a passive arm
                for _ in range(self.passive.due(time.monotonic())):
                    if self.finished:
                        break
                    self._advance()
            else:
                self._advance()
        else:
            self.passive.t0_s, self.passive.done = None, 0

    # ------------------------------------------------------------------ realtime
    def _tick(self):
        now = time.monotonic()
        for k in range(len(CLUTCHES)):
            if not self.timed_out[k] and now - self.last_command_s[k] > self.timeout_s:
                self.timed_out[k] = True
                self.timeouts[k] += 1
                self.get_logger().warn(f'{CLUTCHES[k]}: no current command for '
                                       f'{self.timeout_s:g} s, coil current set to 0 A')
        self.latch.latch(now, self.command_a[0])
        # joint-level fail-safe: a clutch without commands takes every clutch of its joint to
        # 0 A (one antagonist alone would swing the joint by its partner's whole torque)
        off = {JOINT_OF_CLUTCH[k] for k in range(len(CLUTCHES)) if self.timed_out[k]}
        for k in range(len(CLUTCHES)):
            if JOINT_OF_CLUTCH[k] in off:
                self.command_a[0, k] = 0.0
        # every due step is one sample, stamped with its own time: a late callback delivers a burst
        due = self.catch_up.due(now)
        for stamp_ns in burst_stamps_ns(time.time_ns(), due, self.dt_ns, self.last_stamp_ns):
            self.plant.step(self.command_a)
            self.last_stamp_ns = stamp_ns
            self._publish(stamp_ns)

    # ------------------------------------------------------------------ publishing
    def _publish(self, stamp_ns: int):
        m = self.plant.measure()
        z = m.field_t[0].tolist()
        for k, pub in enumerate(self.field_pubs):
            pub.publish(self.field_tpl[k].fill(stamp_ns, z=z[k]))
        q, qd = m.joint_pos_rad[0].tolist(), m.joint_vel_rad_s[0].tolist()
        lc = m.load_cell_nm[0].tolist()
        self.js_pub.publish(self.js_tpl.fill(
            stamp_ns, position=(q[0], q[1], float(m.motor_pos_rad[0])),
            velocity=(qd[0], qd[1], float(m.motor_vel_rad_s[0])), effort=(lc[0], lc[1], math.nan)))
        if self.publish_truth:
            t = self.plant.truth()
            self.truth_pub.publish(self.truth_tpl.fill(
                stamp_ns, effort=t.joint_torque_nm[0].tolist() + t.clutch_torque_nm[0].tolist()))

    # ------------------------------------------------------------------ diagnostics
    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        wall = max(time.monotonic() - self.t0_wall, 1e-9)
        values = {'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER'),
                  # the run-time parameters as the running plant has them
                  'motor_speed_rad_s': self.plant.motor_speed_rad_s,
                  'command_timeout_s': self.timeout_s,
                  'publish_ground_truth': self.publish_truth}
        if self.lockstep:
            b = self.barrier
            steps = max(self.k, 0)
            started = getattr(self, 'wall_start', None)
            values.update({'timing': 'lockstep', 'steps': steps, 'sim_time_s': steps * self.dt_s,
                           'real_time_factor': (steps * self.dt_s / max(time.monotonic() - started, 1e-9)
                                                if started is not None else 0.0),
                           'lockstep_faults': b.faults, 'lockstep_fault_steps': b.fault_steps,
                           'commands_ignored': b.ignored, 'extra_commands': b.extra,
                           'finished': self.finished})
            if b.any_faulted:
                level = DiagnosticStatus.ERROR
                text = 'lockstep timeout: ' + ', '.join(
                    f'joint{j + 1}' for j, f in enumerate(b.faulted) if f) + ' at 0 A'
            elif self.k < 0:
                level, text = DiagnosticStatus.OK, 'waiting for subscribers and the controller'
            else:
                level, text = DiagnosticStatus.OK, 'finished' if self.finished else 'OK'
        else:
            c = self.catch_up
            # WARN while overruns happen: over the last report's window, not once and forever
            recent = c.overruns - getattr(self, '_overruns_reported', 0)
            self._overruns_reported = c.overruns
            values.update({'timing': 'realtime', 'steps': c.done, 'real_time_factor': c.done * self.dt_s / wall,
                           'overruns': c.overruns, 'overruns_last_window': recent})
            level = DiagnosticStatus.WARN if recent else DiagnosticStatus.OK
            text = f'{recent} overruns in the last second' if recent else 'OK'
        arr.status.append(status('arm_sim: plant', 'arm_sim', level, text, values))
        for k, c in enumerate(CLUTCHES):
            timed_out = (self.barrier.faulted[JOINT_OF_CLUTCH[k]] if self.lockstep
                         else self.timed_out[k])
            lvl = DiagnosticStatus.WARN if (timed_out or self.refused[k]) else DiagnosticStatus.OK
            msg = 'command timeout: coil at 0 A' if timed_out else 'OK'
            arr.status.append(status(f'arm_sim: clutch {c}', c, lvl, msg,
                                     {'command_a': float(self.command_a[0, k]),
                                      'refused_non_finite': self.refused[k],
                                      'clipped': self.clipped[k], 'timeouts': self.timeouts[k]}))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(ArmSim, args)


if __name__ == '__main__':
    raise SystemExit(main())
