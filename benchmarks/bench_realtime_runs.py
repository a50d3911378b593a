"""Benchmark: realtime runs of a scenario against their lockstep twin (issue 20's gate).

For each controller: ``--runs`` realtime runs of ``--scenario`` over ROS (``mr_arm experiment
--timing realtime``: the four nodes, recorder on, wall clocks, the realtime gain set), then one
lockstep run (deterministic: the twin). Prints per run the joint-1 RMSE (load cell, N*m), the
supervisor trips, the controller's given-up samples and run_ok; then per controller the realtime
RMSE range beside the lockstep twin's. A JSON line at the end (``--json`` writes it to a file).

    python benchmarks/bench_realtime_runs.py [--runs 5] [--scenario 2dof_sine_5hz]
                                             [--controllers adaptive,pid] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from mr_actuator_ros.tools.ros_experiment import run_over_ros  # noqa: E402


def one(scenario: str, controller: str, timing: str, out: Path) -> dict:
    t = time.monotonic()
    s = run_over_ros(scenario, controller, None, out, timing=timing)
    f = s['flags']
    return {'timing': timing, 'rmse_nm': s['rmse_nm'], 'supervisor_trips': f['supervisor_trips'],
            'dropped_fraction': f['controller_dropped_fraction'], 'run_ok': s['run_ok'],
            'wall_s': time.monotonic() - t}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=5)
    ap.add_argument('--scenario', default='2dof_sine_5hz')
    ap.add_argument('--controllers', default='adaptive,pid')
    ap.add_argument('--json', default=None)
    a = ap.parse_args(argv)
    base = Path(tempfile.mkdtemp(prefix='rt_runs_'))
    report = {'date': time.strftime('%Y-%m-%d'), 'scenario': a.scenario, 'controllers': {}}
    for controller in a.controllers.split(','):
        runs = []
        for i in range(a.runs):
            r = one(a.scenario, controller, 'realtime', base / f'{controller}_rt{i}')
            runs.append(r)
            print(f"{controller} realtime {i + 1}/{a.runs}: RMSE {r['rmse_nm']:.3f} N*m, "
                  f"trips {r['supervisor_trips']}, given up {100 * r['dropped_fraction']:.2f} %, "
                  f"run_ok {r['run_ok']}", flush=True)
        twin = one(a.scenario, controller, 'lockstep', base / f'{controller}_lockstep')
        rmse = [r['rmse_nm'] for r in runs]
        summary = {'runs': runs, 'lockstep': twin, 'rmse_min_nm': min(rmse),
                   'rmse_max_nm': max(rmse), 'trips': sum(r['supervisor_trips'] for r in runs),
                   'runs_with_trips': sum(1 for r in runs if r['supervisor_trips'])}
        report['controllers'][controller] = summary
        print(f"{controller}: realtime RMSE "
              f"{summary['rmse_min_nm']:.3f}-{summary['rmse_max_nm']:.3f}"
              f" N*m over {a.runs} runs ({summary['runs_with_trips']} with supervisor trips); "
              f"lockstep twin {twin['rmse_nm']:.4f} N*m", flush=True)
    line = json.dumps(report)
    print(line)
    if a.json:
        Path(a.json).write_text(line + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
