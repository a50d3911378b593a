"""``mr_arm demo``: the package's main job, end to end (what ``make demo`` runs).

1. characterise one clutch of the plant (hysteresis loops at 0.1, 1, 2, 5 Hz);
2. the paper's table offline (both controllers, all scenarios, without and with a calibration,
   plots; the paper's delay-free platform);
3. the arm's calibration through the torque_controller's ~/calibrate action (``mr_arm calibrate
   --plant arm --over-ros``: arm_sim blocked, lockstep), then the two 2-DOF scenarios with
   both controllers over ROS, calibrated (separate processes on a domain of their own), each
   recorded as a rosbag2 MCAP bag, beside the same run offline: in lockstep
   (``--timing lockstep``, the default) the paper deployment, which the bag must reproduce
   exactly; with ``--timing realtime`` the ROS deployment's twin (wall clocks, realtime gains);
4. ``mr_arm analyze`` on those bags: the comparison table beside the paper, plots.

Everything goes below ``--out``/<timestamp>/ (bags are never overwritten), with a ``latest``
link beside it.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROS_SCENARIOS = ('2dof_sine_1hz', '2dof_sine_5hz')


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='mr_arm demo', description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', default='out/demo', help='output root (a timestamped run below it)')
    ap.add_argument('--duration', type=float, default=None,
                    help='override each over-ROS run duration, s (default: the scenario\'s)')
    ap.add_argument('--skip-ros', action='store_true', help='offline parts only')
    ap.add_argument('--timing', choices=('lockstep', 'realtime'), default='lockstep',
                    help='over ROS: lockstep (simulated time, deterministic; the default) or '
                         'realtime (wall clocks: results depend on the host)')
    args = ap.parse_args(argv)

    from mr_actuator_ros.tools import analyze, characterize, experiment

    root = Path(args.out)
    run = root / time.strftime('%Y%m%d-%H%M%S')
    run.mkdir(parents=True, exist_ok=False)
    latest = root / 'latest'
    if latest.is_symlink() or not latest.exists():
        if latest.is_symlink():
            latest.unlink()
        latest.symlink_to(run.name)
    t0 = time.perf_counter()

    print(f'== 1/4 characterising clutch joint1_pos -> {run / "characterize"}', flush=True)
    if characterize.main(['--out', str(run / 'characterize')]) != 0:
        return 1
    print(f'\n== 2/4 the paper table offline -> {run / "offline"}', flush=True)
    if experiment.main(['--offline', '--paper-table', '--out', str(run / 'offline'),
                        '--json', str(run / 'offline' / 'paper_table.json')]) != 0:
        return 1
    if args.skip_ros:
        print(f'\ndone in {time.perf_counter() - t0:.0f} s: {run}')
        return 0

    from mr_actuator_ros.control.calibration import load_calibration
    from mr_actuator_ros.tools import calibrate
    from mr_actuator_ros.tools.ros_experiment import run_over_ros
    from mr_actuator_ros.experiments.offline import run_deployed
    cal_file = run / 'calibration_arm.yaml'
    print(f'\n== 3/4 calibrating the arm over ROS (~/calibrate action) -> {cal_file}', flush=True)
    if calibrate.main(['--plant', 'arm', '--out', str(cal_file), '--over-ros']) != 0:
        return 1
    cal = load_calibration(cal_file, 'arm')
    print('\n   over ROS, calibrated: arm_sim + torque_controller + torque_reference + '
          'bag_recorder', flush=True)
    summaries, bags = [], []
    for scenario in ROS_SCENARIOS:
        for controller in ('adaptive', 'pid'):
            out = run / 'ros' / f'{scenario}_{controller}'
            print(f'-- {scenario} {controller} -> {out}', flush=True)
            s = run_over_ros(scenario, controller, args.duration, out, timing=args.timing,
                             calibration=str(cal_file))
            deployment = 'paper' if args.timing == 'lockstep' else 'ros'
            off = run_deployed(scenario, controller, deployment, duration_s=args.duration,
                               calibration=cal).summary()['rmse_nm']
            s['offline_twin_rmse_nm'] = off
            s['offline_twin_deployment'] = deployment
            summaries.append(s)
            bags.append(s['bag'])
            print(f'   RMSE over ROS {s["rmse_nm"]:.4f} N*m; offline, same loop {off:.4f} '
                  f'({s["rmse_nm"] / off - 1:+.0%}); wall {s["wall_s"]:.0f} s', flush=True)
    (run / 'ros' / 'summaries.json').write_text(json.dumps(summaries, indent=2) + '\n')
    print(f'\n{"scenario":<15} {"over ROS: adaptive":>18} {"PID":>8} {"ratio":>6} | '
          f'{"offline twin: adaptive":>28} {"PID":>8} {"ratio":>6}   ({args.timing})')
    by = {(s['scenario'], s['controller']): s for s in summaries}
    for scenario in ROS_SCENARIOS:
        a, p = by[(scenario, 'adaptive')], by[(scenario, 'pid')]
        oa, op = a['offline_twin_rmse_nm'], p['offline_twin_rmse_nm']
        print(f'{scenario:<15} {a["rmse_nm"]:18.4f} {p["rmse_nm"]:8.4f} '
              f'{a["rmse_nm"] / p["rmse_nm"]:6.2f} | {oa:28.4f} {op:8.4f} {oa / op:6.2f}')

    print(f'\n== 4/4 analysis of the recorded bags -> {run / "analysis"}', flush=True)
    if analyze.main(bags + ['--out', str(run / 'analysis')]) != 0:
        return 1
    print(f'\ndone in {time.perf_counter() - t0:.0f} s: {run}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
