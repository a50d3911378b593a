"""Benchmark: does parameter and service traffic reach torque_controller's 1 kHz loop?

Starts arm_sim, torque_controller and a torque_reference (realtime, wall clocks), lets the loop
run a quiet window, then a window of the same length with --calls `ros2 param get`/`set` calls
through rclpy's parameter client (what ros2cli uses), as many ~/rearm service calls, and one mode
switch to pid and back; then a second quiet window. Prints, per window, the loop's period p99
(mean of the 1 s /diagnostics intervals) and max, and counts stale-field trips and arm_sim command
timeouts in the logs. --processes N also runs N calls each from a new process (as each `ros2 param
get` is), which adds DDS participant discovery to the traffic.

    python benchmarks/bench_param_traffic.py [--calls 100] [--window 12] [--processes 10]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from std_srvs.srv import Trigger

from mr_actuator_ros.experiments.processes import ProcessSet, log_until

LOOP = 'torque_controller: loop joint1_pos'
CLI = r'''
import sys, rclpy
if sys.argv[2] == 'import':
    raise SystemExit(0)
from rclpy.parameter_client import AsyncParameterClient
rclpy.init()
n = rclpy.create_node('param_cli_%s' % sys.argv[1])
c = AsyncParameterClient(n, 'torque_controller')
c.wait_for_services(10.0)
if sys.argv[2] == 'call':
    f = c.get_parameters(['kappa'])
    rclpy.spin_until_future_complete(n, f, timeout_sec=10.0)
n.destroy_node(); rclpy.shutdown()
'''


class Probe:
    def __init__(self, domain_id: int):
        self.ctx = rclpy.Context()
        self.ctx.init(domain_id=domain_id)
        self.node = Node('param_traffic_probe', context=self.ctx)
        self.ex = rclpy.executors.SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.reports = []            # (wall time, {key: value}) of the loop's status
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._diag, 100)
        self.params = AsyncParameterClient(self.node, 'torque_controller')
        self.rearm = self.node.create_client(Trigger, '/torque_controller/rearm')

    def _diag(self, msg):
        for st in msg.status:
            if st.name == LOOP:
                self.reports.append((time.monotonic(), {kv.key: kv.value for kv in st.values}))

    def spin(self, seconds: float):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)

    def wait(self, future, timeout_s: float = 10.0):
        end = time.monotonic() + timeout_s
        while not future.done() and time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.01)
        if not future.done():
            raise TimeoutError('no answer from torque_controller')
        return future.result()

    def close(self):
        self.node.destroy_node()
        self.ctx.try_shutdown()


def window(reports, t0: float, t1: float) -> dict:
    rows = [r for t, r in reports if t0 < t <= t1 and 'period_p99_s' in r]
    p99 = [float(r['period_p99_s']) for r in rows]
    mx = [float(r['period_max_s']) for r in rows]
    return {'reports': len(rows), 'period_p99_ms': 1e3 * sum(p99) / len(p99) if p99 else None,
            'period_max_ms': 1e3 * max(mx) if mx else None}


def traffic(probe: Probe, calls: int, window_s: float) -> int:
    """calls x (param get or set) + calls x ~/rearm + a mode switch there and back, spread over
    window_s; returns the number of answered calls."""
    assert probe.params.wait_for_services(10.0) and probe.rearm.wait_for_service(10.0)
    kappa = probe.wait(probe.params.get_parameters(['kappa'])).values[0].double_value
    answered = 0
    pause = window_s / (2 * calls + 2)
    for i in range(calls):
        if i == calls // 3:
            probe.wait(probe.params.set_parameters([Parameter('mode', value='pid')]))
        if i == 2 * calls // 3:
            probe.wait(probe.params.set_parameters([Parameter('mode', value='adaptive')]))
        if i % 2:
            probe.wait(probe.params.get_parameters(['kappa', 'a_per_s', 'mode']))
        else:
            probe.wait(probe.params.set_parameters([Parameter('kappa', value=kappa)]))
        probe.spin(pause)
        probe.wait(probe.rearm.call_async(Trigger.Request()))
        answered += 2
        probe.spin(pause)
    return answered


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--calls', type=int, default=100)
    ap.add_argument('--window', type=float, default=12.0, help='s per window')
    ap.add_argument('--processes', type=int, default=0,
                    help='also this many get calls, each from a new process')
    ap.add_argument('--process-does', choices=('call', 'wait', 'import'), default='call',
                    help="the new processes: call; wait for the services only; 'import' rclpy "
                    'only (the CPU of a start, no DDS participant)')
    args = ap.parse_args(argv)
    logs = Path(tempfile.mkdtemp(prefix='param_traffic_'))
    with ProcessSet(log_dir=logs) as procs:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        probe = Probe(procs.domain_id)
        try:
            procs.start('arm_sim')
            procs.start('torque_controller',
                        params={'thread_priority': int(os.environ.get('TC_PRIO', '0'))})
            procs.start('torque_reference', params={'amplitude_nm': 3.0, 'frequency_hz': 1.0})
            probe.spin(8.0)                     # start-up, discovery, warm loops
            t0 = time.monotonic()
            probe.spin(args.window)
            t1 = time.monotonic()
            n = traffic(probe, args.calls, args.window)
            if args.processes:
                env = dict(os.environ, ROS_DOMAIN_ID=str(procs.domain_id))
                for i in range(args.processes):
                    subprocess.run([sys.executable, '-c', CLI, str(i), args.process_does],
                                   env=env, timeout=60, capture_output=True)
                    probe.spin(0.05)
            t2 = time.monotonic()
            probe.spin(args.window)
            t3 = time.monotonic()
            end_epoch = time.time()
            quiet, calls, after = (window(probe.reports, a, b)
                                   for a, b in ((t0, t1), (t1, t2), (t2, t3)))
        finally:
            for key in ('torque_reference', 'torque_controller', 'arm_sim'):
                procs.stop(key)
            probe.close()
    ctl = log_until(logs / 'torque_controller.log', end_epoch)
    sim = log_until(logs / 'arm_sim.log', end_epoch)
    stale = ctl.count('field data stale')
    print(f'param traffic ({time.strftime("%Y-%m-%d")}): {n} calls + 2 mode switches'
          f'{f" + {args.processes} from new processes" if args.processes else ""} in '
          f'{t2 - t1:.1f} s; logs {logs}')
    for name, w in (('quiet before', quiet), ('during calls', calls), ('quiet after', after)):
        print(f'  {name:13s}: period p99 {w["period_p99_ms"]:.3f} ms, '
              f'max {w["period_max_ms"]:.2f} ms ({w["reports"]} reports)')
    print(f'  p99 during / quiet before: {calls["period_p99_ms"] / quiet["period_p99_ms"]:.3f}; '
          f'max during / quiet before: {calls["period_max_ms"] / quiet["period_max_ms"]:.2f}')
    print(f'  stale-field trips: {stale}; arm_sim command timeouts: '
          f'{sim.count("no current command")}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
