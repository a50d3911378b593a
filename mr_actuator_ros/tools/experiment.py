"""``mr_arm experiment``: the paper's experiments (section V).

    mr_arm experiment --offline --scenario NAME --controller {adaptive,pid} [--duration S]
                      [--seed N] [--json PATH] [--pid-gains YAML] [--plots DIR]
                      [--calibration FILE]
    mr_arm experiment --offline --paper-table [--out DIR] [--json PATH] [--seed N]
                      [--plant-profile {default,paper_rig}]
                      [--steady-state [--steady-duration 180] [--steady-from 60]]
    mr_arm experiment --offline --sensitivity [--scenario NAME ...] [--draws 3] [--out DIR]
                      (writes DIR/sensitivity.json and DIR/sensitivity.png)

    mr_arm experiment --scenario NAME --controller {adaptive,pid} --out DIR
                      [--timing {lockstep,realtime}] [--real-time-factor F] [--calibration FILE]
                      [--composition {auto,composed,separate}]

--calibration FILE (of `mr_arm calibrate`) gives the controllers the calibrated torque curves and
Hall zeros; without it they run on the datasheet curve and the raw Hall readings. The
--paper-table makes its own calibrations (seeded) and shows both; --plant-profile runs it on a
profile of config/plant_profiles.yaml, with the PID re-tuned on that plant.

--steady-state adds the calibrated rows at steady state: each scenario run --steady-duration s,
scored from --steady-from s on (the adapted parameters have settled by then). Offline,
--sigma-per-s S runs the adaptive law with the sigma-modification at S 1/s (controller.yaml
robust.sigma_per_s; 0, the default, is off).

--offline runs the closed loop of plant and controller in this process (no ROS), deterministic
for a seed. Without --offline the scenario runs over ROS, the installed executables as processes:
in lockstep (simulated time, the paper's platform; the default; arm_sim and torque_controller in
one process, arm_composed) or on wall clocks (--timing realtime; the two as separate processes);
--composition sets it.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

from ..experiments.composition import COMPOSITIONS, DEFAULT_COMPOSITION
from pathlib import Path

from ..control.deployment import DEPLOYMENTS
from ..experiments.offline import run_deployed

# paper section V-B (2-DOF arm, joint 1), N*m
PAPER = {'2dof_sine_1hz': {'adaptive': 0.2243, 'pid': 0.2776},
         '2dof_sine_5hz': {'adaptive': 0.2365, 'pid': 0.2914},
         '1dof_multisine': {'adaptive': None, 'pid': None},   # Fig. 6: no RMSE given
         '1dof_multisine_250hz': {'adaptive': None, 'pid': None}}
TABLE_SCENARIOS = ('2dof_sine_1hz', '2dof_sine_5hz', '1dof_multisine', '1dof_multisine_250hz')
# --paper-table --steady-state: the run's length and the start of its scored window, s (chosen
# here: the adapted parameters' window means settle within 60-170 s, docs/steady_state.md)
STEADY_DURATION_S = 180.0
STEADY_FROM_S = 60.0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mr_arm experiment', description=__doc__.split('\n\n')[0])
    p.add_argument('--offline', action='store_true',
                   help='run in-process, without ROS; without it the scenario runs over ROS '
                        '(the installed executables as separate processes, a bag per run)')
    p.add_argument('--deployment', choices=DEPLOYMENTS, default=None,
                   help='offline loop: paper = the paper\'s platform (no actuation delay, '
                        'controller.yaml gains; the default), ros = the ROS deployment (one '
                        'sample of delay, torque_controller.yaml gains, ros: PID gains; the '
                        'offline twin of an over-ROS run)')
    p.add_argument('--timing', choices=('lockstep', 'realtime'), default='lockstep',
                   help='over ROS: lockstep = simulated time, arm_sim waits for every step\'s '
                        'commands (the paper\'s platform and gains; deterministic; the default); '
                        'realtime = wall clocks (the realtime gain set; depends on the host)')
    p.add_argument('--composition', choices=('auto',) + COMPOSITIONS,
                   default=DEFAULT_COMPOSITION,
                   help='over ROS: composed = arm_sim and torque_controller in one process '
                        '(arm_composed), separate = one process each, auto = composed in '
                        'lockstep and separate in realtime (the default)')
    p.add_argument('--real-time-factor', type=float, default=0.0,
                   help='over ROS in lockstep: 0 = as fast as the loop goes, 1 = no faster '
                        'than the wall clock')
    p.add_argument('--scenario', action='append', default=None,
                   help='scenario of config/scenarios.yaml (--sensitivity: repeatable)')
    p.add_argument('--controller', choices=('adaptive', 'pid'), default='adaptive')
    p.add_argument('--duration', type=float, default=None,
                   help='override the scenario duration (s)')
    p.add_argument('--seed', type=int, default=0, help='plant noise seed')
    p.add_argument('--json', default=None, help='write the result JSON here')
    p.add_argument('--pid-gains', default=None,
                   help='PID gains YAML (default config/pid_gains.yaml)')
    p.add_argument('--calibration', default=None, metavar='FILE',
                   help='calibration YAML of `mr_arm calibrate` (curves and Hall zeros for the '
                        'controllers); over ROS also `auto`: calibrate first through the '
                        'controller\'s ~/calibrate action (DIR/calibration.yaml); default: the '
                        'datasheet curve, raw Hall readings')
    p.add_argument('--plots', default=None, help='directory for PNG plots of this run')
    p.add_argument('--paper-table', action='store_true',
                   help='all scenarios x both controllers, table beside the paper, PNG plots')
    p.add_argument('--out', default=None,
                   help='output directory of --paper-table (default out/paper_table) or '
                        '--sensitivity (default out/sensitivity); over ROS: the run directory')
    p.add_argument('--sensitivity', action='store_true',
                   help='the ranking against the mount damping, load-cell stiffness and net curve '
                        'error at the operating point (experiments/sensitivity.py); with '
                        '--scenario (repeatable; default both arm scenarios)')
    p.add_argument('--plant-profile', default='default',
                   help='--paper-table: a profile of config/plant_profiles.yaml (paper_rig: the '
                        'load-cell noise floor inferred from the paper\'s table); other than '
                        'default, the PID is re-tuned on that plant, calibrated')
    p.add_argument('--steady-state', action='store_true',
                   help='--paper-table: also the calibrated rows at steady state, each scenario '
                        'run --steady-duration s and scored from --steady-from s on')
    p.add_argument('--steady-duration', type=float, default=STEADY_DURATION_S,
                   help='--steady-state: run length (s)')
    p.add_argument('--steady-from', type=float, default=STEADY_FROM_S,
                   help='--steady-state: start of the scored window (s)')
    p.add_argument('--sigma-per-s', type=float, default=None,
                   help='offline: the adaptive law\'s sigma-modification (controller.yaml '
                        'robust.sigma_per_s, 1/s; leakage of v_hat and alpha_hat toward their '
                        'priors); default: the config\'s (0, the paper\'s eq. 15-16)')
    p.add_argument('--draws', type=int, default=3,
                   help='--sensitivity: random sign draws of the clutches\' errors per point')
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
    if any_res.desired_nm.ndim == 1:
        series = {f'{c} (load cell)': r.measured_nm[0] for c, r in res_by_ctl.items()}
        files.append(tracking_figure(out / f'{name}_tracking.png', any_res.t_s,
                                     any_res.desired_nm, series, name, zoom_s=zoom,
                                     settle_s=sc.settle_s))
    else:                   # an impedance law: each controller's own setpoints
        for c, r in res_by_ctl.items():
            files.append(tracking_figure(out / f'{name}_{c}_tracking.png', r.t_s,
                                         r.desired_nm[0], {f'{c} (load cell)': r.measured_nm[0]},
                                         f'{name}, {c}', zoom_s=zoom, settle_s=sc.settle_s))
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
        if args.calibration == 'auto':
            raise ValueError('--calibration auto: over ROS only (it calibrates through the '
                             'controller\'s action); offline, give a file of `mr_arm calibrate`')
        if args.calibration and (args.paper_table or args.sensitivity):
            raise ValueError('--calibration: not with --paper-table (it makes its own) or '
                             '--sensitivity (it runs uncalibrated curves)')
        if args.plant_profile != 'default' and not args.paper_table:
            raise ValueError('--plant-profile: with --paper-table only')
        if args.steady_state and not args.paper_table:
            raise ValueError('--steady-state: with --paper-table only')
        if args.steady_state and not (args.steady_duration > args.steady_from > 0):
            raise ValueError('--steady-duration must exceed --steady-from > 0')
        if args.sigma_per_s is not None and args.sensitivity:
            raise ValueError('--sigma-per-s: not with --sensitivity')
        if args.paper_table:
            return _paper_table(args)
        if args.sensitivity:
            return _sensitivity(args)
        if not args.scenario:
            print('mr_arm experiment: --scenario NAME is required (or --paper-table)',
                  file=sys.stderr)
            return 2
        res = run_deployed(args.scenario, args.controller, args.deployment or 'paper',
                           seed=args.seed, duration_s=args.duration, pid_gains_path=args.pid_gains,
                           calibration=_calibration(args.calibration, args.scenario),
                           sigma_per_s=args.sigma_per_s)
    except (ConfigError, ValueError) as exc:
        print(f'mr_arm experiment: {exc}', file=sys.stderr)
        return 2
    summary = res.summary()
    print(json.dumps(summary, indent=2))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(summary, indent=2) + '\n')
    if args.plots:
        for f in _plots({args.controller: res}, Path(args.plots),
                        f'{args.scenario}_{args.controller}'):
            print(f'wrote {f}')
    return 0


def _calibration(path, scenario: str):
    """The calibration file for a scenario's plant, or None."""
    if path is None:
        return None
    from ..control.calibration import load_calibration
    from ..scenarios import get_scenario
    return load_calibration(path, get_scenario(scenario).plant)


def _fmt(x, spec='.4f'):
    return '-' if x is None else format(x, spec)


def _sensitivity(args) -> int:
    from ..experiments.sensitivity import (holds_where, sensitivity, sensitivity_figure,
                                           unstable_where)
    if args.draws < 1:
        raise ValueError(f'--draws: must be >= 1, got {args.draws}')
    names = args.scenario or ['2dof_sine_1hz', '2dof_sine_5hz']
    out = Path(args.out or 'out/sensitivity')
    results = []
    for name in names:
        print(f'sensitivity of the ranking on {name} ({args.draws} sign draws per point)',
              flush=True)
        results.append(sensitivity(name, draws=args.draws, seed=args.seed,
                                   duration_s=args.duration))
    out.mkdir(parents=True, exist_ok=True)
    (out / 'sensitivity.json').write_text(json.dumps(results, indent=2) + '\n')
    sensitivity_figure(out / 'sensitivity.png', results)
    print(f'{"scenario":<15} {"axis":<12} {"value":>6} {"adaptive":>9} {"PID":>9} '
          f'{"ratio":>6} {"(min":>6} {"max)":>6}')
    for res in results:
        for axis, rows in res['axes'].items():
            for r in rows:
                print(f'{res["scenario"]:<15} {axis:<12} {r["value"]:6g} '
                      f'{r["adaptive_rmse_nm"]:9.4f} '
                      f'{r["pid_rmse_nm"]:9.4f} {r["ratio_mean"]:6.2f} {r["ratio_min"]:6.2f} '
                      f'{r["ratio_max"]:6.2f}')
        print(f'  adaptive < PID in every draw at: {holds_where(res)}; a loop not tracking '
              f'(RMSE > amplitude) at: {unstable_where(res)}')
    print(f'wrote {out / "sensitivity.json"} and {out / "sensitivity.png"}')
    return 0


def _paper_table(args) -> int:
    """Both controllers on every scenario, without and with a calibration (made here by
    experiments/calibrate.py, seeded: deterministic), beside the paper's figures."""
    import numpy as np

    from ..experiments.calibrate import calibrate, evaluate
    from ..scenarios import get_scenario
    from ..model import ArmPlant, BenchPlant, load_plant_params
    from ..model.profiles import apply_plant_profile, load_plant_profile
    from ..control import load_pid_gains
    from ..experiments.tuning import tune_pid
    t0 = time.perf_counter()
    out = Path(args.out or 'out/paper_table')
    profile = load_plant_profile(args.plant_profile)
    pp = apply_plant_profile(load_plant_params(), profile)
    deployment = args.deployment or 'paper'
    if args.plant_profile != 'default' and deployment != 'paper':
        raise ValueError('--plant-profile: the paper deployment only (the PID is re-tuned there)')
    # the ROS deployment simulates the 2-DOF arm only (arm_sim): no bench rows there
    names = [n for n in TABLE_SCENARIOS if deployment == 'paper' or not n.startswith('1dof')]
    plants = sorted({get_scenario(n).plant for n in names})
    cals = {pl: calibrate(pl, seed=args.seed, plant_params=pp) for pl in plants}
    rows, results, retuned = [], {}, {}
    for name in names:
        sc = get_scenario(name)
        cal = cals[sc.plant]
        gains = None
        if args.plant_profile != 'default':
            # "optimized to obtain the best result" on this plant: the shipped gains were tuned
            # on the default one
            t = tune_pid(sc, seed=args.seed, plant_params=pp, calibration=cal,
                         log=lambda *_: None, start=load_pid_gains(name))
            gains = t.best
            retuned[name] = dataclasses.asdict(t.best) | {'rmse_nm': t.best_rmse_nm}
        per, per_cal = {}, {}
        sigma = args.sigma_per_s
        for ctl in ('adaptive', 'pid'):
            per[ctl] = run_deployed(name, ctl, deployment, seed=args.seed, plant_params=pp,
                                    pid_gains=gains, sigma_per_s=sigma)
            per_cal[ctl] = run_deployed(name, ctl, deployment, seed=args.seed, calibration=cal,
                                        plant_params=pp, pid_gains=gains, sigma_per_s=sigma)
        results[name] = {c: r.summary() for c, r in per.items()}
        results[name].update({f'{c}_calibrated': r.summary() for c, r in per_cal.items()})
        if args.steady_state:
            for ctl in ('adaptive', 'pid'):
                r = run_deployed(name, ctl, deployment, seed=args.seed, calibration=cal,
                                 plant_params=pp, pid_gains=gains, sigma_per_s=sigma,
                                 duration_s=args.steady_duration)
                results[name][f'{ctl}_steady'] = r.summary(from_s=args.steady_from)
        # the calibration's residual at the scenario's operating point: each clutch's mean
        # desired torque over the RMSE window
        clutches = pp.arm.clutches if sc.plant == 'arm' else [pp.bench.clutch]
        win = per_cal['adaptive'].t_s >= sc.settle_s
        op = {c.name: float(np.mean(per_cal['adaptive'].clutch_desired_nm[0, win, k]))
              for k, c in enumerate(clutches)}
        results[name]['calibration_at_operating_point'] = {
            c.name: {'calibrated': evaluate(cal.clutches[c.name], c, op[c.name]),
                     'uncalibrated': evaluate(None, c, op[c.name])} for c in clutches}
        files = _plots(per_cal, out, name)
        rows.append((name, results[name], files))
    wall = time.perf_counter() - t0
    print('torque RMSE (N*m, load cell, after the settle window) beside the paper (section V); '
          'bias = mean error, dyn = RMS of the error minus its mean')
    hdr = (f'{"scenario":<22} {"calib.":<6} {"adaptive":>9} {"(bias":>7} {"dyn)":>7} '
           f'{"PID":>8} {"(bias":>7} {"dyn)":>7} {"ratio":>6} | {"paper ad.":>9} '
           f'{"paper PID":>9} {"ratio":>6}')
    print(hdr)
    print('-' * len(hdr))
    for name, r, _ in rows:
        pa, ppid = PAPER[name]['adaptive'], PAPER[name]['pid']
        pr = pa / ppid if pa and ppid else None
        for label, suffix in (('no', ''), ('yes', '_calibrated')):
            a, p = r['adaptive' + suffix], r['pid' + suffix]
            print(f'{name:<22} {label:<6} {a["rmse_nm"]:9.4f} {a["bias_nm"]:+7.3f} '
                  f'{a["dynamic_rms_nm"]:7.3f} {p["rmse_nm"]:8.4f} {p["bias_nm"]:+7.3f} '
                  f'{p["dynamic_rms_nm"]:7.3f} {a["rmse_nm"] / p["rmse_nm"]:6.2f} | '
                  f'{_fmt(pa):>9} {_fmt(ppid):>9} {_fmt(pr, ".2f"):>6}')
    if args.steady_state:
        print(f'at steady state (calibrated; {args.steady_duration:g} s runs, RMSE from '
              f'{args.steady_from:g} s on)')
        for name, r, _ in rows:
            a, p = r['adaptive_steady'], r['pid_steady']
            print(f'{name:<22} {"steady":<6} {a["rmse_nm"]:9.4f} {a["bias_nm"]:+7.3f} '
                  f'{a["dynamic_rms_nm"]:7.3f} {p["rmse_nm"]:8.4f} {p["bias_nm"]:+7.3f} '
                  f'{p["dynamic_rms_nm"]:7.3f} {a["rmse_nm"] / p["rmse_nm"]:6.2f}')
    print('calibration residual at the operating point (controller curve - true fluid, N*m, '
          'at each clutch\'s mean desired torque): ' + '; '.join(
              f'{name}: ' + ', '.join(
                  f'{c} {v["calibrated"]["op_error_nm"]:+.3f} (uncal. '
                  f'{v["uncalibrated"]["op_error_nm"]:+.3f}) '
                  f'at {v["calibrated"]["op_torque_nm"]:.1f} N*m'
                  for c, v in r['calibration_at_operating_point'].items())
              for name, r, _ in rows))
    modes = {'arm_hz': ArmPlant(pp.arm).mode_frequencies_hz().tolist(),
             'bench_hz': BenchPlant(pp.bench).mode_frequencies_hz().tolist(),
             'damping_ratio': {'arm': pp.arm.blocked_damping_ratio,
                               'bench': pp.bench.blocked_damping_ratio}}
    print('outputs held on the load cells (plant.yaml): arm modes '
          + ', '.join(f'{f:.0f}' for f in modes['arm_hz']) + ' Hz, bench '
          + ', '.join(f'{f:.0f}' for f in modes['bench_hz'])
          + f' Hz, damping ratio {pp.arm.blocked_damping_ratio:g}')
    print(f'plots (calibrated runs) in {out}/ ; wall time {wall:.1f} s')
    print(f'plant profile {profile["name"]}: {profile["description"]}'
          + ('; PID re-tuned on it (calibrated): ' + '; '.join(
              f'{n} kp={g["kp_a_per_nm"]:.3g} ki={g["ki_a_per_nm_s"]:.3g} '
              f'kd={g["kd_a_s_per_nm"]:.3g}' for n, g in retuned.items()) if retuned else ''))
    if args.steady_state:
        steady = {'duration_s': args.steady_duration, 'from_s': args.steady_from,
                  'ratio_adaptive_over_pid': {
                      n: r['adaptive_steady']['rmse_nm'] / r['pid_steady']['rmse_nm']
                      for n, r, _ in rows}}
    summary = {'scenarios': results, 'wall_s': wall, 'load_cell_modes': modes,
               'sigma_per_s': args.sigma_per_s,
               'steady_state': steady if args.steady_state else None,
               'plant_profile': profile, 'pid_retuned': retuned,
               'ratio_adaptive_over_pid': {n: r['adaptive']['rmse_nm'] / r['pid']['rmse_nm']
                                           for n, r, _ in rows},
               'ratio_adaptive_over_pid_calibrated': {
                   n: r['adaptive_calibrated']['rmse_nm'] / r['pid_calibrated']['rmse_nm']
                   for n, r, _ in rows}}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(summary, indent=2) + '\n')
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if not args.sensitivity and args.scenario:
        if len(args.scenario) > 1:
            print('mr_arm experiment: one --scenario at a time (several only with --sensitivity)',
                  file=sys.stderr)
            return 2
        args.scenario = args.scenario[0]
    if not args.offline:
        return run_ros(args)
    return run_offline(args)


def run_ros(args) -> int:
    """The over-ROS path: one scenario and controller, DIR/summary.json and DIR/bag."""
    from ..config import ConfigError
    if args.paper_table or args.sensitivity:
        print('mr_arm experiment: --paper-table and --sensitivity are offline '
              '(add --offline); over ROS run one --scenario at a time', file=sys.stderr)
        return 2
    if not args.scenario or not args.out:
        print('mr_arm experiment: over ROS needs --scenario NAME and --out DIR '
              '(or --offline for the in-process run)', file=sys.stderr)
        return 2
    if args.sigma_per_s is not None or args.steady_state:
        print('mr_arm experiment: --sigma-per-s and --steady-state are for --offline (over ROS '
              'the controller reads controller.yaml)', file=sys.stderr)
        return 2
    if args.deployment is not None:
        print('mr_arm experiment: --deployment is for --offline (over ROS: --timing lockstep '
              'is the paper deployment, --timing realtime the ros one)', file=sys.stderr)
        return 2
    from .ros_experiment import run_over_ros
    try:
        summary = run_over_ros(args.scenario, args.controller, args.duration, args.out,
                               seed=args.seed, timing=args.timing,
                               real_time_factor=args.real_time_factor,
                               calibration=args.calibration, composition=args.composition)
    except (ConfigError, ValueError, FileExistsError, RuntimeError, TimeoutError) as exc:
        print(f'mr_arm experiment: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == '__main__':
    sys.exit(main())
