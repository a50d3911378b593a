"""A test's own setpoint publisher, as a separate process (``python -m setpoint_streamer A F``):
streams ``A * sin(2 pi F (t - t0))`` N*m on /mr_arm/joint1/torque_setpoint at 1 kHz on absolute
times, t0 = when the controller's subscription is matched, and prints ``t0 <system-clock s>``.

A process of its own, SCHED_FIFO 40 where permitted (as torque_reference runs): a thread in the
pytest process shares its GIL with the probe's executor, and behind real-time nodes on two cores
its setpoints came in bursts -- a tracking error of the test, not of the loop. Ends on SIGINT.
"""
import math
import os
import signal
import sys
import threading
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64


def main() -> int:
    amplitude, freq = float(sys.argv[1]), float(sys.argv[2])
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('test_setpoint_streamer')
    pub = node.create_publisher(Float64, '/mr_arm/joint1/torque_setpoint',
                                QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    if os.geteuid() == 0:
        for tid in os.listdir('/proc/self/task'):
            os.sched_setscheduler(int(tid), os.SCHED_FIFO, os.sched_param(40))
    while pub.get_subscription_count() < 1 and not stop.is_set():
        time.sleep(0.01)
    t0_mono, t0_wall = time.monotonic(), time.time()
    print(f't0 {t0_wall:.9f}', flush=True)
    msg = Float64()
    t_next = t0_mono
    while not stop.is_set():
        msg.data = amplitude * math.sin(2 * math.pi * freq * (time.monotonic() - t0_mono))
        pub.publish(msg)
        t_next += 0.001
        wait = t_next - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        else:
            t_next = time.monotonic()          # fell behind: skip, never burst
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
