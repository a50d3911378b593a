"""torque_reference: publish one of the core's reference trajectories as a joint torque setpoint.

On ``mr_arm/torque_setpoint`` (sensor_msgs/JointState: name = [joint], effort = [N*m]; several
references, one per joint, share the topic).

Realtime (``use_sim_time`` false): at ``rate_hz`` from a thread paced on absolute times, the
trajectory's value at the wall-clock time of each sample, stamped with it (t = 0 once
``wait_for_subscribers`` subscribers are matched).

Simulated time (``use_sim_time`` true, arm_sim ``timing: lockstep``): the setpoint is part of the
step. Each sample goes out stamped with the simulated time it applies at, ``lead_steps`` steps
ahead of ``/clock`` as its messages say (transient-local, so a late subscriber gets them too): the
controller takes, at step k, the setpoint stamped t_k, whatever the processes' timing. t =
simulated time (t = 0 at the simulation's step 0, or with ``start_after_calibration`` at the
controller's first loop sample after its start-up calibration, where the stream begins). The
trajectories are those of ``mr_actuator_ros.control.trajectories`` (the offline experiments use the
same objects).

An impedance reference (a scenario's ``type: impedance``, control/impedance.py, for a free arm)
reads the joint's angle and velocity on ``mr_arm/sensors`` and answers every sample with the
setpoint of that sample, stamped as it (lockstep: part of the step, the controller waits for
it, and ``wait_for_subscribers`` is not read; realtime: stamped with the wall clock, as it is
sent, from once ``wait_for_subscribers`` readers match).
"""
from __future__ import annotations

import math
import threading
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from sensor_msgs.msg import JointState

from mr_actuator_ros import cdr, interface
from mr_actuator_ros.config import ConfigError, Section
from mr_actuator_ros.control import trajectories
from mr_actuator_ros.nodes.common import RawInputs, declare_parameters, run, status
from mr_actuator_ros.runtime.calibration import startup_calibration_samples
from mr_actuator_ros.scenarios import is_impedance

TRAJECTORY_KEYS = ('type', 'amplitude_nm', 'offset_nm', 'frequency_hz', 'phase_rad', 'f_min_hz',
                   'f_max_hz', 'n_freq', 'times_s', 'levels_nm', 't0_s', 't1_s', 'v0_nm',
                   'v1_nm', 'value_nm')


def trajectory_from_parameters(p: dict):
    """The trajectory named by the node's parameters (or by its ``scenario``: that scenario's
    reference for ``joint``)."""
    if p['scenario']:
        from mr_actuator_ros.scenarios import get_scenario
        scenario = get_scenario(p['scenario'])
        if scenario.plant != 'arm':
            raise ConfigError(f"torque_reference: scenario {p['scenario']!r} "
                              'is not an arm scenario')
        return scenario.reference if p['joint'] == 'joint1' else scenario.joint2_reference
    data = {k: (list(p[k]) if isinstance(p[k], (list, tuple)) else p[k]) for k in TRAJECTORY_KEYS}
    return trajectories.from_config(Section(data, '', 'torque_reference parameters'))


class TorqueReference(Node):
    def __init__(self):
        super().__init__('torque_reference')
        p = declare_parameters(self, 'torque_reference', validate=self._trajectory,
                               apply=self._apply_parameters)
        self.p = p
        self.joint = p['joint']
        self.trajectory = trajectory_from_parameters(p)
        self.duration_s = float(p['duration_s'])
        self.wait = int(p['wait_for_subscribers'])
        self.t0 = None
        self.samples = 0
        self.period_s = 1.0 / float(p['rate_hz'])
        # the trajectory's t = 0: sample start_k of the stream (after a start-up calibration)
        self.start_k = startup_calibration_samples(self.period_s) \
            if p['start_after_calibration'] else 0
        self.sim_time = bool(self.get_parameter('use_sim_time').value)
        topic = interface.TORQUE_SETPOINT
        self.inputs = RawInputs(self)
        self.diag_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.create_timer(1.0, self._diagnostics, clock=Clock(clock_type=ClockType.STEADY_TIME))
        raw = serialize_message(JointState(name=[p['joint']], effort=[0.0]))
        self.tpl = cdr.Template(raw, cdr.joint_state_layout(raw))
        if is_impedance(self.trajectory):
            self._impedance_stream(topic)
        elif self.sim_time:
            self.pub = self.create_publisher(JointState, topic, QoSProfile(
                depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.period_ns = round(self.period_s * 1e9)
            self.lead = int(p['lead_steps'])
            self.next_k = self.start_k        # the next step to publish a setpoint for
            # driven by /clock itself (each step's time, reliable): a sim-time timer was seen
            # not to fire at times, which stalled the lockstep until its timeout
            # (transient-local, as arm_sim offers it: a late match still gets the newest clocks)
            self.inputs.subscribe(ClockMsg, '/clock', self._on_clock, QoSProfile(
                depth=10, reliability=ReliabilityPolicy.RELIABLE,
                durability=DurabilityPolicy.TRANSIENT_LOCAL))
            self.sim_now_ns = 0
            self._start = self.create_timer(0.01, self._sim_start,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        else:
            self.pub = self.create_publisher(
                JointState, topic, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
            # a thread on absolute times: an executor timer that starts late drops the period
            # (gaps the controller's prefilter has to bridge; docs/measurements.md)
            self._stop = threading.Event()
            self._thread = threading.Thread(target=self._stream, name='torque_reference',
                                            daemon=True)
            self._thread.start()
        self.get_logger().info(f'torque_reference: {self.trajectory} on {topic} '
                               + '(' + ('simulated time' if self.sim_time
                                        else format(p['rate_hz'], 'g') + ' Hz') + ')')

    def _impedance_stream(self, topic: str):
        """An impedance law: one setpoint per sample of mr_arm/sensors, from that sample."""
        self.pub = self.create_publisher(JointState, topic, QoSProfile(
            depth=1000, reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if self.sim_time
            else DurabilityPolicy.VOLATILE))
        self.period_ns = round(self.period_s * 1e9)
        self.state_names = (f'{self.joint}_position', f'{self.joint}_velocity')
        self.reader, self.state_index = cdr.NamedReader(), None
        self.t0 = 0.0 if self.sim_time else None
        self.inputs.subscribe(JointState, interface.SENSORS, self._on_sample, QoSProfile(
            depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def _on_sample(self, raw: bytes):
        stamp_ns, index, pos, _, _ = self.reader.read(raw)
        if self.state_index is None or index is not self.state_index[0]:
            try:
                self.state_index = (index, *(index[n] for n in self.state_names))
            except KeyError as e:
                self.state_index = None
                raise ValueError(f'no {e} in its names') from None
        if len(pos) != len(index):
            raise ValueError(f'{len(pos)} values for {len(index)} names')
        _, iq, iv = self.state_index
        q, qd = pos[iq], pos[iv]
        if not (math.isfinite(q) and math.isfinite(qd)):
            raise ValueError(f'{self.joint}: a non-finite angle or velocity ({q}, {qd})')
        if self.sim_time:
            k = stamp_ns // self.period_ns
            if k < self.start_k:
                return                         # the controller calibrates: no stream yet
            t, stamp = (k - self.start_k) * self.period_s, stamp_ns
        else:
            now = time.monotonic()
            if self.t0 is None:
                if self.pub.get_subscription_count() < self.wait:
                    return                     # realtime: t = 0 once its readers match
                self.t0 = now + self.start_k * self.period_s
            if now < self.t0:
                return
            t, stamp = now - self.t0, time.time_ns()
        if self.duration_s > 0 and t > self.duration_s:
            t = self.duration_s
        self.pub.publish(self.tpl.fill(stamp, effort=(self.trajectory.torque_nm(t, q, qd),)))
        self.samples += 1

    def _value(self, t: float) -> float:
        if self.duration_s > 0 and t > self.duration_s:
            t = self.duration_s
        return float(self.trajectory(t)[0])

    def _trajectory(self, p, changes: dict):
        """The trajectory of the settings ``p`` after ``ros2 param set`` of ``changes``;
        ValueError if they do not make one (or switch between a law and a trajectory)."""
        ignored = sorted(set(changes) & set(TRAJECTORY_KEYS))
        if p['scenario'] and ignored:
            raise ValueError(f"{', '.join(ignored)}: no effect while scenario is "
                             f"{p['scenario']!r} (set scenario to '' first, or in the same call)")
        trajectory = trajectory_from_parameters(p)
        current = getattr(self, 'trajectory', None)
        if current is not None and is_impedance(trajectory) != is_impedance(current):
            raise ValueError('scenario: an impedance law and a trajectory of time stream '
                             'differently; restart the node to switch between them')
        return trajectory

    def _apply_parameters(self, p, changes: dict) -> None:
        """The trajectory rebuilt from the settings (checked), on the same time axis, from the
        next sample on."""
        trajectory = self._trajectory(p, changes)
        self.p = p
        self.trajectory, self.duration_s = trajectory, p['duration_s']
        self.get_logger().info(f'torque_reference: now {trajectory}')

    # ------------------------------------------------------------------ simulated time
    def _sim_start(self):
        if self.pub.get_subscription_count() >= self.wait:
            self._start.cancel()
            self.t0 = 0.0
            self.get_logger().info('torque_reference: stamped stream started')
            self._sim_stream()

    def _on_clock(self, raw: bytes):
        if len(raw) < 12:
            raise cdr.CdrError(f'a Clock of {len(raw)} bytes')
        self.sim_now_ns = cdr.stamp_ns(raw)
        self._sim_stream()

    def _sim_stream(self):
        """Keep the stream ``lead_steps`` ahead of the clock, in batches of half of it."""
        if self.t0 is None:
            return
        k_now = self.sim_now_ns // self.period_ns
        if self.next_k > k_now + self.lead // 2:
            return
        # at most lead_steps + 1 per call: a bogus far-future clock cannot start a flood
        end = min(k_now + self.lead, self.next_k + self.lead)
        while self.next_k <= end:
            k = self.next_k
            t = (k - self.start_k) * self.period_s
            self.pub.publish(self.tpl.fill(k * self.period_ns, effort=(self._value(t),)))
            self.next_k += 1
            self.samples += 1

    # ------------------------------------------------------------------ realtime
    def _stream(self):
        t_next = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if self.t0 is None and self.pub.get_subscription_count() >= self.wait:
                self.t0 = now + self.start_k * self.period_s
                self.get_logger().info('torque_reference: trajectory started (t = 0)'
                                       if not self.start_k else
                                       f'torque_reference: trajectory starts in '
                                       f'{self.start_k * self.period_s:g} s '
                                       '(after the calibration)')
            if self.t0 is not None and now >= self.t0:
                self.pub.publish(self.tpl.fill(time.time_ns(),
                                               effort=(self._value(now - self.t0),)))
                self.samples += 1
            t_next += self.period_s
            wait = t_next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                t_next = time.monotonic()        # fell behind: skip the lost periods, no burst

    def _diagnostics(self):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        arr.status.append(status(f'torque_reference: {self.joint}', self.joint,
                                 DiagnosticStatus.OK, 'streaming' if self.t0 is not None else
                                 'waiting for subscribers',
                                 {'samples': self.samples, **self.inputs.values()}))
        self.diag_pub.publish(arr)

    def close(self):
        if getattr(self, '_thread', None) is not None:
            self._stop.set()
            self._thread.join(1.0)


def main(args=None) -> int:
    return run(TorqueReference, args)


if __name__ == '__main__':
    raise SystemExit(main())
