"""torque_reference: publish one of the core's reference trajectories as a joint torque setpoint.

Publishes std_msgs/Float64 (N*m) on ``/mr_arm/<joint>/torque_setpoint`` at ``rate_hz`` (from a
thread paced on absolute times), the value
of the trajectory at the wall-clock time of each sample (t = 0 once ``wait_for_subscribers``
subscribers are matched: the controller, and a recorder if it should see the start). The
trajectories are those of
``mr_actuator_ros.control.trajectories`` (the offline experiments use the same objects).
"""
from __future__ import annotations

import threading
import time

from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from mr_actuator_ros.config import ConfigError, Section
from mr_actuator_ros.control import trajectories
from mr_actuator_ros.nodes.common import declare_from_yaml, run

TRAJECTORY_KEYS = ('type', 'amplitude_nm', 'offset_nm', 'frequency_hz', 'phase_rad', 'f_min_hz',
                   'f_max_hz', 'n_freq', 'times_s', 'levels_nm', 't0_s', 't1_s', 'v0_nm',
                   'v1_nm', 'value_nm')


def trajectory_from_parameters(p: dict):
    """The trajectory named by the node's parameters (or by its ``scenario``: that scenario's
    reference for ``joint``)."""
    if p['scenario']:
        from mr_actuator_ros.experiments.scenarios import get_scenario
        scenario = get_scenario(p['scenario'])
        if scenario.plant != 'arm':
            raise ConfigError(f"torque_reference: scenario {p['scenario']!r} is not an arm scenario")
        return scenario.reference if p['joint'] == 'joint1' else scenario.joint2_reference
    data = {k: (list(p[k]) if isinstance(p[k], (list, tuple)) else p[k]) for k in TRAJECTORY_KEYS}
    return trajectories.from_config(Section(data, '', 'torque_reference parameters'))


class TorqueReference(Node):
    def __init__(self):
        super().__init__('torque_reference')
        p = declare_from_yaml(self, 'torque_reference.yaml')
        if p['joint'] not in ('joint1', 'joint2'):
            raise ConfigError(f"torque_reference: joint must be joint1 or joint2, got {p['joint']!r}")
        if not p['rate_hz'] > 0:
            raise ConfigError('torque_reference: rate_hz must be > 0')
        self.trajectory = trajectory_from_parameters(p)
        self.duration_s = float(p['duration_s'])
        self.wait = int(p['wait_for_subscribers'])
        topic = f"/mr_arm/{p['joint']}/torque_setpoint"
        self.pub = self.create_publisher(
            Float64, topic, QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))  # 1 s of repair, as arm_sim
        self.msg = Float64()
        self.t0 = None
        self.samples = 0
        self.period_s = 1.0 / float(p['rate_hz'])
        # The stream is published from a thread of its own on absolute times: an executor timer
        # that starts late drops the period, and gaps are what the controller's prefilter has to
        # bridge (measured in bags of 10 s runs beside the other nodes: under an executor timer
        # 218 gaps > 1.5 ms, 21 > 3 ms, max 18 ms; from this thread 83-110, 2-9, max 4-5 ms).
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._stream, name='torque_reference', daemon=True)
        self._thread.start()
        self.get_logger().info(f'torque_reference: {self.trajectory} on {topic} at '
                               f"{p['rate_hz']:g} Hz")

    def _stream(self):
        t_next = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            if self.t0 is None and self.pub.get_subscription_count() >= self.wait:
                self.t0 = now
                self.get_logger().info('torque_reference: trajectory started (t = 0)')
            if self.t0 is not None:
                t = now - self.t0
                if self.duration_s > 0 and t > self.duration_s:
                    t = self.duration_s
                self.msg.data = float(self.trajectory(t)[0])
                self.pub.publish(self.msg)
                self.samples += 1
            t_next += self.period_s
            wait = t_next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                t_next = time.monotonic()        # fell behind: skip the lost periods, no burst

    def close(self):
        self._stop.set()
        self._thread.join(1.0)


def main(args=None) -> int:
    return run(TorqueReference, args)


if __name__ == '__main__':
    raise SystemExit(main())
