"""Benchmark: bag_recorder CPU share and losses at the experiment's full load.

Load (synthetic, the per-clutch topic set the nodes published before the combined messages of
issue 20, at 1 kHz, from two processes like arm_sim and torque_controller: a heavier load than
today's 3 messages per step): 3 x /mr_arm/clutch/<c>/field (MagneticField), /joint_states,
/mr_arm/ground_truth/effort (JointState), 3 x /mr_arm/clutch/<c>/current_command (Float64),
3 x /mr_arm/clutch/<c>/controller_state (JointState) = 11 topics, 11 000 messages/s.

It starts the recorder (``python -m mr_actuator_ros.nodes.bag_recorder``), the two publishers,
measures the recorder's CPU time (utime+stime from /proc) over the publishing window, stops the
recorder with SIGINT, and compares per topic: published, received by the recorder, in the bag.
Prints the figures and a JSON line. ``--floor`` first runs benchmarks/recorder_floor.py (bare raw
subscriptions, the same takes, nothing kept) under the same load, and reports the ratio. DDS
isolation: its own ROS_DOMAIN_ID, localhost discovery.

    python benchmarks/bench_recorder.py [--duration 10] [--executor single|events]
                                        [--compression none|zstd] [--floor] [--json F]
    python benchmarks/bench_recorder.py --publish sim|ctrl|all --ticks N   # one publisher
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CLUTCHES = ('joint1_pos', 'joint1_neg', 'joint2')
ROOT = Path(__file__).resolve().parents[1]


def sim_topics() -> list[tuple[str, str]]:
    t = [(f'/mr_arm/clutch/{c}/field', 'MagneticField') for c in CLUTCHES]
    return t + [('/joint_states', 'JointState'), ('/mr_arm/ground_truth/effort', 'JointState')]


def ctrl_topics() -> list[tuple[str, str]]:
    return ([(f'/mr_arm/clutch/{c}/current_command', 'Float64') for c in CLUTCHES]
            + [(f'/mr_arm/clutch/{c}/controller_state', 'JointState') for c in CLUTCHES])


def publish(role: str, ticks: int, rate_hz: float, wait_subs_s: float, depth: int,
            settle_s: float = 0.5) -> dict:
    """Publish ``ticks`` ticks of the role's topics at rate_hz once every topic has a
    subscriber, and ``settle_s`` later; returns {topic: published count}."""
    import rclpy
    from rclpy.experimental.events_executor import EventsExecutor
    from sensor_msgs.msg import JointState, MagneticField
    from std_msgs.msg import Float64
    topics = {'sim': sim_topics(), 'ctrl': ctrl_topics(),
              'all': sim_topics() + ctrl_topics()}[role]
    rclpy.init()
    node = rclpy.create_node(f'bench_pub_{role}')
    cls = {'MagneticField': MagneticField, 'JointState': JointState, 'Float64': Float64}
    pubs = [(name, kind, node.create_publisher(cls[kind], name, depth)) for name, kind in topics]
    ex = EventsExecutor()
    ex.add_node(node)
    t_end = time.monotonic() + wait_subs_s
    while time.monotonic() < t_end and not all(p.get_subscription_count() > 0
                                                for _, _, p in pubs):
        ex.spin_once(timeout_sec=0.05)
    # Matching is not symmetric in time: this writer may see the reader before the reader has
    # matched this writer, and a reliable reader drops samples of a writer it does not know
    # yet (seen: the first ~30 of 3000 lost on one topic). Give the other side time to match.
    t_settle = time.monotonic() + settle_s
    while time.monotonic() < t_settle:
        ex.spin_once(timeout_sec=0.05)
    counts = {name: 0 for name, _, _ in pubs}
    state = {'tick': 0}
    mf = MagneticField()
    mf.magnetic_field_covariance = [1e-8, 0.0, 0.0, 0.0, 1e-8, 0.0, 0.0, 0.0, 1e-8]
    js = JointState()
    js.name = ['joint1', 'joint2', 'motor']
    gt = JointState()
    gt.name = ['joint1', 'joint2', 'joint1_pos_clutch', 'joint1_neg_clutch', 'joint2_clutch']
    cs = JointState()
    cs.name = ['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat',
               'alpha_0', 'alpha_1', 'alpha_2']
    f64 = Float64()
    clock = node.get_clock()

    def tick() -> None:
        if state['tick'] >= ticks:
            return
        k = state['tick']
        state['tick'] += 1
        stamp = clock.now().to_msg()
        x = k * 1e-3
        for name, kind, pub in pubs:
            if kind == 'MagneticField':
                mf.header.stamp = stamp
                mf.magnetic_field.x = 0.1 + x
                pub.publish(mf)
            elif kind == 'Float64':
                f64.data = 0.5 + x
                pub.publish(f64)
            elif name == '/joint_states':
                js.header.stamp = stamp
                js.position = [x, -x, 10 * x]
                js.velocity = [1.0, -1.0, 100.0]
                js.effort = [0.2, 0.1]
                pub.publish(js)
            elif name == '/mr_arm/ground_truth/effort':
                gt.header.stamp = stamp
                gt.effort = [0.2, 0.1, 0.3, 0.1, 0.4]
                pub.publish(gt)
            else:
                cs.header.stamp = stamp
                cs.position = [0.3, 0.29, 0.01, 0.5, 0.02, 1.0, 0.1, 0.01]
                pub.publish(cs)
            counts[name] += 1

    node.create_timer(1.0 / rate_hz, tick)
    t0 = time.monotonic()
    while state['tick'] < ticks:
        ex.spin_once(timeout_sec=0.1)
    elapsed = time.monotonic() - t0
    t_end = time.monotonic() + 1.0      # let reliable delivery finish
    while time.monotonic() < t_end:
        ex.spin_once(timeout_sec=0.05)
    node.destroy_node()
    rclpy.try_shutdown()
    return {'counts': counts, 'elapsed_s': elapsed}


def cpu_s(pid: int) -> float:
    """utime + stime of a process (s) from /proc/<pid>/stat."""
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def threads_cpu_s(pid: int) -> dict[str, float]:
    """CPU seconds per thread name (/proc/<pid>/task/*/comm: Fast DDS names its threads
    ``dds.*``; the Python threads carry the interpreter's name)."""
    out: dict[str, float] = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            with open(f'/proc/{pid}/task/{tid}/comm') as f:
                name = f.read().strip()
            with open(f'/proc/{pid}/task/{tid}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
        except FileNotFoundError:
            continue
        key = (name.split('.')[0] + '.' + name.split('.')[1] if name.startswith('dds.')
               else 'python')
        out[key] = (out.get(key, 0.0)
                    + (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK'))
    return out


def ros_env(domain: int | None = None) -> dict:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain if domain is not None else 1 + os.getpid() % 101)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONPATH'] = str(ROOT) + os.pathsep + env.get('PYTHONPATH', '')
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


def run(duration_s: float, executor: str, compression: str, out_dir: Path,
        depth: int = 10, floor: bool = False, params: list[str] = ()) -> dict:
    """The recorder (or, with ``floor``, benchmarks/recorder_floor.py) under the full load."""
    env = ros_env()
    bag = out_dir / 'bench_bag'
    procs = []
    cmd = ([sys.executable, str(ROOT / 'benchmarks' / 'recorder_floor.py')] if floor else
           [sys.executable, '-m', 'mr_actuator_ros.nodes.bag_recorder', '--ros-args',
            '-p', f'output:={bag}', '-p', f'executor:={executor}',
            '-p', f'compression:={compression}'] + [x for p in params for x in ('-p', p)])
    rec = subprocess.Popen(cmd, env=env, cwd=out_dir, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    procs.append(rec)
    try:
        ticks = int(duration_s * 1000)
        pubs = [subprocess.Popen(
            [sys.executable, __file__, '--publish', role, '--ticks', str(ticks),
             '--depth', str(depth)], env=env, stdout=subprocess.PIPE, text=True)
            for role in ('sim', 'ctrl')]
        procs += pubs
        time.sleep(3.0)                      # discovery + start; then measure a window
        c0, t0, th0 = cpu_s(rec.pid), time.monotonic(), threads_cpu_s(rec.pid)
        pub_cpu0 = [cpu_s(p.pid) for p in pubs]
        window = max(1.0, duration_s - 4.0)
        time.sleep(window)
        c1, t1, th1 = cpu_s(rec.pid), time.monotonic(), threads_cpu_s(rec.pid)
        threads = {k: (v - th0.get(k, 0.0)) / (t1 - t0) for k, v in th1.items()}
        pub_cpu1 = [cpu_s(p.pid) for p in pubs]
        results = [json.loads(p.communicate(timeout=duration_s + 60)[0].strip().splitlines()[-1])
                   for p in pubs]
        rec.send_signal(signal.SIGINT)
        log = rec.communicate(timeout=60)[0]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    if floor:
        taken = int(log.rsplit('taken ', 1)[1].split()[0]) if 'taken ' in log else -1
        return {'recorder_cpu_share_of_core': (c1 - c0) / (t1 - t0), 'taken': taken,
                'threads_cpu_share_of_core': threads,
                'published': sum(sum(r['counts'].values()) for r in results)}
    sys.path.insert(0, str(ROOT))
    from mr_actuator_ros.bag.reader import BagReader
    r = BagReader(bag)
    custom = (r.metadata or {}).get('custom_data') or {}
    received = json.loads(custom.get('recorder_received', '{}'))
    dropped = json.loads(custom.get('recorder_dropped', '{}'))
    lost = json.loads(custom.get('recorder_lost_upstream', '{}'))
    published = {}
    for res in results:
        published.update(res['counts'])
    in_bag = {n: t.message_count for n, t in r.topics.items()}
    missing = {n: published[n] - in_bag.get(n, 0) for n in published
               if published[n] != in_bag.get(n, 0)}
    return {
        'duration_s': duration_s, 'executor': executor, 'compression': compression,
        'messages_per_s': sum(published.values()) / max(r['elapsed_s'] for r in results),
        'publisher_rate_hz': [ticks / res['elapsed_s'] for res in results],
        'recorder_cpu_share_of_core': (c1 - c0) / (t1 - t0),
        'threads_cpu_share_of_core': threads,
        'publisher_cpu_share_of_core': [(b - a) / (t1 - t0) for a, b in zip(pub_cpu0, pub_cpu1)],
        'published': sum(published.values()), 'received': sum(received.values()),
        'in_bag': sum(in_bag.get(n, 0) for n in published),
        'dropped_by_recorder': sum(dropped.values()), 'lost_upstream': sum(lost.values()),
        'published_not_in_bag': missing,
        'received_equals_bag': all(received.get(n, 0) == in_bag.get(n, 0) for n in in_bag),
        'recorder_log_tail': log.strip().splitlines()[-3:],
    }


def threads_text(res: dict) -> str:
    return ', '.join(f'{k} {100 * v:.1f}' for k, v in
                     sorted(res['threads_cpu_share_of_core'].items(), key=lambda kv: -kv[1])
                     if v > 0.002)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--publish', choices=('sim', 'ctrl', 'all'))
    ap.add_argument('--ticks', type=int, default=3000)
    ap.add_argument('--rate', type=float, default=1000.0, help='Hz')
    ap.add_argument('--depth', type=int, default=1000,
                    help='publisher KEEP_LAST depth (1000 = 1 s, as the package\'s nodes)')
    ap.add_argument('--wait-subs', type=float, default=20.0, help='s')
    ap.add_argument('--settle', type=float, default=0.5,
                    help='s after the subscribers are seen, for them to match this publisher')
    ap.add_argument('--duration', type=float, default=10.0, help='s of publishing')
    ap.add_argument('--executor', default='poll', choices=('poll', 'single', 'events'))
    ap.add_argument('--compression', default='none', choices=('none', 'zstd'))
    ap.add_argument('--floor', action='store_true',
                    help='first run the bare floor (recorder_floor.py) under the same load')
    ap.add_argument('--json', help='write the figures to this file')
    ap.add_argument('-p', dest='params', action='append', default=[],
                    help='extra bag_recorder parameter NAME:=VALUE (repeatable)')
    a = ap.parse_args(argv)
    if a.publish:
        counts = publish(a.publish, a.ticks, a.rate, a.wait_subs, a.depth, a.settle)
        print(json.dumps(counts), flush=True)
        return 0
    floor = None
    if a.floor:
        with tempfile.TemporaryDirectory(prefix='bench_recorder_floor_') as d:
            floor = run(a.duration, a.executor, a.compression, Path(d), a.depth, floor=True)
        print(f"floor (recorder_floor.py, same load): "
              f"{100 * floor['recorder_cpu_share_of_core']:.1f} % of one core "
              f"({threads_text(floor)}), took {floor['taken']} of {floor['published']}")
    with tempfile.TemporaryDirectory(prefix='bench_recorder_') as d:
        res = run(a.duration, a.executor, a.compression, Path(d), a.depth, params=a.params)
    if floor is not None:
        res['floor'] = floor
        res['ratio_to_floor'] = (res['recorder_cpu_share_of_core']
                                 / floor['recorder_cpu_share_of_core'])
    print(f"bag_recorder at {res['messages_per_s']:.0f} msg/s (11 topics, publishers at "
          f"{', '.join(f'{x:.0f}' for x in res['publisher_rate_hz'])} Hz), "
          f"executor={res['executor']}, compression={res['compression']}")
    pub_cpu = ', '.join(f'{100 * x:.0f} %' for x in res['publisher_cpu_share_of_core'])
    print(f"  recorder CPU: {100 * res['recorder_cpu_share_of_core']:.1f} % of one core "
          f"({threads_text(res)}; publishers {pub_cpu})")
    print(f"  published {res['published']}, received {res['received']}, in bag {res['in_bag']}, "
          f"dropped by recorder {res['dropped_by_recorder']}, lost upstream "
          f"{res['lost_upstream']}, received == bag: {res['received_equals_bag']}")
    if floor is not None:
        print(f"  ratio to floor: {res['ratio_to_floor']:.2f}x")
    print(json.dumps({k: v for k, v in res.items() if k != 'recorder_log_tail'}))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(res, f, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
