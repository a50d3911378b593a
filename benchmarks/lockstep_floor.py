"""The floor of a lockstep step over rclpy on this machine, per candidate message design: a bare
ping-pong of the lockstep topics (types, QoS, message counts per step, executor) with no work in
the callbacks. Four roles, one process each, as the real nodes:

  sim  arm_sim:           publishes step k's samples and /clock, waits for the answers
  ctl  torque_controller: answers once step k's samples (and its setpoint) are in; /clock read
                          as use_sim_time's TimeSource reads it (a deserialized Clock)
  ref  torque_reference:  stamped setpoints ``LEAD`` steps ahead of /clock, in batches of half
  rec  bag_recorder:      a raw subscription to every topic, messages taken and dropped

Designs (issue 20):
  A  today's: 3 MagneticField + /joint_states + ground truth + /clock per step; 3 Float64
     answers; a stamped JointState setpoint per joint stream (one here: joint 1); 3
     controller_state every 10th step
  B  one message per direction: one JointState of the controller's inputs (fields, velocities,
     load cells) + ground truth + /clock; one JointState of the three currents; one JointState
     of both joints' setpoints; one controller_state every 10th step; /joint_states every 10th
  C  B with the loop's topics best-effort at depth 10: the samples and the command carry the
     step's stamp, the controller answers each stamp once, and the sim sends a step's samples
     again when no answer came in 20 ms (the resend rule that makes a loss harmless)
  D  B with /clock every 10th step only
  BD, CD  the combinations

Compositions (issue 34): ``--role simctl`` runs the sim and ctl roles as two nodes of one process
on one executor (arm_composed); ``simctlref`` adds the ref role to that process; ``direct`` is one
node that, as a controller called from the simulator's step (the gz_ros2_control pattern),
publishes the step's command and state right after its samples, with no subscription between
the two (the samples, commands and states still go out for the recorder).

Messages are serialized once and published as bytes. The sim prints ``start`` when step 0 goes
out and ``steps_per_s <x>`` at the end; benchmarks/bench_lockstep.py runs every role and reads
their CPU time between the two.
"""
from __future__ import annotations

import argparse
import struct
import time

import rclpy
from rclpy.experimental.events_executor import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, MagneticField
from std_msgs.msg import Float64

CLUTCHES = ('joint1_pos', 'joint1_neg', 'joint2')
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
SUB = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
CLOCK_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL)
STAMPED_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
LEAD = 40                 # torque_reference lead_steps (> 2 x the clock divider of D)
STATE = ['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat', 'alpha_0',
         'alpha_1']
DESIGNS = ('A', 'B', 'C', 'D', 'BD', 'CD')


def layout(design: str) -> dict:
    """The design's topics: name -> (type, message bytes, publisher QoS, subscriber QoS)."""
    combined = design != 'A'
    loop_pub, loop_sub = (BEST_EFFORT, BEST_EFFORT) if 'C' in design else (RELIABLE, SUB)
    js = serialize_message(JointState(name=['joint1', 'joint2', 'motor'], position=[0.0] * 3,
                                      velocity=[0.0] * 3, effort=[0.0] * 3))
    truth = serialize_message(JointState(name=['joint1', 'joint2', 'a', 'b', 'c'],
                                         effort=[0.0] * 5))
    t = {'/mr_arm/ground_truth/effort': (JointState, truth, RELIABLE, SUB),
         '/joint_states': (JointState, js, RELIABLE, SUB)}
    if combined:
        names = [f'{c}_field' for c in CLUTCHES] + ['joint1_velocity', 'joint2_velocity',
                                                   'motor_velocity', 'joint1_load_cell',
                                                   'joint2_load_cell']
        t['/mr_arm/sensors'] = (JointState, serialize_message(
            JointState(name=names, position=[0.0] * len(names))), loop_pub, loop_sub)
        t['/mr_arm/current_command'] = (JointState, serialize_message(
            JointState(name=list(CLUTCHES), effort=[0.0] * 3)), loop_pub, loop_sub)
        t['/mr_arm/torque_setpoint'] = (JointState, serialize_message(
            JointState(name=['joint1', 'joint2'], effort=[0.0] * 2)), STAMPED_QOS, STAMPED_QOS)
        names = [f'{c}/{s}' for c in CLUTCHES for s in STATE]
        t['/mr_arm/controller_state'] = (JointState, serialize_message(
            JointState(name=names, position=[0.0] * len(names))), RELIABLE, SUB)
    else:
        mf = serialize_message(MagneticField())
        for c in CLUTCHES:
            t[f'/mr_arm/clutch/{c}/field'] = (MagneticField, mf, RELIABLE, SUB)
            t[f'/mr_arm/clutch/{c}/current_command'] = (Float64, serialize_message(Float64()),
                                                        RELIABLE, SUB)
            t[f'/mr_arm/clutch/{c}/controller_state'] = (JointState, serialize_message(
                JointState(name=STATE, position=[0.0] * len(STATE))), RELIABLE, SUB)
        t['/mr_arm/joint1/torque_setpoint_stamped'] = (JointState, serialize_message(
            JointState(name=['joint1'], effort=[0.0])), STAMPED_QOS, STAMPED_QOS)
    return t


def inputs(design: str) -> list[str]:
    return ['/mr_arm/sensors'] if design != 'A' else \
        [f'/mr_arm/clutch/{c}/field' for c in CLUTCHES] + ['/joint_states']


def commands(design: str) -> list[str]:
    return ['/mr_arm/current_command'] if design != 'A' else \
        [f'/mr_arm/clutch/{c}/current_command' for c in CLUTCHES]


def states(design: str) -> list[str]:
    return ['/mr_arm/controller_state'] if design != 'A' else \
        [f'/mr_arm/clutch/{c}/controller_state' for c in CLUTCHES]


def setpoint_topic(design: str) -> str:
    return '/mr_arm/torque_setpoint' if design != 'A' else '/mr_arm/joint1/torque_setpoint_stamped'


def _pub(node, t, name):
    typ, _, qos, _ = t[name]
    return node.create_publisher(typ, name, qos)


def _sub(node, t, name, cb):
    typ, _, _, qos = t[name]
    return node.create_subscription(typ, name, cb, qos, raw=True)


def sim(node, design: str, steps: int, ex):
    t = layout(design)
    ins = [_pub(node, t, n) for n in inputs(design)]
    js = _pub(node, t, '/joint_states') if design != 'A' else ins[-1]
    truth = _pub(node, t, '/mr_arm/ground_truth/effort')
    clock = node.create_publisher(Clock, '/clock', CLOCK_QOS)
    clock_every = 10 if 'D' in design else 1
    in_bytes = [t[n][1] for n in inputs(design)]
    js_bytes, truth_bytes = t['/joint_states'][1], t['/mr_arm/ground_truth/effort'][1]
    clock_bytes = serialize_message(Clock())
    n_cmd = len(commands(design))
    state = {'k': 0, 'got': 0, 'sent': 0.0, 'resends': 0}

    def publish():
        k = state['k']
        stamp = struct.pack('<iI', *divmod(k * 1_000_000, 10 ** 9))
        state['sent'] = time.perf_counter()
        for p, b in zip(ins, in_bytes):
            p.publish(b[:4] + stamp + b[12:] if design != 'A' else b)
        if design != 'A' and k % 10 == 0:
            js.publish(js_bytes)
        truth.publish(truth_bytes)
        if k % clock_every == 0:
            clock.publish(clock_bytes[:4] + struct.pack('<iI', *divmod(k * 1_000_000, 10 ** 9)))

    def answer(raw):
        if design != 'A' and (struct.unpack_from('<iI', raw, 4)
                              != divmod(state['k'] * 1_000_000, 10 ** 9)):
            return                                 # an answer to another step (a resend's)
        state['got'] += 1
        if state['got'] == n_cmd:
            state['got'] = 0
            state['k'] += 1
            if state['k'] < steps:
                publish()
    subs = [_sub(node, t, n, answer) for n in commands(design)]
    while not (all(p.get_subscription_count() >= 2 for p in ins) and
               clock.get_subscription_count() >= 3 and
               all(s.get_publisher_count() >= 1 for s in subs)):
        ex.spin_once(timeout_sec=0.05)
    time.sleep(1.0)
    print('start', flush=True)
    t0 = time.perf_counter()
    publish()
    while state['k'] < steps:
        ex.spin_once(timeout_sec=0.01)
        if 'C' in design and time.perf_counter() - state['sent'] > 0.02:
            state['resends'] += 1
            publish()
    print(f"steps_per_s {steps / (time.perf_counter() - t0):.1f} resends {state['resends']}",
          flush=True)


def ctl(node, design: str, ex):
    t = layout(design)
    cmd_pubs = [_pub(node, t, n) for n in commands(design)]
    state_pubs = [_pub(node, t, n) for n in states(design)]
    cmd_bytes = [t[n][1] for n in commands(design)]
    state_bytes = [t[n][1] for n in states(design)]
    need = len(inputs(design))
    st = {'n': 0, 'k': 0, 'setpoints': 0, 'last': None, 'stamp': b''}

    def maybe_answer():
        if st['n'] >= need and st['setpoints'] > 0:
            st['n'] -= need
            st['setpoints'] -= 1
            for p, b in zip(cmd_pubs, cmd_bytes):
                p.publish(b[:4] + st['stamp'] + b[12:] if design != 'A' else b)
            st['k'] += 1
            if st['k'] % 10 == 0:
                for p, b in zip(state_pubs, state_bytes):
                    p.publish(b)

    def sample(raw):
        if design != 'A':                  # each step's stamp answered once
            stamp = bytes(raw[4:12])
            if stamp == st['last']:
                return
            st['last'] = st['stamp'] = stamp
        st['n'] += 1
        maybe_answer()

    def setpoint(_raw):
        st['setpoints'] += 1
        maybe_answer()
    for n in inputs(design):
        _sub(node, t, n, sample)
    _sub(node, t, setpoint_topic(design), setpoint)
    node.create_subscription(Clock, '/clock', lambda _m: None, CLOCK_QOS)   # as TimeSource


def ref(node, design: str, ex):
    t = layout(design)
    name = setpoint_topic(design)
    pub = _pub(node, t, name)
    data = t[name][1]
    st = {'next': 0, 'now': 0}

    def stream():
        if st['next'] > st['now'] + LEAD // 2:
            return
        while st['next'] <= st['now'] + LEAD:
            pub.publish(data)
            st['next'] += 1

    def on_clock(raw):
        sec, nsec = struct.unpack_from('<iI', raw, 4)     # a reader can miss clocks (depth 10)
        st['now'] = (sec * 10 ** 9 + nsec) // 1_000_000
        stream()
    node.create_subscription(Clock, '/clock', on_clock, CLOCK_QOS, raw=True)
    while pub.get_subscription_count() < 2:
        ex.spin_once(timeout_sec=0.05)
    stream()


def rec(node, design: str, ex):
    t = layout(design)
    for name in t:
        typ, _, qos, sub_qos = t[name]
        node.create_subscription(typ, name, lambda _raw: None,
                                 RELIABLE if sub_qos is SUB else sub_qos, raw=True)
    node.create_subscription(Clock, '/clock', lambda _raw: None, CLOCK_QOS, raw=True)


def direct(node, design: str, steps: int, ex):
    """sim with the controller called in its step: the step's command and (every 10th) state are
    published right after its samples, once the step's setpoint is in; no command subscription."""
    t = layout(design)
    ins = [_pub(node, t, n) for n in inputs(design)]
    js = _pub(node, t, '/joint_states')
    truth = _pub(node, t, '/mr_arm/ground_truth/effort')
    cmd = [_pub(node, t, n) for n in commands(design)]
    state_pubs = [_pub(node, t, n) for n in states(design)]
    clock = node.create_publisher(Clock, '/clock', CLOCK_QOS)
    clock_every = 10 if 'D' in design else 1
    in_bytes = [t[n][1] for n in inputs(design)]
    cmd_bytes = [t[n][1] for n in commands(design)]
    state_bytes = [t[n][1] for n in states(design)]
    js_bytes, truth_bytes = t['/joint_states'][1], t['/mr_arm/ground_truth/effort'][1]
    clock_bytes = serialize_message(Clock())
    st = {'k': 0, 'setpoints': 0}

    def step():
        while st['k'] < steps and st['setpoints'] > 0:
            st['setpoints'] -= 1
            k = st['k']
            stamp = struct.pack('<iI', *divmod(k * 1_000_000, 10 ** 9))
            for p, b in zip(ins, in_bytes):
                p.publish(b[:4] + stamp + b[12:])
            if k % 10 == 0:
                js.publish(js_bytes)
            truth.publish(truth_bytes)
            if k % clock_every == 0:
                clock.publish(clock_bytes[:4] + stamp)
            for p, b in zip(cmd, cmd_bytes):
                p.publish(b[:4] + stamp + b[12:])
            if k % 10 == 0:
                for p, b in zip(state_pubs, state_bytes):
                    p.publish(b)
            st['k'] += 1

    def setpoint(_raw):
        st['setpoints'] += 1
        if started[0]:
            step()
    started = [False]
    _sub(node, t, setpoint_topic(design), setpoint)
    while not (all(p.get_subscription_count() >= 1 for p in ins) and
               clock.get_subscription_count() >= 2):
        ex.spin_once(timeout_sec=0.05)
    time.sleep(1.0)
    print('start', flush=True)
    t0 = time.perf_counter()
    started[0] = True
    step()
    while st['k'] < steps:
        ex.spin_once(timeout_sec=0.01)
    print(f"steps_per_s {steps / (time.perf_counter() - t0):.1f} resends 0", flush=True)


ROLES = ('sim', 'ctl', 'ref', 'rec', 'simctl', 'simctlref', 'direct')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--role', choices=ROLES, required=True)
    ap.add_argument('--design', choices=DESIGNS, default='A')
    ap.add_argument('--steps', type=int, default=20000)
    a, _ = ap.parse_known_args()
    rclpy.init()
    try:
        ex = EventsExecutor()
        if a.role in ('simctl', 'simctlref'):
            # the composed roles: one node each, one process, one executor; the sim last, as it
            # spins the executor until its last step
            nodes = {r: Node(f'floor_{r}') for r in
                     (('ctl', 'ref') if a.role == 'simctlref' else ('ctl',)) + ('sim',)}
            for node in nodes.values():
                ex.add_node(node)
            ctl(nodes['ctl'], a.design, ex)
            if 'ref' in nodes:
                ref(nodes['ref'], a.design, ex)
            sim(nodes['sim'], a.design, a.steps, ex)
            return
        node = Node(f'floor_{a.role}')
        ex.add_node(node)
        if a.role == 'sim':
            sim(node, a.design, a.steps, ex)
        elif a.role == 'direct':
            direct(node, a.design, a.steps, ex)
        else:
            {'ctl': ctl, 'ref': ref, 'rec': rec}[a.role](node, a.design, ex)
            while rclpy.ok():
                ex.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
