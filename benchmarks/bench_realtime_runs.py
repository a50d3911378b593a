"""Benchmark: realtime runs of scenarios against their lockstep twin (issue 20's and 34's gate).

For each scenario, composition and controller: ``--runs`` realtime runs over ROS (``mr_arm
experiment --timing realtime``: the nodes, recorder on, wall clocks, the realtime gain set),
then one lockstep run of the same gains (``deployment:=ros``: the realtime gain set on simulated
time, deterministic: the twin). Prints per run the joint-1 RMSE (load cell, N*m), the supervisor
trips, the controller's given-up samples and run_ok; then per cell the realtime RMSE range
beside the lockstep twin's and their ratio. ``--calibration FILE``: one calibration (``mr_arm
calibrate --plant arm``) serves every run. A JSON line at the end (``--json`` writes it).

    python benchmarks/bench_realtime_runs.py [--runs 5] [--scenarios 2dof_sine_1hz,2dof_sine_5hz]
        [--controllers adaptive,pid] [--compositions separate,composed] [--calibration FILE]
        [--json out.json]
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

from mr_actuator_ros.control.deployment import Deployment  # noqa: E402
from mr_actuator_ros.tools.ros_experiment import run_over_ros  # noqa: E402


def one(scenario: str, controller: str, timing: str, out: Path, composition: str,
        calibration: str | None) -> dict:
    t = time.monotonic()
    # the lockstep twin runs the realtime gain set (deployment ros), so only the timing differs
    extra = {'deployment': 'ros', 'pid_scenario': Deployment.ROS.pid_key(scenario)} \
        if timing == 'lockstep' else None
    s = run_over_ros(scenario, controller, None, out, timing=timing, composition=composition,
                     calibration=calibration, controller_params=extra)
    f = s['flags']
    return {'timing': timing, 'rmse_nm': s['rmse_nm'], 'supervisor_trips': f['supervisor_trips'],
            'dropped_fraction': f['controller_dropped_fraction'], 'run_ok': s['run_ok'],
            'wall_s': time.monotonic() - t}


def cell(a, scenario: str, controller: str, composition: str, base: Path) -> dict:
    runs = []
    tag = f'{scenario} {composition} {controller}'
    for i in range(a.runs):
        r = one(scenario, controller, 'realtime', base / f'{scenario}_{composition}_{controller}_'
                f'rt{i}', composition, a.calibration)
        runs.append(r)
        print(f"{tag} realtime {i + 1}/{a.runs}: RMSE {r['rmse_nm']:.4f} N*m, trips "
              f"{r['supervisor_trips']}, given up {100 * r['dropped_fraction']:.2f} %, "
              f"run_ok {r['run_ok']}", flush=True)
    twin = one(scenario, controller, 'lockstep',
               base / f'{scenario}_{composition}_{controller}_lockstep', composition,
               a.calibration)
    rmse = [r['rmse_nm'] for r in runs]
    summary = {'runs': runs, 'lockstep': twin, 'rmse_min_nm': min(rmse),
               'rmse_max_nm': max(rmse), 'ratio_max': max(rmse) / twin['rmse_nm'],
               'trips': sum(r['supervisor_trips'] for r in runs),
               'runs_with_trips': sum(1 for r in runs if r['supervisor_trips']),
               'given_up_max': max(r['dropped_fraction'] for r in runs)}
    print(f"{tag}: realtime RMSE {summary['rmse_min_nm']:.4f}-{summary['rmse_max_nm']:.4f} N*m "
          f"over {a.runs} runs ({summary['runs_with_trips']} with supervisor trips, given up "
          f"<= {100 * summary['given_up_max']:.2f} %); lockstep twin {twin['rmse_nm']:.4f} N*m; "
          f"worst ratio {summary['ratio_max']:.2f} (gate <= 1.3)", flush=True)
    return summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=5)
    ap.add_argument('--scenarios', '--scenario', default='2dof_sine_5hz',
                    help='comma-separated scenarios')
    ap.add_argument('--controllers', default='adaptive,pid')
    ap.add_argument('--compositions', default='separate')
    ap.add_argument('--calibration', default=None, metavar='FILE',
                    help='a calibration YAML every run uses (mr_arm calibrate --plant arm)')
    ap.add_argument('--json', default=None)
    a = ap.parse_args(argv)
    if a.calibration:
        a.calibration = str(Path(a.calibration).resolve())
    base = Path(tempfile.mkdtemp(prefix='rt_runs_'))
    report = {'date': time.strftime('%Y-%m-%d'), 'calibration': a.calibration, 'cells': {}}
    for scenario in a.scenarios.split(','):
        for composition in a.compositions.split(','):
            for controller in a.controllers.split(','):
                report['cells'][f'{scenario}/{composition}/{controller}'] = cell(
                    a, scenario, controller, composition, base)
    line = json.dumps(report)
    print(line)
    if a.json:
        Path(a.json).write_text(line + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
