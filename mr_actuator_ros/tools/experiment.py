"""``mr_arm experiment``: the paper's experiments (section V).

    mr_arm experiment --offline --scenario NAME --controller {adaptive,pid} [--duration S]
                      [--seed N] [--json PATH] [--pid-gains YAML] [--plots DIR]
    mr_arm experiment --offline --paper-table [--out DIR] [--json PATH] [--seed N]
    mr_arm experiment --offline --sweep-fluid-error 0,0.02,0.04,0.08,0.12 --scenario NAME
                      [--lanes 4] [--out DIR]      (writes DIR/sweep.json and DIR/sweep.png)

    mr_arm experiment --scenario NAME --controller {adaptive,pid} --out DIR
                      [--timing {lockstep,realtime}] [--real-time-factor F]

--offline runs the closed loop of plant and controller in this process (no ROS), deterministic
for a seed. Without --offline the scenario runs over ROS, the installed executables as separate
processes: in lockstep (simulated time, the paper's platform; the default) or on wall clocks
(--timing realtime).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

# paper section V-B (2-DOF arm, joint 1), N*m
PAPER = {'2dof_sine_1hz': {'adaptive': 0.2243, 'pid': 0.2776},
         '2dof_sine_5hz': {'adaptive': 0.2365, 'pid': 0.2914},
         '1dof_multisine': {'adaptive': None, 'pid': None}}   # Fig. 6: no RMSE given
TABLE_SCENARIOS = ('2dof_sine_1hz', '2dof_sine_5hz', '1dof_multisine')


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mr_arm experiment', description=__doc__.split('\n\n')[0])
    p.add_argument('--offline', action='store_true',
                   help='run in-process, without ROS; without it the scenario runs over ROS '
                        '(the installed executables as separate processes, a bag per run)')
    p.add_argument('--deployment', choices=('paper', 'ros'), default=None,
                   help='offline loop: paper = the paper\'s platform (no actuation delay, '
                        'controller.yaml gains; the default), ros = the ROS deployment (one '
                        'sample of delay, torque_controller.yaml gains, ros: PID gains; the '
                        'offline twin of an over-ROS run)')
    p.add_argument('--timing', choices=('lockstep', 'realtime'), default='lockstep',
                   help='over ROS: lockstep = simulated time, arm_sim waits for every step\'s '
                        'commands (the paper\'s platform and gains; deterministic; the default); '
                        'realtime = wall clocks (the realtime gain set; depends on the host)')
    p.add_argument('--real-time-factor', type=float, default=0.0,
                   help='over ROS in lockstep: 0 = as fast as the loop goes, 1 = no faster '
                        'than the wall clock')
    p.add_argument('--scenario', help='scenario of config/scenarios.yaml')
    p.add_argument('--controller', choices=('adaptive', 'pid'), default='adaptive')
    p.add_argument('--duration', type=float, default=None, help='override the scenario duration (s)')
    p.add_argument('--seed', type=int, default=0, help='plant noise seed')
    p.add_argument('--json', default=None, help='write the result JSON here')
    p.add_argument('--pid-gains', default=None, help='PID gains YAML (default config/pid_gains.yaml)')
    p.add_argument('--plots', default=None, help='directory for PNG plots of this run')
    p.add_argument('--paper-table', action='store_true',
                   help='all scenarios x both controllers, table beside the paper, PNG plots')
    p.add_argument('--out', default=None,
                   help='output directory of --paper-table (default out/paper_table) or '
                        '--sweep-fluid-error (default out/sweep)')
    p.add_argument('--sweep-fluid-error', default=None, metavar='E1,E2,...',
                   help='datasheet-curve errors (largest |tau_scale-1| of the clutches, e.g. 0.04 = '
                        '4 %%); every clutch\'s true-fluid error is scaled to it; both controllers, '
                        'nothing re-tuned (experiments/sweep.py)')
    p.add_argument('--lanes', type=int, default=4,
                   help='--sweep-fluid-error: batched plants (noise realisations) per value')
    return p


def _plots(res_by_ctl: dict, out: Path, name: str) -> list:
    from ..analysis.plots import parameters_figure, tracking_figure
    from ..model import CLUTCHES
    files = []
    any_res = next(iter(res_by_ctl.values()))
    sc = any_res.scenario
    period = 1.0
    f = getattr(sc.reference, 'frequency_hz', None)
    if f:
        period = max(2.0 / f, 0.4)
    zoom = (any_res.t_s[-1] - period, any_res.t_s[-1])
    series = {f'{c} (load cell)': r.measured_nm[0] for c, r in res_by_ctl.items()}
    files.append(tracking_figure(out / f'{name}_tracking.png', any_res.t_s, any_res.desired_nm,
                                 series, name, zoom_s=zoom, settle_s=sc.settle_s))
    ad = res_by_ctl.get('adaptive')
    if ad is not None and ad.v_hat is not None:
        names = CLUTCHES if sc.plant == 'arm' else ('bench',)
        files.append(parameters_figure(out / f'{name}_parameters.png', ad.t_params_s,
                                       ad.v_hat[0], ad.alpha[0], names,
                                       f'{name}: adapted parameters'))
    return files


def run_offline(args) -> int:
    """The --offline path: one scenario/controller, or the --paper-table."""
    from ..config import ConfigError
    try:
        if args.paper_table:
            return _paper_table(args)
        if args.sweep_fluid_error is not None:
            return _sweep(args)
        if not args.scenario:
            print('mr_arm experiment: --scenario NAME is required (or --paper-table)', file=sys.stderr)
            return 2
        res = run_deployed(args.scenario, args.controller, args.deployment or 'paper',
                           seed=args.seed, duration_s=args.duration, pid_gains_path=args.pid_gains)
    except (ConfigError, ValueError) as exc:
        print(f'mr_arm experiment: {exc}', file=sys.stderr)
        return 2
    summary = res.summary()
    print(json.dumps(summary, indent=2))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(summary, indent=2) + '\n')
    if args.plots:
        for f in _plots({args.controller: res}, Path(args.plots), f'{args.scenario}_{args.controller}'):
            print(f'wrote {f}')
    return 0


def run_deployed(scenario: str, controller: str, deployment: str = 'paper', *, seed: int = 0,
                 duration_s=None, pid_gains_path=None, n: int = 1):
    """run_closed_loop in a deployment's loop (experiments/deployment.py)."""
    from ..control import load_controller_params, load_pid_gains
    from ..experiments import deployment as dep
    from ..experiments.offline import run_closed_loop
    from ..experiments.scenarios import get_scenario
    sc = dep.scenario_for(get_scenario(scenario), deployment)
    cp = dep.controller_params_for(load_controller_params(plant=sc.plant), deployment)
    gains = (load_pid_gains(dep.pid_key(scenario, deployment), pid_gains_path)
             if controller == 'pid' else None)
    res = run_closed_loop(sc, controller, n=n, seed=seed, duration_s=duration_s,
                          pid_gains=gains, controller_params=cp)
    res.info['deployment'] = deployment
    return res


def _fmt(x, spec='.4f'):
    return '-' if x is None else format(x, spec)


def _sweep(args) -> int:
    from ..experiments.sweep import fluid_error_sweep, sweep_figure
    if not args.scenario:
        print('mr_arm experiment: --sweep-fluid-error needs --scenario NAME', file=sys.stderr)
        return 2
    try:
        errors = [float(x) for x in args.sweep_fluid_error.split(',') if x.strip()]
    except ValueError:
        raise ValueError(f'--sweep-fluid-error: expected comma-separated numbers, got '
                         f'{args.sweep_fluid_error!r}') from None
    out = Path(args.out or 'out/sweep')
    print(f'fluid-error sweep on {args.scenario} ({args.lanes} lanes per value)')
    res = fluid_error_sweep(args.scenario, errors, lanes=args.lanes, seed=args.seed,
                            duration_s=args.duration)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'sweep.json').write_text(json.dumps(res, indent=2) + '\n')
    sweep_figure(out / 'sweep.png', res)
    print(f'wrote {out / "sweep.json"} and {out / "sweep.png"} ; wall time {res["wall_s"]:.1f} s')
    return 0


def _paper_table(args) -> int:
    t0 = time.perf_counter()
    out = Path(args.out or 'out/paper_table')
    rows = []
    results = {}
    deployment = args.deployment or 'paper'
    # the ROS deployment simulates the 2-DOF arm only (arm_sim): no bench rows there
    names = [n for n in TABLE_SCENARIOS if deployment == 'paper' or not n.startswith('1dof')]
    for name in names:
        per = {}
        for ctl in ('adaptive', 'pid'):
            per[ctl] = run_deployed(name, ctl, args.deployment or 'paper', seed=args.seed)
        results[name] = {c: r.summary() for c, r in per.items()}
        files = _plots(per, out, name)
        a, p = results[name]['adaptive'], results[name]['pid']
        rows.append((name, a['rmse_nm'], p['rmse_nm'], a['rmse_nm'] / p['rmse_nm'],
                     a['rmse_true_nm'], p['rmse_true_nm'], a['amplitude_nm'],
                     PAPER[name]['adaptive'], PAPER[name]['pid'], files))
    wall = time.perf_counter() - t0
    hdr = (f'{"scenario":<16} {"adaptive":>9} {"PID":>9} {"ratio":>6} {"adapt/amp":>9} '
           f'{"adapt_true":>10} {"PID_true":>9} | {"paper ad.":>9} {"paper PID":>9} {"ratio":>6}')
    print('torque RMSE (N*m, load cell, after the settle window) beside the paper (section V-B)')
    print(hdr)
    print('-' * len(hdr))
    for name, ra, rp, ratio, ta, tp, amp, pa, ppid, _ in rows:
        pr = pa / ppid if pa and ppid else None
        print(f'{name:<16} {ra:9.4f} {rp:9.4f} {ratio:6.2f} {ra / amp:9.1%} {ta:10.4f} {tp:9.4f} | '
              f'{_fmt(pa):>9} {_fmt(ppid):>9} {_fmt(pr, ".2f"):>6}')
    from ..model import ArmPlant, BenchPlant, load_plant_params
    pp = load_plant_params()
    modes = {'arm_hz': ArmPlant(pp.arm).mode_frequencies_hz().tolist(),
             'bench_hz': BenchPlant(pp.bench).mode_frequencies_hz().tolist(),
             'damping_ratio': {'arm': pp.arm.blocked_damping_ratio,
                               'bench': pp.bench.blocked_damping_ratio}}
    print('outputs held on the load cells (plant.yaml): arm modes '
          + ', '.join(f'{f:.0f}' for f in modes['arm_hz']) + ' Hz, bench '
          + ', '.join(f'{f:.0f}' for f in modes['bench_hz'])
          + f' Hz, damping ratio {pp.arm.blocked_damping_ratio:g}')
    print(f'plots in {out}/ ; wall time {wall:.1f} s')
    summary = {'scenarios': results, 'wall_s': wall, 'load_cell_modes': modes,
               'ratio_adaptive_over_pid': {r[0]: r[3] for r in rows}}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(summary, indent=2) + '\n')
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if not args.offline:
        return run_ros(args)
    return run_offline(args)


def run_ros(args) -> int:
    """The over-ROS path: one scenario and controller, DIR/summary.json and DIR/bag."""
    from ..config import ConfigError
    if args.paper_table or args.sweep_fluid_error is not None:
        print('mr_arm experiment: --paper-table and --sweep-fluid-error are offline '
              '(add --offline); over ROS run one --scenario at a time', file=sys.stderr)
        return 2
    if not args.scenario or not args.out:
        print('mr_arm experiment: over ROS needs --scenario NAME and --out DIR '
              '(or --offline for the in-process run)', file=sys.stderr)
        return 2
    if args.deployment is not None:
        print('mr_arm experiment: --deployment is for --offline (over ROS: --timing lockstep '
              'is the paper deployment, --timing realtime the ros one)', file=sys.stderr)
        return 2
    from .ros_experiment import run_over_ros
    try:
        summary = run_over_ros(args.scenario, args.controller, args.duration, args.out,
                               seed=args.seed, timing=args.timing,
                               real_time_factor=args.real_time_factor)
    except (ConfigError, ValueError, FileExistsError, RuntimeError, TimeoutError) as exc:
        print(f'mr_arm experiment: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
