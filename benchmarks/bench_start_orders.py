"""Benchmark: realtime runs by hand in several start orders, in the root namespace and under one.

The four nodes as the README starts them one by one (arm_sim, torque_controller, torque_reference
with the scenario, bag_recorder; every parameter at its default but the scenario, the bag and the
optional calibration), on wall clocks, each started ``--gap`` s after the previous one in the
order of the cell (the recorder right after the first node: "with the others"):

- ``reference``:  torque_reference, bag_recorder, arm_sim, torque_controller
- ``simulator``:  arm_sim, bag_recorder, torque_controller, torque_reference
- ``controller``: torque_controller, bag_recorder, arm_sim, torque_reference

and per namespace: the root, or ``-r __ns:=NS`` on every node (``--namespaces /,/arm2``). Once
the controller and the recorder read the samples and the setpoints flow, the run lasts
``--duration`` s; the nodes are then stopped with SIGINT (reference, recorder, controller,
simulator) and the bag analysed as ``mr_arm analyze`` does (analysis.bag_analysis.analyze_bag,
in the cell's namespace: the bag's topics are under /arm2/... there). Prints per run the supervisor
trips (the bag's controller /diagnostics, else the controller's log), the fraction of control
samples the loop gave up, the joint-1 RMSE (load cell, N*m) and, from the controller's log, when
the fields went fresh and when the supervisor tripped; then a table per order x namespace. A JSON
line at the end (``--json FILE`` writes it to a file too). ``--pythonpath DIR`` runs the nodes as
``python -m mr_actuator_ros.nodes.<node>`` from DIR (a worktree with a patch) instead of the
installed executables.

    MR_ARM_DOMAIN_IDS=131-160 python benchmarks/bench_start_orders.py [--runs 3] [--duration 8]
        [--scenario 2dof_sine_1hz] [--orders reference,simulator,controller]
        [--namespaces /,/arm2] [--gap 1.0] [--calibration FILE] [--pythonpath DIR]
        [--keep DIR] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from mr_actuator_ros.experiments.processes import ProcessSet  # noqa: E402

ORDERS = {
    'reference': ('torque_reference', 'arm_sim', 'torque_controller'),
    'simulator': ('arm_sim', 'torque_controller', 'torque_reference'),
    'controller': ('torque_controller', 'arm_sim', 'torque_reference'),
}
STOP_ORDER = ('torque_reference', 'bag_recorder', 'torque_controller', 'arm_sim')
CONNECT_TIMEOUT_S = 60.0
_STAMP = re.compile(r'\[(\w+)\] \[(\d+\.\d+)\] \[[^\]]*\]: (.*)')


class _Probe:
    """An rclpy node on the run's domain that counts a topic's publishers and subscribers."""

    def __init__(self, domain_id: int):
        import rclpy
        from rclpy.node import Node
        self.ctx = rclpy.Context()
        self.ctx.init(domain_id=domain_id)
        self.node = Node('bench_start_orders', context=self.ctx)

    def counts(self, topic: str) -> tuple[int, int]:
        return self.node.count_publishers(topic), self.node.count_subscribers(topic)

    def close(self):
        self.node.destroy_node()
        self.ctx.shutdown()


def _ns_args(ns: str) -> tuple:
    return () if ns in ('', '/') else ('--ros-args', '-r', f'__ns:={ns}')


def _topic(ns: str, name: str) -> str:
    return ('' if ns in ('', '/') else '/' + ns.strip('/')) + '/' + name


def log_events(path: Path) -> dict:
    """Epoch times (s) of what the controller's and reference's logs say about the start."""
    out = {}
    if not path.exists():
        return out
    for line in path.read_text(errors='replace').splitlines():
        m = _STAMP.match(line)
        if m is None:
            continue
        t, text = float(m.group(2)), m.group(3)
        for key, pattern in (('fresh_s', 'field data fresh again'),
                             ('stale_s', 'field data stale'),
                             ('trip_s', 'supervisor tripped'),
                             ('reference_t0_s', 'trajectory started'),
                             ('controller_up_s', 'torque_controller: mode=')):
            if pattern in text and key not in out:
                out[key] = t
                if key == 'trip_s':
                    out['trip_reason'] = text
    return out


def one_run(order: str, ns: str, args, out: Path, python_path: str | None) -> dict:
    bag = out / 'bag'
    env = {'PYTHONPATH': python_path + os.pathsep + os.environ.get('PYTHONPATH', '')} \
        if python_path else None
    nodes = {
        'arm_sim': {'seed': args.seed},
        'torque_controller': ({'calibration_file': str(Path(args.calibration).resolve())}
                              if args.calibration else {}),
        'torque_reference': {'scenario': args.scenario},
        'bag_recorder': {'output': str(bag), 'scenario': args.scenario,
                         'custom_data': [f'scenario={args.scenario}', 'timing=realtime',
                                         f'start_order={order}', f'namespace={ns}']},
    }
    first, *rest = ORDERS[order]
    sequence = [first, 'bag_recorder', *rest]
    sensors, setpoint = _topic(ns, 'mr_arm/sensors'), _topic(ns, 'mr_arm/torque_setpoint')
    started = {}
    with ProcessSet(log_dir=out / 'logs', env=env) as procs:
        probe = _Probe(procs.domain_id)
        try:
            for i, exe in enumerate(sequence):
                if i:
                    time.sleep(args.gap)
                started[exe] = time.time()
                procs.start(exe, *_ns_args(ns), params=nodes[exe],
                            python_module=f'mr_actuator_ros.nodes.{exe}' if python_path else None)
            end = time.monotonic() + CONNECT_TIMEOUT_S
            while True:
                dead = [k for k in procs.procs if not procs.alive(k)]
                if dead:
                    raise RuntimeError(f'{dead} exited (logs in {out / "logs"})')
                # arm_sim publishes the samples, the controller and the recorder read them; the
                # reference publishes setpoints, the controller and the recorder read them
                s_pub, s_sub = probe.counts(sensors)
                p_pub, p_sub = probe.counts(setpoint)
                if s_pub >= 1 and s_sub >= 2 and p_pub >= 1 and p_sub >= 2:
                    break
                if time.monotonic() > end:
                    raise TimeoutError(f'the nodes did not connect in {CONNECT_TIMEOUT_S:g} s')
                time.sleep(0.05)
            connected = time.time()
            time.sleep(args.duration + 0.5)
            codes = {k: procs.stop(k, timeout_s=20.0) for k in STOP_ORDER}
        finally:
            probe.close()
    row = {'order': order, 'namespace': ns or '/', 'exit_codes': codes,
           'started_s': {k: round(v - started[first], 3) for k, v in started.items()},
           'connected_s': round(connected - started[first], 3)}
    ev = log_events(out / 'logs' / 'torque_controller.log')
    ev.update({k: v for k, v in log_events(out / 'logs' / 'torque_reference.log').items()
               if k == 'reference_t0_s'})
    for key in ('fresh_s', 'stale_s', 'trip_s', 'reference_t0_s', 'controller_up_s'):
        if key in ev:
            row[key.replace('_s', '_at_s')] = round(ev[key] - started[first], 4)
    if 'trip_s' in ev and 'fresh_s' in ev:
        row['trip_after_fresh_ms'] = round(1e3 * (ev['trip_s'] - ev['fresh_s']), 1)
    if 'fresh_s' in ev and 'reference_t0_s' in ev:
        row['reference_before_fresh_s'] = round(ev['fresh_s'] - ev['reference_t0_s'], 3)
    row['trip_reason'] = ev.get('trip_reason')
    if 'fresh_s' in ev and 'reference_t0_s' in ev:
        # the setpoint at the loops' first usable sample (the scenario's joint-1 trajectory)
        row['setpoint_at_fresh_nm'] = round(float(_reference(args.scenario)(
            max(0.0, ev['fresh_s'] - ev['reference_t0_s']))[0]), 3)
    # the RMSE window starts settle_s after the later of the reference's t = 0 and the loops'
    # first field sample (a reference started first streams before any loop runs)
    late = max(0.0, ev['fresh_s'] - ev['reference_t0_s']) \
        if 'fresh_s' in ev and 'reference_t0_s' in ev else 0.0
    row.update(analyse(bag, ns, args, bool(ev.get('trip_s')), late))
    return row


def _reference(scenario: str):
    from mr_actuator_ros.scenarios import get_scenario
    return get_scenario(scenario).reference


def analyse(bag: Path, ns: str, args, tripped_in_log: bool, late_s: float = 0.0) -> dict:
    """RMSE and flags of the cell's bag, in its namespace; the window from ``late_s`` +
    settle_s after the bag's first setpoint."""
    from mr_actuator_ros.analysis.bag_analysis import analyze_bag
    from mr_actuator_ros.scenarios import get_scenario
    settle = (args.settle_s if args.settle_s is not None
              else get_scenario(args.scenario).settle_s) + late_s
    try:
        res = analyze_bag(bag, settle_s=settle, namespace=ns if ns not in ('', '/') else '')
    except Exception as exc:  # noqa: BLE001 - a run that did not record is reported, not fatal
        return {'analysis_error': f'{type(exc).__name__}: {exc}',
                'supervisor_trips': int(tripped_in_log), 'dropped_fraction': None,
                'rmse_nm': None}
    f = res.flags()
    return {'rmse_nm': res.joints['joint1'].rmse_nm if 'joint1' in res.joints else None,
            'supervisor_trips': max(int(f['supervisor_trips']), int(tripped_in_log)),
            'supervisor_trips_bag': int(f['supervisor_trips']),
            'dropped_fraction': f['controller_dropped_fraction'],
            'settle_s': round(settle, 3), 'bag_namespace': res.data.namespace or '/',
            'problems': f['problems']}


def _fmt(v, spec: str, none: str = '-') -> str:
    return none if v is None else format(v, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=3, help='runs per order x namespace')
    ap.add_argument('--duration', type=float, default=8.0,
                    help='s of run once the nodes are connected')
    ap.add_argument('--scenario', default='2dof_sine_1hz')
    ap.add_argument('--orders', default='reference,simulator,controller')
    ap.add_argument('--namespaces', default='/,/arm2')
    ap.add_argument('--gap', type=float, default=1.0, help='s between two starts (by hand)')
    ap.add_argument('--calibration', default=None, help='calibration YAML for the controller')
    ap.add_argument('--settle-s', type=float, default=None,
                    help="RMSE window start (default: the scenario's settle_s)")
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--pythonpath', default=None,
                    help='run the nodes with python -m from this source tree')
    ap.add_argument('--keep', default=None, help='keep bags and logs in this directory')
    ap.add_argument('--json', default=None)
    a = ap.parse_args(argv)
    orders = a.orders.split(',')
    for o in orders:
        if o not in ORDERS:
            ap.error(f'--orders: {o!r} not among {list(ORDERS)}')
    namespaces = ['/' if n.strip('/') == '' else '/' + n.strip('/')
                  for n in a.namespaces.split(',')]
    base = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix='start_orders_'))
    base.mkdir(parents=True, exist_ok=True)
    report = {'date': time.strftime('%Y-%m-%d %H:%M'), 'scenario': a.scenario,
              'duration_s': a.duration, 'gap_s': a.gap, 'calibration': a.calibration,
              'pythonpath': a.pythonpath, 'runs': [], 'cells': {}}
    for i in range(a.runs):                       # interleaved: a drift of the machine spreads
        for ns in namespaces:
            for order in orders:
                name = f"{order}_{ns.strip('/') or 'root'}_{i}"
                try:
                    r = one_run(order, ns, a, base / name, a.pythonpath)
                except (RuntimeError, TimeoutError) as exc:
                    r = {'order': order, 'namespace': ns, 'error': str(exc),
                         'supervisor_trips': None, 'dropped_fraction': None, 'rmse_nm': None}
                r['run'] = i
                report['runs'].append(r)
                print(f"{order:10s} {ns:6s} {i + 1}/{a.runs}: trips "
                      f"{_fmt(r['supervisor_trips'], 'd')}, given up "
                      f"{_fmt(r['dropped_fraction'] and 100 * r['dropped_fraction'], '.2f')} %, "
                      f"RMSE {_fmt(r['rmse_nm'], '.3f')} N*m; fresh at "
                      f"{_fmt(r.get('fresh_at_s'), '.3f')} s, reference t=0 at "
                      f"{_fmt(r.get('reference_t0_at_s'), '.3f')} s, trip "
                      f"{_fmt(r.get('trip_after_fresh_ms'), '.1f')} ms after fresh"
                      + (f" [{r.get('error') or r.get('analysis_error')}]"
                         if r.get('error') or r.get('analysis_error') else ''), flush=True)
    print(f"\n{'order':10s} {'namespace':9s} {'runs':>4s} {'tripped':>7s} "
          f"{'given up %':>14s} {'RMSE N*m':>13s}")
    for ns in namespaces:
        for order in orders:
            rows = [r for r in report['runs'] if r['order'] == order and r['namespace'] == ns]
            ok = [r for r in rows if r.get('rmse_nm') is not None]
            drop = [100 * r['dropped_fraction'] for r in ok if r['dropped_fraction'] is not None]
            rmse = [r['rmse_nm'] for r in ok]
            cell = {'runs': len(rows), 'runs_tripped': sum(1 for r in rows
                                                            if r.get('supervisor_trips')),
                    'given_up_pct': [min(drop), max(drop)] if drop else None,
                    'rmse_nm': [min(rmse), max(rmse)] if rmse else None,
                    'rmse_untripped_nm': sorted(r['rmse_nm'] for r in ok
                                                if not r.get('supervisor_trips')),
                    'trip_after_fresh_ms': [r['trip_after_fresh_ms'] for r in rows
                                            if 'trip_after_fresh_ms' in r]}
            report['cells'][f'{order} {ns}'] = cell
            d = f"{drop and min(drop) or 0:.1f}-{drop and max(drop) or 0:.1f}" if drop else '-'
            e = f"{min(rmse):.3f}-{max(rmse):.3f}" if rmse else '-'
            print(f"{order:10s} {ns:9s} {len(rows):4d} {cell['runs_tripped']:7d} {d:>14s} "
                  f"{e:>13s}")
    line = json.dumps(report)
    print(line)
    if a.json:
        Path(a.json).write_text(line + '\n')
    if not a.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
