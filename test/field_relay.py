"""A test's relay of mr_arm/sensors, as a separate process (``python -m field_relay SRC DST NAME
S``): forwards every serialized JointState from SRC to DST; on SIGUSR1, for S seconds, with the
value of NAME replaced by NaN (a Hall sensor that fails), then prints ``gap <stamp of the last
intact one forwarded ns> <stamp of the first intact one after ns>``.

A process of its own, SCHED_FIFO 40 where permitted: a relay in the pytest process shares its
GIL with the probe, and on a loaded host it forwarded late enough to make the field stale outside
the silence. Ends on SIGINT.
"""
import math
import os
import signal
import struct
import sys
import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState

from mr_actuator_ros import cdr


def main() -> int:
    src, dst, name, silence_s = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    stop = threading.Event()
    state = {'silent_until': None, 'last_ns': 0, 'resumed_ns': None}
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGUSR1, lambda *_: state.update(silent_until=time.monotonic() + silence_s,
                                                          resumed_ns=None))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('test_field_relay')
    pub = node.create_publisher(JointState, dst, 10)
    nan = struct.pack('<d', math.nan)

    def forward(raw):
        until = state['silent_until']
        if until is not None and time.monotonic() < until:
            names = cdr.joint_state(raw)[1]
            off = cdr.joint_state_layout(raw)[0]['position'][0] + 8 * names.index(name)
            pub.publish(raw[:off] + nan + raw[off + 8:])
            return
        pub.publish(raw)
        if until is None:
            state['last_ns'] = cdr.stamp_ns(raw)
        elif state['resumed_ns'] is None:
            state['resumed_ns'] = cdr.stamp_ns(raw)
            print(f"gap {state['last_ns']} {state['resumed_ns']}", flush=True)
    node.create_subscription(JointState, src, forward, 10, raw=True)
    if os.geteuid() == 0:
        for tid in os.listdir('/proc/self/task'):
            os.sched_setscheduler(int(tid), os.SCHED_FIFO, os.sched_param(40))
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.05)
    node.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
