"""The floor of a lockstep step over rclpy on this machine: a bare ping-pong of the package's
lockstep topics (same types, QoS, message counts per step and executor), with no work in the
callbacks. ``--role sim`` publishes 3 MagneticField + 2 JointState + /clock per step and waits
for the 3 Float64 answers; ``--role ctl`` answers once all 4 of its samples of a step are in.
Run by bench_lockstep.py as two processes; the sim prints ``steps_per_s <x>``."""
from __future__ import annotations

import argparse
import time

import rclpy
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

CLUTCHES = ('joint1_pos', 'joint1_neg', 'joint2')
PUB = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
SUB = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def sim(steps: int):
    node = Node('floor_sim')
    fields = [node.create_publisher(MagneticField, f'/mr_arm/clutch/{c}/field', PUB) for c in CLUTCHES]
    js = node.create_publisher(JointState, '/joint_states', PUB)
    truth = node.create_publisher(JointState, '/mr_arm/ground_truth/effort', PUB)
    clock = node.create_publisher(Clock, '/clock', 10)
    fm, jm, tm, cm = MagneticField(), JointState(name=['joint1', 'joint2', 'motor']), \
        JointState(name=['a', 'b', 'c', 'd', 'e']), Clock()
    state = {'k': 0, 'got': 0, 't0': None}

    def publish():
        k = state['k']
        cm.clock.sec, cm.clock.nanosec = divmod(k * 1_000_000, 1_000_000_000)
        for m, p in zip([fm] * 3, fields):
            m.header.stamp = cm.clock
            m.magnetic_field.z = 0.1
            p.publish(m)
        jm.header.stamp = cm.clock
        jm.position, jm.velocity, jm.effort = [0.0] * 3, [0.0] * 3, [0.0] * 3
        js.publish(jm)
        tm.header.stamp = cm.clock
        tm.effort = [0.0] * 5
        truth.publish(tm)
        clock.publish(cm)

    def answer(_raw):
        state['got'] += 1
        if state['got'] == 3:
            state['got'] = 0
            state['k'] += 1
            if state['k'] < steps:
                publish()
    subs = [node.create_subscription(Float64, f'/mr_arm/clutch/{c}/current_command', answer,
                                     SUB, raw=True) for c in CLUTCHES]
    ex = EventsExecutor()
    ex.add_node(node)
    while not (all(p.get_subscription_count() >= 1 for p in fields + [js]) and
               all(s.get_publisher_count() >= 1 for s in subs)):
        ex.spin_once(timeout_sec=0.05)
    time.sleep(0.5)
    t0 = time.perf_counter()
    publish()
    while state['k'] < steps:
        ex.spin_once(timeout_sec=0.1)
    print(f'steps_per_s {steps / (time.perf_counter() - t0):.1f}', flush=True)


def ctl():
    node = Node('floor_ctl')
    pubs = [node.create_publisher(Float64, f'/mr_arm/clutch/{c}/current_command', PUB) for c in CLUTCHES]
    msg = Float64()
    state = {'n': 0}

    def sample(_raw):
        state['n'] += 1
        if state['n'] == 4:
            state['n'] = 0
            for p in pubs:
                p.publish(msg)
    for c in CLUTCHES:
        node.create_subscription(MagneticField, f'/mr_arm/clutch/{c}/field', sample, SUB, raw=True)
    node.create_subscription(JointState, '/joint_states', sample, SUB, raw=True)
    ex = EventsExecutor()
    ex.add_node(node)
    while rclpy.ok():
        ex.spin_once(timeout_sec=0.1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--role', choices=('sim', 'ctl'), required=True)
    ap.add_argument('--steps', type=int, default=5000)
    a, _ = ap.parse_known_args()
    rclpy.init()
    try:
        sim(a.steps) if a.role == 'sim' else ctl()
    except KeyboardInterrupt:
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
