"""The bag recorder tests' load, as a separate process (``python -m topic_publisher ROLE
[--ticks N] [--after TOPIC]``): one message per topic per tick at 1 kHz on the per-clutch topic
set the nodes published before issue 20 (a heavier load than today's 3 messages per step), from
the process whose role it plays:

- ``sim`` (as arm_sim): 3 x /mr_arm/clutch/<c>/field (MagneticField), /joint_states and
  /mr_arm/ground_truth/effort (JointState);
- ``ctrl`` (as torque_controller): 3 x /mr_arm/clutch/<c>/current_command (Float64),
  3 x /mr_arm/clutch/<c>/controller_state (JointState);
- ``all``: both, 11 topics.

Reliable, volatile, KEEP_LAST 1000 (1 s, as the package's nodes). Tick k carries its index on the
field (``x = 0.1 + k/1000``), current_command (``0.5 + k/1000``) and /joint_states
(``position[0] = k/1000``) topics (:func:`tick_of` reads it back) and the publish time as its
header stamp.

Before the ticks it waits until every topic has a subscriber, then publishes one warm-up message
per topic (``header.frame_id == 'warmup'``, Float64 NaN: :func:`is_warmup`) and waits until every
subscriber has acknowledged it. Matching is not symmetric in time: this writer may see a reader
before the reader has matched this writer, and a reliable reader drops what a writer it does not
know yet sends (seen: the first ~30 of 3000 lost on one topic). An acknowledgement comes only
from a reader that has matched the writer, so from then on nothing is dropped that way, however
slow the host; the warm-up itself may or may not be kept. Then it prints ``matched``, waits
until ``--after TOPIC`` (if given) has a publisher, and prints ``publishing``.

It ends after N ticks (``--ticks 0``, the default: on SIGINT/SIGTERM), waits until every tick is
acknowledged (reliable delivery done) and prints one line ``counts {json}``:
``{"ticks": {topic: n}, "acked": bool, "warmups": {topic: 1}}`` (:func:`read_counts`).
"""
from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import threading
import time
from pathlib import Path

from mr_actuator_ros.model import CLUTCHES

WARMUP = 'warmup'
DEPTH = 1000
# every tick acknowledged within this (s) after the last, or "acked": false (the test says so)
ACK_TIMEOUT_S = 60.0


def sim_topics() -> list[tuple[str, str]]:
    t = [(f'/mr_arm/clutch/{c}/field', 'MagneticField') for c in CLUTCHES]
    return t + [('/joint_states', 'JointState'), ('/mr_arm/ground_truth/effort', 'JointState')]


def ctrl_topics() -> list[tuple[str, str]]:
    return ([(f'/mr_arm/clutch/{c}/current_command', 'Float64') for c in CLUTCHES]
            + [(f'/mr_arm/clutch/{c}/controller_state', 'JointState') for c in CLUTCHES])


TOPICS = {'sim': sim_topics, 'ctrl': ctrl_topics, 'all': lambda: sim_topics() + ctrl_topics()}


def is_warmup(msg) -> bool:
    """True for the warm-up message (any decoder's message object: rclpy, rosbags, mcap_ros2)."""
    header = getattr(msg, 'header', None)
    if header is not None:
        return header.frame_id == WARMUP
    data = getattr(msg, 'data', None)
    return isinstance(data, float) and math.isnan(data)


def tick_of(topic: str, msg) -> int:
    """The tick index a message carries; -1 for a warm-up or a topic that carries none."""
    if is_warmup(msg):
        return -1
    if topic.endswith('/current_command'):
        return round((msg.data - 0.5) * 1000)
    if topic.endswith('/field'):
        return round((msg.magnetic_field.x - 0.1) * 1000)
    if topic == '/joint_states':
        return round(msg.position[0] * 1000)
    return -1


def read_counts(log: str | Path) -> dict | None:
    """The ``counts`` line of a publisher's log (stdout and stderr), or None if not there yet."""
    for line in reversed(Path(log).read_text(errors='replace').splitlines()):
        if line.startswith('counts '):
            return json.loads(line[len('counts '):])
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('role', choices=sorted(TOPICS))
    ap.add_argument('--ticks', type=int, default=0, help='0: until SIGINT/SIGTERM')
    ap.add_argument('--after', help='start the ticks once this topic has a publisher')
    a, _ros_args = ap.parse_known_args(argv)

    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState, MagneticField
    from std_msgs.msg import Float64
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node(f'test_topic_publisher_{a.role}')
    cls = {'MagneticField': MagneticField, 'JointState': JointState, 'Float64': Float64}
    qos = QoSProfile(depth=DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [(name, kind, node.create_publisher(cls[kind], name, qos))
            for name, kind in TOPICS[a.role]()]
    clock = node.get_clock()

    mf = MagneticField()
    mf.magnetic_field_covariance = [1e-8, 0.0, 0.0, 0.0, 1e-8, 0.0, 0.0, 0.0, 1e-8]
    js = JointState()
    js.name = ['joint1', 'joint2', 'motor']
    js.velocity = [1.0, -1.0, 100.0]
    js.effort = [0.2, 0.1]
    gt = JointState()
    gt.name = ['joint1', 'joint2', 'joint1_pos_clutch', 'joint1_neg_clutch', 'joint2_clutch']
    gt.effort = [0.2, 0.1, 0.3, 0.1, 0.4]
    cs = JointState()
    cs.name = ['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat',
               'alpha_0', 'alpha_1', 'alpha_2']
    cs.position = [0.3, 0.29, 0.01, 0.5, 0.02, 1.0, 0.1, 0.01]
    f64 = Float64()

    def publish_all(k: int | None) -> None:
        """Tick k on every topic; k None: the warm-up."""
        stamp = clock.now().to_msg()
        x = math.nan if k is None else k * 1e-3
        frame = WARMUP if k is None else ''
        for name, kind, pub in pubs:
            if kind == 'Float64':
                f64.data = 0.5 + x
                pub.publish(f64)
                continue
            msg = mf if kind == 'MagneticField' else (
                js if name == '/joint_states' else
                gt if name == '/mr_arm/ground_truth/effort' else cs)
            msg.header.stamp = stamp
            msg.header.frame_id = frame
            if kind == 'MagneticField':
                mf.magnetic_field.x = 0.1 + x
            elif name == '/joint_states':
                js.position = [x, -x, 10 * x]
            pub.publish(msg)

    def all_acked(deadline: float | None) -> bool:
        """Every publisher's samples acknowledged by every matched reader (until ``deadline``,
        monotonic s, or a stop when None)."""
        for _, _, pub in pubs:
            while not pub.wait_for_all_acked(Duration(seconds=0.2)):
                if (stop.is_set() if deadline is None else time.monotonic() > deadline):
                    return False
        return True

    ticks = {name: 0 for name, _, _ in pubs}
    state = {'warmed': False, 'acked': False}

    def run() -> None:
        while not all(p.get_subscription_count() > 0 for _, _, p in pubs):
            if stop.wait(0.02):          # polls the match; no sample is sent meanwhile
                return
        publish_all(None)
        state['warmed'] = True
        if not all_acked(None):
            return
        print('matched', flush=True)
        while a.after and node.count_publishers(a.after) == 0:
            if stop.wait(0.02):          # polls the graph; no tick is sent meanwhile
                return
        print('publishing', flush=True)
        k = 0
        t_next = time.monotonic()
        while not stop.is_set() and (a.ticks == 0 or k < a.ticks):
            publish_all(k)
            for name in ticks:
                ticks[name] += 1
            k += 1
            # paces the ticks at 1 kHz on absolute times; behind (a loaded host), the next tick
            # goes at once and the schedule restarts from there: never a burst
            t_next += 1e-3
            wait = t_next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                t_next = time.monotonic()
        state['acked'] = all_acked(time.monotonic() + ACK_TIMEOUT_S)

    run()
    print('counts ' + json.dumps({'ticks': ticks, 'acked': state['acked'],
                                  'warmups': {name: int(state['warmed']) for name in ticks}}),
          flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
