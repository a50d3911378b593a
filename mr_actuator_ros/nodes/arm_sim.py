"""arm_sim: the simulated 2-DOF MR-clutch arm as ROS 2 hardware (thin shell over model.ArmPlant).

Publishes (interface.py has the layouts):
  mr_arm/sensors              sensor_msgs/JointState  every step: the controller's inputs in one
                                                      named array (positions rad, velocities rad/s,
                                                      load cells N*m, Hall fields T)
  /joint_states               sensor_msgs/JointState  every joint_states_divider steps: joint1,
                                                      joint2 (effort = load cell N*m), motor
                                                      (publish_joint_states)
  <robot_state_topic>         sensor_msgs/JointState  every step, if set: joint1, joint2
                                                      (rad, rad/s, load cell N*m), for a
                                                      topic-based ros2_control system
  mr_arm/ground_truth/effort  sensor_msgs/JointState  every step, simulation ground truth
                                                      (evaluation only): joint and clutch torques
  /clock                      rosgraph_msgs/Clock     lockstep: every clock_divider steps
  robot_description           std_msgs/String         once, latched (transient local): the URDF
                                                      of the arm simulated (model/urdf.py)
  /diagnostics                diagnostic_msgs/DiagnosticArray, 1 Hz (wall clock)
Subscribes:
  mr_arm/current_command      sensor_msgs/JointState  name = clutches, effort = coil current, A
  mr_arm/clutch/<c>/current_command  std_msgs/Float64 one clutch's current, A (by hand)
  mr_arm/torque_setpoint      sensor_msgs/JointState  lockstep with wait_for_setpoint_streams,
                                                      until step 0: which streams have begun
  Non-finite: refused and counted; outside the amplifier's range: clipped and counted; a
  payload that does not parse or names no clutch: refused and counted per topic.

``timing``: ``realtime`` steps on the wall clock (hardware-like; a clutch with no command for
``command_timeout_s`` gets 0 A). ``lockstep`` owns the simulated clock and waits for every
clutch's answer to each step before integrating it (runtime/simulator.py); a joint whose answers do
not come within ``lockstep_timeout_s`` (wall clock) steps on with all its clutches at 0 A, with
ERROR on /diagnostics until its commands return.
"""
from __future__ import annotations

import dataclasses
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

from mr_actuator_ros import cdr, interface
from mr_actuator_ros.model import CLUTCHES, load_plant_params
from mr_actuator_ros.model.urdf import arm_urdf
from mr_actuator_ros.nodes.common import RawInputs, StepLink, declare_parameters, run, status
from mr_actuator_ros.runtime.simulator import sim_runtime

SENSOR_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# 1 s of samples at 1 kHz: a reliable reader that stalled gets them repaired (docs/measurements.md)
PUB_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
TRUTH_NAMES = ['joint1', 'joint2'] + [f'{c}_clutch' for c in CLUTCHES]


def _template(msg, offsets) -> cdr.Template:
    raw = serialize_message(msg)
    return cdr.Template(raw, offsets(raw))


def _plant_defaults(given) -> dict:
    """The motor speed's default: the plant file's."""
    return {'motor_speed_rad_s': float(
        load_plant_params(given['plant_config'] or None).arm.motor_speed_rad_s)}


class ArmSim(Node):
    def __init__(self, link: StepLink | None = None, **node_options):
        """``node_options``: rclpy Node keywords (arm_composed sets its clock). ``link``
        (arm_composed): the step's samples go to the controller, and its commands come back, by
        a call (nodes.common.StepLink) rather than a subscription."""
        super().__init__('arm_sim', **node_options)
        p = declare_parameters(self, 'arm_sim', defaults=_plant_defaults,
                               validate=self._check_parameters, apply=self._apply_parameters)
        arm = dataclasses.replace(load_plant_params(p['plant_config'] or None).arm,
                                  motor_speed_rad_s=p['motor_speed_rad_s'])
        self.dt_s = 1.0 / float(p['rate_hz'])
        if abs(self.dt_s - arm.dt_s) > 1e-12:
            arm = dataclasses.replace(arm, dt_s=self.dt_s)
        self.lockstep = p['timing'] == 'lockstep'
        self.link = link
        self.publish_truth = bool(p['publish_ground_truth'])
        self.rt = sim_runtime(
            arm, timing=p['timing'], seed=int(p['seed']), mode=p['mode'],
            command_timeout_s=float(p['command_timeout_s']),
            max_catch_up_steps=int(p['max_catch_up_steps']),
            lockstep_timeout_s=float(p['lockstep_timeout_s']),
            real_time_factor=float(p['real_time_factor']), end_time_s=float(p['end_time_s']))
        self.plant = self.rt.plant

        self.sensors_pub = self.create_publisher(JointState, interface.SENSORS, PUB_QOS)
        self.js_pub = (self.create_publisher(JointState, interface.JOINT_STATES, PUB_QOS)
                       if p['publish_joint_states'] else None)
        self.truth_pub = self.create_publisher(JointState, interface.GROUND_TRUTH, PUB_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        if p['publish_robot_description']:
            # as robot_state_publisher: one message, kept for viewers that join late
            self.description_pub = self.create_publisher(String, 'robot_description', QoSProfile(
                depth=1, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.description_pub.publish(String(data=arm_urdf(arm)))
        self.js_divider = int(p['joint_states_divider'])
        # a topic-based ros2_control system's joint states, every step (reliable: readers with
        # SensorDataQoS or the default QoS both match)
        self.robot_state_pub = (self.create_publisher(
            JointState, self._robot_state_topic(p), PUB_QOS) if p['robot_state_topic'] else None)
        self.failed_hall = self._failed(p['failed_hall_sensors'])
        self.clock_divider = int(p['clock_divider'])
        self.inputs = RawInputs(self)
        self.cmd_reader = cdr.NamedReader()
        if self.link is not None:
            self.link.node = self
            self.link.to_simulator_cb = self.inputs.guard(interface.CURRENT_COMMAND,
                                                          self._commands_cb)
            self.cmd_subs = []
        else:
            self.cmd_subs = [self.inputs.subscribe(JointState, interface.CURRENT_COMMAND,
                                                   self._commands_cb, SENSOR_QOS)]
        self.cmd_subs += [self.inputs.subscribe(Float64, interface.clutch_command_topic(c),
                                                self._command_cb(k), SENSOR_QOS)
                          for k, c in enumerate(CLUTCHES)]
        self.clutch_index = {c: k for k, c in enumerate(CLUTCHES)}

        # every message is serialized once and then patched in place (cdr.Template): no Python
        # message object is built or converted per sample
        self.sensors_tpl = _template(JointState(name=list(interface.SENSOR_NAMES),
                                                position=[0.0] * len(interface.SENSOR_NAMES)),
                                     cdr.joint_state_layout)
        self.js_tpl = _template(JointState(name=list(interface.JOINT_STATE_NAMES),
                                           position=[0.0] * 3, velocity=[0.0] * 3,
                                           effort=[0.0] * 3), cdr.joint_state_layout)
        self.robot_state_tpl = _template(
            JointState(name=list(interface.JOINTS), position=[0.0] * 2, velocity=[0.0] * 2,
                       effort=[0.0] * 2), cdr.joint_state_layout)
        self.truth_tpl = _template(JointState(name=TRUTH_NAMES, effort=[0.0] * len(TRUTH_NAMES)),
                                   cdr.joint_state_layout)
        self.steps_published = 0
        self.rt.start_clock(time.monotonic())
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            # transient-local: a reader whose match completes after step k's /clock went out
            # (a loaded machine) still gets the newest clocks
            self.clock_pub = self.create_publisher(ClockMsg, '/clock', QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.clock_tpl = _template(ClockMsg(), cdr.header_only_layout)
            self.wait_subs = int(p['wait_for_subscribers'])
            self.wait_recorders = int(p['wait_for_recorders'])
            self.wait_clock_subs = int(p['wait_for_clock_subscribers'])
            self.ready_since = None
            # the setpoint streams that must have begun before step 0 (read until it goes out)
            self.wait_streams = int(p['wait_for_setpoint_streams'])
            self.streams_begun, self.setpoint_reader = set(), cdr.NamedReader()
            self._setpoint_sub = None if not self.wait_streams else self.inputs.subscribe(
                JointState, interface.TORQUE_SETPOINT, self._setpoint_seen, QoSProfile(
                    depth=10, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.setpoint_topic = self.resolve_topic_name(interface.TORQUE_SETPOINT)
            self._start_timer = self.create_timer(0.02, self._lockstep_start, clock=wall)
            self.create_timer(0.01, self._lockstep_watchdog, clock=wall)
        else:
            self.create_timer(self.dt_s, self._tick)
        self.create_timer(1.0, self._diagnostics, clock=wall)
        self.get_logger().info(f"arm_sim: mode={p['mode']} timing={p['timing']} "
                               f"rate={p['rate_hz']:g} Hz motor={arm.motor_speed_rad_s:g} rad/s "
                               f"seed={p['seed']}")

    def _robot_state_topic(self, p) -> str:
        """robot_state_topic, resolved; ValueError if not a topic name or /joint_states itself
        while arm_sim publishes that."""
        try:
            topic = self.resolve_topic_name(p['robot_state_topic'])
        except Exception as exc:           # rclpy's name validation errors
            raise ValueError(f"robot_state_topic: {p['robot_state_topic']!r} is not a topic "
                             f'name ({exc})') from None
        if p['publish_joint_states'] and topic == self.resolve_topic_name(interface.JOINT_STATES):
            raise ValueError(f'robot_state_topic: {topic} is the /joint_states arm_sim publishes '
                             '(set publish_joint_states: false, or another topic)')
        return topic

    def _check_parameters(self, p, changes: dict) -> None:
        if 'failed_hall_sensors' in changes:
            self._failed(changes['failed_hall_sensors'])

    def _apply_parameters(self, p, changes: dict) -> None:
        """``ros2 param set`` of a run-time parameter (already checked): applied from the next
        step."""
        if 'command_timeout_s' in changes:
            self.rt.timeout_s = changes['command_timeout_s']
        if 'motor_speed_rad_s' in changes:
            self.plant.set_motor_speed(changes['motor_speed_rad_s'])
        if 'publish_ground_truth' in changes:
            self.publish_truth = changes['publish_ground_truth']
        if 'joint_states_divider' in changes:
            self.js_divider = changes['joint_states_divider']
        if 'failed_hall_sensors' in changes:
            self.failed_hall = self._failed(changes['failed_hall_sensors'])

    @staticmethod
    def _failed(names) -> tuple:
        """failed_hall_sensors as clutch indices; ValueError naming an unknown clutch."""
        bad = [n for n in names if n not in CLUTCHES]
        if bad:
            raise ValueError(f'failed_hall_sensors: {bad} not among {list(CLUTCHES)}')
        return tuple(CLUTCHES.index(n) for n in names)

    # ------------------------------------------------------------------ commands
    def _command_cb(self, k: int):
        """A Float64 current command of one clutch (by hand)."""
        def cb(raw: bytes):
            if self._command(k, cdr.float64(raw)):
                self._advance()
        return cb

    def _commands_cb(self, raw: bytes):
        """The controller's combined command: every clutch it names, then at most one step.
        In lockstep a stamp other than the awaited step's (a late answer, or a command by hand:
        use the Float64 topics) is not applied, and counted."""
        stamp, index, effort = self.cmd_reader.named_efforts(raw, CLUTCHES)
        if self.lockstep and not self.rt.awaits(stamp):
            self.rt.stale_commands += 1
            return
        ci = self.clutch_index
        refused, ready = self.rt.commands([(ci[name], effort[i]) for name, i in index.items()],
                                          time.monotonic())
        for k, value in refused:
            self._refused(k, value)
        if ready:
            self._advance()

    def _command(self, k: int, value: float) -> bool:
        note, ready = self.rt.command(k, value, time.monotonic())
        if note == 'refused':
            self._refused(k, value)
        return ready

    def _refused(self, k: int, value: float) -> None:
        self.get_logger().warn(f'{CLUTCHES[k]}: refused non-finite current command {value}',
                               throttle_duration_sec=1.0)

    # ------------------------------------------------------------------ lockstep
    def _setpoint_seen(self, raw: bytes):
        """Before step 0: which joints' stamped setpoint streams have begun."""
        _, index, _ = self.setpoint_reader.named_efforts(raw, interface.JOINTS)
        self.streams_begun.update(index)

    def _setpoint_laws(self) -> int:
        """Setpoint publishers that read the samples (an impedance torque_reference answers
        each one, from step 0): their stream begins with step 0's sample, which they must
        not miss."""
        def nodes(infos):
            return {(i.node_namespace, i.node_name) for i in infos}
        return len(nodes(self.get_publishers_info_by_topic(self.setpoint_topic))
                   & nodes(self.get_subscriptions_info_by_topic(self.sensors_pub.topic_name)))

    def _lockstep_start(self):
        """Step 0 goes out once mr_arm/sensors has ``wait_for_subscribers`` subscribers (and
        /joint_states and the ground truth ``wait_for_recorders``),
        /clock ``wait_for_clock_subscribers``, ``wait_for_setpoint_streams`` joints' setpoint
        streams have begun (a setpoint law that reads the samples counts as one begun, and as one
        more subscriber they need) and a command topic has a publisher, steadily for 0.3 s (both
        ends of each match settled). A torque_reference whose /clock reader matches late streams
        only its first lead_steps setpoints, and the controller stalls there; one that begins
        after step 0 leaves the steps before it without their setpoints."""
        laws = self._setpoint_laws() if self.wait_streams else 0
        linked = int(self.link is not None)     # the linked controller: a reader, a commander
        # a law must not miss sample 0: with laws, every reader the graph shows is matched
        readers = (len(self.get_subscriptions_info_by_topic(self.sensors_pub.topic_name))
                   if laws else 0)
        recorded = [pub for pub in (self.js_pub, self.truth_pub if self.publish_truth else None)
                    if pub is not None]
        ok = self.sensors_pub.get_subscription_count() + linked >= \
            max(self.wait_subs + laws, readers + linked) and \
            all(pub.get_subscription_count() >= self.wait_recorders for pub in recorded) and \
            self.clock_pub.get_subscription_count() >= self.wait_clock_subs and \
            len(self.streams_begun) + laws >= self.wait_streams and \
            (linked or any(sub.get_publisher_count() >= 1 for sub in self.cmd_subs))
        now = time.monotonic()
        if not ok:
            self.ready_since = None
        elif self.ready_since is None:
            self.ready_since = now
        elif now - self.ready_since >= 0.3:
            self._start_timer.cancel()
            if self._setpoint_sub is not None:       # the step's loop does not pay for it
                self.destroy_subscription(self._setpoint_sub)
                self._setpoint_sub = None
            began = f", setpoint streams of {', '.join(sorted(self.streams_begun))} begun" \
                if self.wait_streams else ''
            self.get_logger().info(f'arm_sim: lockstep started (t = 0){began}')
            self._publish_step()

    def _publish_step(self):
        stamp_ns, rearmed = self.rt.begin_step(time.monotonic())
        sensors = self._publish(stamp_ns)
        k = self.rt.k
        if k % self.clock_divider == 0 or k + 1 == self.rt.end_step:
            self.clock_pub.publish(self.clock_tpl.fill(stamp_ns))
        for j in rearmed:
            self.get_logger().info(f'joint{j + 1}: commands are back, lockstep re-armed')
        if self.link is not None:
            self.link.to_controller(sensors)

    def _advance(self):
        """Apply the answers to step k, integrate, publish step k+1 (paced by real_time_factor)."""
        if not self.rt.advance():
            self.get_logger().info(f'arm_sim: end_time_s reached at step {self.rt.k}: '
                                   'simulation stopped')
            return
        pace = self.rt.pace_s(time.monotonic())
        if pace > 0:
            time.sleep(pace)
        self._publish_step()

    def _lockstep_watchdog(self):
        faulted, steps = self.rt.check_lockstep(time.monotonic())
        for j in faulted:
            self.get_logger().error(f'joint{j + 1}: no current command for '
                                    f'{self.rt.barrier.timeout_s:g} s (lockstep_timeout_s): its '
                                    'clutches at 0 A, the simulation steps on')
        for _ in range(steps):
            if self.rt.finished:
                break
            self._advance()

    # ------------------------------------------------------------------ realtime
    def _tick(self):
        now = time.monotonic()
        for k in self.rt.check_timeouts(now):
            self.get_logger().warn(f'{CLUTCHES[k]}: no current command for '
                                   f'{self.rt.timeout_s:g} s, coil current set to 0 A')
        link = self.link
        for stamp_ns in self.rt.realtime_steps(now, time.time_ns()):
            sensors = self._publish(stamp_ns)
            if link is not None:
                link.to_controller(sensors)

    # ------------------------------------------------------------------ publishing
    def _publish(self, stamp_ns: int) -> bytes:
        """The step's messages; returns mr_arm/sensors' bytes."""
        q, qd, qm, qdm, lc, z = self.plant.reading()
        for k in self.failed_hall:
            z[k] = math.nan
        sensors = self.sensors_tpl.fill(
            stamp_ns, position=(q[0], q[1], qm, qd[0], qd[1], qdm, lc[0], lc[1], *z))
        self.sensors_pub.publish(sensors)
        if self.js_pub is not None and self.steps_published % self.js_divider == 0:
            self.js_pub.publish(self.js_tpl.fill(
                stamp_ns, position=(q[0], q[1], qm), velocity=(qd[0], qd[1], qdm),
                effort=(lc[0], lc[1], math.nan)))
        if self.robot_state_pub is not None:
            self.robot_state_pub.publish(self.robot_state_tpl.fill(
                stamp_ns, position=(q[0], q[1]), velocity=(qd[0], qd[1]), effort=(lc[0], lc[1])))
        self.steps_published += 1
        if self.publish_truth:
            self.truth_pub.publish(self.truth_tpl.fill(stamp_ns,
                                                       effort=self.plant.true_torques()))
        return sensors

    # ------------------------------------------------------------------ diagnostics
    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        (level, text, values), clutches = self.rt.diagnostics(time.monotonic())
        values.update({'scheduling': getattr(self, 'scheduling', 'SCHED_OTHER'),
                       'composition': getattr(self, 'composition', 'separate'),
                       'publish_ground_truth': self.publish_truth,
                       'joint_states_divider': self.js_divider, **self.inputs.values()})
        if self.lockstep:
            values['stale_commands'] = self.rt.stale_commands
        arr.status.append(status('arm_sim: plant', 'arm_sim', level, text, values))
        sigma = self.plant.hall_noise_std_t()
        for k, (lvl, msg, vals) in enumerate(clutches):
            vals['hall_noise_variance_t2'] = float(sigma[k]) ** 2
            arr.status.append(status(f'arm_sim: clutch {CLUTCHES[k]}', CLUTCHES[k],
                                     lvl, msg, vals))
        self.diag_pub.publish(arr)


def main(args=None) -> int:
    return run(ArmSim, args)


if __name__ == '__main__':
    raise SystemExit(main())
