"""``mr_arm tune-pid``: batched search of the PID gains minimising the torque RMSE of a scenario.

    mr_arm tune-pid --scenario 2dof_sine_1hz [--scenario ...] [--batch 48] [--rounds 3]
                    [--seed 0] [--out config/pid_gains.yaml]

Writes (or updates) the YAML with the gains per scenario and, in a comment, the command that
produced them; `mr_arm experiment --controller pid` reads them by default.
"""
from __future__ import annotations

import argparse
import shlex
import sys

import yaml

from ..control.deployment import DEPLOYMENTS


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mr_arm tune-pid', description=__doc__.split('\n\n')[0])
    p.add_argument('--scenario', action='append', required=True,
                   help='scenario of config/scenarios.yaml (repeat for several); "all" = every '
                        'one')
    p.add_argument('--batch', type=int, default=48, help='gain sets simulated at once per round')
    p.add_argument('--rounds', type=int, default=3,
                   help='refinement rounds after the first sample')
    p.add_argument('--seed', type=int, default=0, help='seed of the search')
    p.add_argument('--duration', type=float, default=None,
                   help='override the scenario duration (s)')
    p.add_argument('--out', default=None, help='YAML to write (default: config/pid_gains.yaml)')
    p.add_argument('--deployment', choices=DEPLOYMENTS, default='paper',
                   help='the loop to tune in (experiments/deployment.py): ros writes the '
                        '`ros:<scenario>` entries the torque_controller node uses')
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from ..config import ConfigError, config_path
    from ..scenarios import load_scenarios
    from ..experiments.tuning import tune_pid, write_pid_gains
    try:
        known = load_scenarios()
    except ConfigError as exc:
        print(f'mr_arm tune-pid: {exc}', file=sys.stderr)
        return 2
    names = list(known) if 'all' in args.scenario else args.scenario
    for name in names:
        if name not in known:
            print(f'mr_arm tune-pid: unknown scenario {name!r}; known: {", ".join(known)}',
                  file=sys.stderr)
            return 2
    out = args.out or str(config_path('pid_gains.yaml'))
    existing = {}
    try:
        with open(out) as fh:
            existing = yaml.safe_load(fh) or {}
    except OSError:
        pass
    from ..experiments import deployment as dep
    cmd = 'mr_arm tune-pid ' + ' '.join(shlex.quote(a)
                                        for a in (argv if argv is not None else sys.argv[1:]))
    results = {}
    for name in names:
        key = dep.pid_key(name, args.deployment)
        print(f'tuning PID on {name}, {args.deployment} deployment (batch {args.batch}, '
              f'{args.rounds} rounds)')
        r = tune_pid(dep.scenario_for(known[name], args.deployment), batch=args.batch,
                     rounds=args.rounds, seed=args.seed, duration_s=args.duration,
                     delays=dep.tuning_delays(args.deployment))
        results[key] = {'command': cmd,
                        'kp_a_per_nm': r.best.kp_a_per_nm, 'ki_a_per_nm_s': r.best.ki_a_per_nm_s,
                         'kd_a_s_per_nm': r.best.kd_a_s_per_nm, 'rmse_nm': r.best_rmse_nm,
                         'evaluated': r.evaluated}
        print(f'  {key}: kp={r.best.kp_a_per_nm:.4g} A/(N*m) ki={r.best.ki_a_per_nm_s:.4g} '
              f'A/(N*m*s) kd={r.best.kd_a_s_per_nm:.4g} A*s/(N*m)  rmse={r.best_rmse_nm:.4f} N*m '
              f'({r.evaluated} sets, {r.wall_s:.1f} s)')
    write_pid_gains(out, results, cmd,
                    existing={k: v for k, v in existing.items() if k not in results})
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
