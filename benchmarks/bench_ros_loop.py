"""Benchmark: arm_sim, torque_controller and torque_reference (and optionally bag_recorder)
together over DDS for 30 s, as separate processes on a ROS domain of their own.

Prints per control loop: achieved rate, period p50/p99/max, field-sample age p50/p99 (whole run,
from the controller's own LoopStats as reported on /diagnostics), and each process's CPU share
(of one core, from /proc/<pid>/stat over the measured window). Targets (issue 4): >= 995 Hz per
loop, p99 period <= 1.5 ms, controller <= 40 % of one core.

``--floor`` first runs, in the same invocation and for the same window, the bare node set of
benchmarks/ros_floor.py (the package's topics, types, QoS, message counts and executor, no
work) and reports each real node's CPU as a ratio to its floor node, and the controller's
command rate against the floor controller's timer rate (issue 9's gates).

``--compositions separate,composed`` (issue 34) runs, in one invocation, each composition's
floor (``composed``: ros_floor.py's sim and ctl roles as two nodes of one process) and then its
node set (``composed``: arm_composed in place of arm_sim and torque_controller), and reports each
node set against its own floor and arm_composed's CPU against arm_sim + torque_controller's.

    python benchmarks/bench_ros_loop.py [--duration 30] [--scenario 2dof_sine_5hz]
        [--controller adaptive|pid] [--record] [--floor] [--compositions separate,composed]
        [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from mr_actuator_ros.experiments import composition as comp  # noqa: E402
from mr_actuator_ros.experiments.processes import ProcessSet, wait_until  # noqa: E402

CLK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK          # utime + stime


FLOOR_ROLES = {'arm_sim': 'sim', 'torque_controller': 'ctl', 'torque_reference': 'ref'}
COMPOSED_FLOOR_ROLES = {'arm_composed': 'simctl', 'torque_reference': 'ref'}
# the process whose ticks are the controller's (the command rate's floor)
CONTROLLER_KEY = {'separate': 'torque_controller', 'composed': 'arm_composed'}


def run_floor(duration: float, warmup: float, design: str = 'A',
              composition: str = 'separate') -> dict:
    """CPU share of one core of each floor node over ``duration`` s, and its tick rate."""
    import tempfile
    here = os.path.dirname(os.path.abspath(__file__))
    roles = FLOOR_ROLES if composition == 'separate' else COMPOSED_FLOOR_ROLES
    with ProcessSet(env={'PYTHONPATH': here + os.pathsep + os.environ.get('PYTHONPATH', '')},
                    log_dir=tempfile.mkdtemp(prefix='bench_floor_')) as procs:
        for name, role in roles.items():
            procs.start(f'floor_{role}', '--role', role, '--design', design, key=name,
                        python_module='ros_floor')
        time.sleep(warmup + 2.0)
        cpu0 = {k: cpu_seconds(p.pid) for k, p in procs.procs.items()}
        t0 = time.monotonic()
        time.sleep(duration)
        wall = time.monotonic() - t0
        cpu = {k: (cpu_seconds(p.pid) - cpu0[k]) / wall for k, p in procs.procs.items()}
        for k in list(procs.procs):
            procs.stop(k)
        rates = {}
        for k in procs.procs:
            text = (procs.log_dir / f'{k}.log').read_text()
            rates[k] = (float(text.split('ticks_per_s ', 1)[1].split()[0])
                        if 'ticks_per_s' in text else float('nan'))
    return {'cpu_share_of_one_core': cpu, 'ticks_per_s': rates}


def run_nodes(args, composition: str) -> dict:
    """The node set of ``composition`` for ``args.duration`` s: each process's CPU share of one
    core and each loop's rate, period and field age (the controller's /diagnostics)."""
    import tempfile

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    tmp = tempfile.mkdtemp(prefix='bench_ros_')
    with ProcessSet(log_dir=os.path.join(tmp, 'logs')) as procs:
        ctx = rclpy.Context()
        ctx.init(domain_id=procs.domain_id)
        node = Node('bench_probe', context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        last = {}

        def on_diag(msg):
            for st in msg.status:
                last[st.name] = {kv.key: kv.value for kv in st.values}
                last[st.name]['_rx'] = time.monotonic()
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 10)
        extra = dict(kv.split(':=', 1) for kv in args.ctl_params)
        arm = comp.start_arm(procs, composition, None,
                             {'mode': args.controller, 'pid_scenario': f'ros:{args.scenario}',
                              **extra}, ctl_first=False)
        if args.record:
            procs.start('bag_recorder', params={'output': os.path.join(tmp, 'bag')})
        procs.start('torque_reference', params={'scenario': args.scenario})

        def spin(seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)

        ok = wait_until(lambda: (spin(0.1),
                                 any(k.startswith('torque_controller') for k in last))[1], 30)
        if not ok:
            raise RuntimeError(f'{composition}: the controller did not report on /diagnostics')
        if args.renice:
            for key in arm:
                pid = procs.procs[key].pid
                for tid in os.listdir(f'/proc/{pid}/task'):
                    os.setpriority(os.PRIO_PROCESS, int(tid), args.renice)
        spin(args.warmup)
        pids = {k: p.pid for k, p in procs.procs.items()}
        cpu0 = {k: cpu_seconds(pid) for k, pid in pids.items()}
        t0 = time.monotonic()
        loops0 = {k: dict(v) for k, v in last.items() if k.startswith('torque_controller')}
        spin(args.duration)
        wall = time.monotonic() - t0
        cpu = {k: (cpu_seconds(pid) - cpu0[k]) / wall for k, pid in pids.items()}
        spin(1.2)
        loops = {k: dict(v) for k, v in last.items() if k.startswith('torque_controller')}
        ex.shutdown()
        node.destroy_node()
        ctx.shutdown()

    result = {'composition': composition, 'duration_s': wall, 'controller': args.controller,
              'scenario': args.scenario, 'record': args.record, 'cpu_share_of_one_core': cpu,
              'loops': {}}
    print(f'{composition}: {args.controller} on {args.scenario}, {wall:.1f} s measured'
          f'{" with bag_recorder" if args.record else ""}; machine: {os.cpu_count()} cores')
    print(f"{'loop':<12} {'rate Hz':>8} {'p50 ms':>7} {'p99 ms':>7} {'max ms':>7} "
          f"{'age p50 ms':>10} {'age p99 ms':>10}")
    for name, v in loops.items():
        clutch = name.rsplit(' ', 1)[1]
        v0 = loops0.get(name, {})
        ticks = float(v['total_ticks']) - float(v0['total_ticks'])
        # rate in the measured window: the controller's ticks between two of its reports
        rate = ticks / (v['_rx'] - v0['_rx'])
        fig = {'rate_hz': rate, 'period_p50_s': float(v['total_period_p50_s']),
               'period_p99_s': float(v['total_period_p99_s']),
               'period_max_s': float(v['total_period_max_s']),
               'field_age_p50_s': float(v['total_field_age_p50_s']),
               'field_age_p99_s': float(v['total_field_age_p99_s']), 'ticks_in_window': ticks}
        result['loops'][clutch] = fig
        print(f"{clutch:<12} {rate:8.1f} {1e3 * fig['period_p50_s']:7.3f} "
              f"{1e3 * fig['period_p99_s']:7.3f} {1e3 * fig['period_max_s']:7.2f} "
              f"{1e3 * fig['field_age_p50_s']:10.3f} {1e3 * fig['field_age_p99_s']:10.3f}")
    print('CPU share of one core: ' + ', '.join(f'{k} {100 * v:.1f} %' for k, v in cpu.items()))
    return result


def against_floor(result: dict, floor: dict) -> None:
    """Each node's CPU as a ratio to its floor node, and the commands against the floor
    controller's timer (printed, and added to ``result``)."""
    fc = floor['cpu_share_of_one_core']
    cpu = result['cpu_share_of_one_core']
    result['floor'] = floor
    result['ratio_to_floor'] = {k: cpu[k] / fc[k] for k in fc if k in cpu}
    timer = floor['ticks_per_s'][CONTROLLER_KEY[result['composition']]]
    result['commands_vs_floor_timer'] = {c: f['rate_hz'] / timer
                                         for c, f in result['loops'].items()}
    print(f"{result['composition']} floor (same run, bare nodes): "
          + ', '.join(f'{k} {100 * v:.1f} %' for k, v in fc.items())
          + f"; floor controller timer {timer:.1f} Hz")
    print('ratio to floor: '
          + ', '.join(f'{k} {v:.2f}x' for k, v in result['ratio_to_floor'].items())
          + '; commands vs floor timer: ' + ', '.join(
              f'{c} {v:.4f}' for c, v in result['commands_vs_floor_timer'].items()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--duration', type=float, default=30.0, help='measured window, s')
    ap.add_argument('--warmup', type=float, default=3.0, help='s before the window starts')
    ap.add_argument('--scenario', default='2dof_sine_5hz')
    ap.add_argument('--controller', default='adaptive', choices=('adaptive', 'pid'))
    ap.add_argument('--record', action='store_true', help='also run bag_recorder')
    ap.add_argument('--floor', action='store_true',
                    help='first run the bare floor node set (ros_floor.py) for the same window')
    ap.add_argument('--designs', default='A',
                    help='with --floor: ros_floor.py designs to run, comma-separated (A,B,C); '
                         'the first is the ratios\' floor')
    ap.add_argument('--compositions', default='separate',
                    help='node sets to run, comma-separated (separate,composed), each after '
                         'its floors')
    ap.add_argument('--floor-only', action='store_true', help='the floors only, not the nodes')
    ap.add_argument('--json', help='write the figures to this file')
    ap.add_argument('--renice', type=int, default=0,
                    help='nice value for every thread of arm_sim and torque_controller (root)')
    ap.add_argument('-p', dest='ctl_params', action='append', default=[],
                    help='extra torque_controller parameter NAME:=VALUE (repeatable)')
    args = ap.parse_args(argv)
    compositions = [comp.check(c) for c in args.compositions.split(',')]
    report = {'date': time.strftime('%Y-%m-%d %H:%M'), 'floors': {}, 'compositions': {}}
    for composition in compositions:
        floors = {}
        for d in (args.designs.split(',') if args.floor or args.floor_only else []):
            f = floors[d] = run_floor(args.duration, args.warmup, d, composition)
            print(f'{composition} floor {d}: CPU share of one core ' + ', '.join(
                f'{k} {100 * v:.1f} %' for k, v in f['cpu_share_of_one_core'].items()) +
                '; ticks/s ' + ', '.join(f'{k} {v:.1f}' for k, v in f['ticks_per_s'].items()),
                flush=True)
        report['floors'][composition] = floors
        if args.floor_only:
            continue
        result = report['compositions'][composition] = run_nodes(args, composition)
        if floors:
            against_floor(result, floors[args.designs.split(',')[0]])
        ok = all(f['rate_hz'] >= 995 and f['period_p99_s'] <= 1.5e-3
                 for f in result['loops'].values())
        print(f'{composition}: targets (>= 995 Hz per loop, p99 <= 1.5 ms):',
              'met' if ok else 'NOT met', flush=True)
    runs = report['compositions']
    if {'separate', 'composed'} <= set(runs):
        sep = runs['separate']['cpu_share_of_one_core']
        both = sep['arm_sim'] + sep['torque_controller']
        ratio = runs['composed']['cpu_share_of_one_core']['arm_composed'] / both
        report['composed_cpu_vs_separate'] = ratio
        print(f'arm_composed CPU {100 * both * ratio:.1f} % of a core against arm_sim + '
              f'torque_controller {100 * both:.1f} %: {ratio:.2f}x (gate <= 0.65x)')
    if args.json:
        with open(args.json, 'w') as fh:
            json.dump(report, fh, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
