"""The floor of the realtime node set: bare rclpy nodes with the package's topics, types, QoS,
message counts per tick and executor, and no work in the callbacks -- what rclpy itself costs on
this machine at 1 kHz. bench_ros_loop.py runs it in the same run as the real nodes and reports
each real node as a ratio to its floor node.

Roles (one process each), as the real nodes:
  sim  arm_sim:           1 kHz timer: 3 MagneticField + /joint_states + ground truth (JointState);
                          3 raw Float64 command subscriptions (empty callbacks)
  ctl  torque_controller: 5 raw subscriptions (3 fields, /joint_states, 2 setpoints; empty);
                          1 kHz timer: 3 Float64 commands, every 10th tick 3 controller_state
  ref  torque_reference:  Float64 at 1 kHz from a thread on absolute times
Each prints ``ticks_per_s <x>`` over its run when stopped (SIGINT). Messages are built once and
published as they are: a floor does the bare minimum.

``--design B`` (issue 20): one message per direction per tick -- arm_sim one JointState of the
controller's inputs, ground truth, /joint_states every 10th tick; the controller one JointState of
the three currents, one controller_state every 10th; the reference one JointState setpoint.
``--design C``: B with the sample and command topics best-effort (depth 10).

``--role simctl`` (issue 34, the composed deployment): the sim and ctl roles as two nodes of one
process on one executor, as arm_composed hosts arm_sim and torque_controller; it prints the
controller's ``ticks_per_s``.
"""
from __future__ import annotations

import argparse
import signal
import threading
import time

import rclpy
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

CLUTCHES = ('joint1_pos', 'joint1_neg', 'joint2')
PUB = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
SUB = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
STATE_NAMES = ['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat',
               'alpha_0', 'alpha_1']


def nothing(_raw):
    pass


BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


def sim_b(node, count, qos):
    sensors = node.create_publisher(JointState, '/mr_arm/sensors', qos[0])
    js = node.create_publisher(JointState, '/joint_states', PUB)
    truth = node.create_publisher(JointState, '/mr_arm/ground_truth/effort', PUB)
    node.create_subscription(JointState, '/mr_arm/current_command', nothing, qos[1], raw=True)
    sm = JointState(name=[f'x{i}' for i in range(11)], position=[0.0] * 11)
    jm = JointState(name=['joint1', 'joint2', 'motor'], position=[0.0] * 3, velocity=[0.0] * 3,
                    effort=[0.0] * 3)
    tm = JointState(name=['joint1', 'joint2', 'a', 'b', 'c'], effort=[0.0] * 5)

    def tick():
        count[0] += 1
        sensors.publish(sm)
        if count[0] % 10 == 0:
            js.publish(jm)
        truth.publish(tm)
    node.create_timer(0.001, tick)


def ctl_b(node, count, qos):
    node.create_subscription(JointState, '/mr_arm/sensors', nothing, qos[1], raw=True)
    node.create_subscription(JointState, '/mr_arm/torque_setpoint', nothing, SUB, raw=True)
    cmd = node.create_publisher(JointState, '/mr_arm/current_command', qos[0])
    state = node.create_publisher(JointState, '/mr_arm/controller_state', PUB)
    cm = JointState(name=list(CLUTCHES), effort=[0.0] * 3)
    sm = JointState(name=[f'{c}/{n}' for c in CLUTCHES for n in STATE_NAMES],
                    position=[0.0] * 3 * len(STATE_NAMES))

    def tick():
        count[0] += 1
        cmd.publish(cm)
        if count[0] % 10 == 0:
            state.publish(sm)
    node.create_timer(0.001, tick)


def sim(node, count):
    fields = [node.create_publisher(MagneticField, f'/mr_arm/clutch/{c}/field', PUB)
              for c in CLUTCHES]
    js = node.create_publisher(JointState, '/joint_states', PUB)
    truth = node.create_publisher(JointState, '/mr_arm/ground_truth/effort', PUB)
    for c in CLUTCHES:
        node.create_subscription(Float64, f'/mr_arm/clutch/{c}/current_command', nothing, SUB,
                                 raw=True)
    fm = MagneticField()
    jm = JointState(name=['joint1', 'joint2', 'motor'], position=[0.0] * 3, velocity=[0.0] * 3,
                    effort=[0.0] * 3)
    tm = JointState(name=['joint1', 'joint2', 'a', 'b', 'c'], effort=[0.0] * 5)

    def tick():
        count[0] += 1
        for p in fields:
            p.publish(fm)
        js.publish(jm)
        truth.publish(tm)
    node.create_timer(0.001, tick)


def ctl(node, count):
    for c in CLUTCHES:
        node.create_subscription(MagneticField, f'/mr_arm/clutch/{c}/field', nothing, SUB,
                                 raw=True)
    node.create_subscription(JointState, '/joint_states', nothing, SUB, raw=True)
    for j in ('joint1', 'joint2'):
        node.create_subscription(Float64, f'/mr_arm/{j}/torque_setpoint', nothing, SUB, raw=True)
    cmds = [node.create_publisher(Float64, f'/mr_arm/clutch/{c}/current_command', PUB)
            for c in CLUTCHES]
    states = [node.create_publisher(JointState, f'/mr_arm/clutch/{c}/controller_state', PUB)
              for c in CLUTCHES]
    cm = Float64()
    sm = JointState(name=STATE_NAMES, position=[0.0] * len(STATE_NAMES))

    def tick():
        count[0] += 1
        for p in cmds:
            p.publish(cm)
        if count[0] % 10 == 0:
            for p in states:
                p.publish(sm)
    node.create_timer(0.001, tick)


def ref(node, count, stop, design='A'):
    if design == 'A':
        pub = node.create_publisher(Float64, '/mr_arm/joint1/torque_setpoint', PUB)
        msg = Float64()
    else:
        pub = node.create_publisher(JointState, '/mr_arm/torque_setpoint', PUB)
        msg = JointState(name=['joint1'], effort=[0.0])

    def stream():
        t_next = time.monotonic()
        while not stop.is_set():
            pub.publish(msg)
            count[0] += 1
            t_next += 0.001
            wait = t_next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                t_next = time.monotonic()
    threading.Thread(target=stream, daemon=True).start()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--role', choices=('sim', 'ctl', 'ref', 'simctl'), required=True)
    ap.add_argument('--design', choices=('A', 'B', 'C'), default='A')
    a, _ = ap.parse_known_args()
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    roles = ('sim', 'ctl') if a.role == 'simctl' else (a.role,)
    nodes = [Node(f'floor_{role}') for role in roles]
    count = [0]
    qos = (BEST_EFFORT, BEST_EFFORT) if a.design == 'C' else (PUB, SUB)
    for role, node in zip(roles, nodes):
        # the controller's ticks are the ones counted (the composed floor's command rate)
        n = count if role == roles[-1] else [0]
        if role == 'ref':
            ref(node, n, stop, a.design)
        elif a.design == 'A':
            (sim if role == 'sim' else ctl)(node, n)
        else:
            (sim_b if role == 'sim' else ctl_b)(node, n, qos)
    ex = EventsExecutor()
    for node in nodes:
        ex.add_node(node)
    t0 = time.monotonic()
    while not stop.is_set():
        ex.spin_once(timeout_sec=0.1)
    print(f'ticks_per_s {count[0] / (time.monotonic() - t0):.1f}', flush=True)
    for node in nodes:
        node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
