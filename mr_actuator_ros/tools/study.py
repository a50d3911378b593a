"""``mr_arm study``: the ranking as a probability over the unvalidated plant values.

    mr_arm study [--draws 200] [--seed 0] [--config config/study.yaml] [--out out/study]
                 [--workers N | --scheduler tcp://HOST:8786] [--chunk-draws N]

Each draw is calibrated, its PID tuned on it, and both controllers run on every scenario of the
config (experiments/study.py); a chunk of draws runs as one batch, each draw a lane group of
the batched plant. ``--workers 0`` runs in this process; the default is a dask
LocalCluster of this machine's cores; ``--scheduler`` uses an existing dask cluster (its workers
need this package installed). Writes study.json (every draw, the summary, the cost) and
study.png; draw i's result does not depend on the workers or the chunking.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mr_arm study', description=__doc__.split('\n\n')[0])
    p.add_argument('--draws', type=int, default=200, help='Monte Carlo draws (joint plant draws)')
    p.add_argument('--seed', type=int, default=0, help='seed of the draws')
    p.add_argument('--config', default=None, help='study YAML (default: config/study.yaml)')
    p.add_argument('--out', default='out/study', help='output directory')
    where = p.add_mutually_exclusive_group()
    where.add_argument('--workers', type=int, default=None,
                       help='local dask workers (default: the cores; 0: in this process)')
    where.add_argument('--scheduler', default=None,
                       help='address of an existing dask scheduler, e.g. tcp://10.0.0.5:8786')
    p.add_argument('--chunk-draws', type=int, default=None,
                   help='draws per task, run as one batch (default: up to 8, so that every '
                        'worker has a task)')
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from ..config import ConfigError
    from ..experiments.study import load_study_spec, spec_json, study_figure, summarize
    from ..experiments.study_runner import Progress, SchedulerUnreachable, run_chunks
    from ..model import load_plant_params
    if (args.draws < 1 or (args.chunk_draws is not None and args.chunk_draws < 1) or args.seed < 0
            or (args.workers is not None and args.workers < 0)):
        print('mr_arm study: --draws and --chunk-draws must be >= 1, --seed and --workers >= 0',
              file=sys.stderr)
        return 2
    try:
        spec = load_study_spec(args.config)
    except ConfigError as exc:
        print(f'mr_arm study: {exc}', file=sys.stderr)
        return 2
    if args.workers != 0:
        try:
            import distributed  # noqa: F401
        except ImportError:
            print('mr_arm study: dask.distributed is not installed (requirements.txt); '
                  '--workers 0 runs in this process', file=sys.stderr)
            return 2
    t0 = time.perf_counter()
    try:
        draws = run_chunks(spec, args.seed, args.draws, chunk_draws=args.chunk_draws,
                           workers=args.workers, scheduler=args.scheduler,
                           pp0=load_plant_params(), progress=Progress(args.draws))
    except SchedulerUnreachable as exc:
        print(f'mr_arm study: {exc}', file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    arm_s = sum(d['arm_s'] for d in draws)
    result = {'seed': args.seed, 'spec': spec_json(spec), 'summary': summarize(draws, spec),
              'cost': {'wall_s': wall, 'arm_s': arm_s, 'arm_s_per_wall_s': arm_s / wall,
                       'arm_s_per_draw': arm_s / len(draws),
                       'draw_wall_s_mean': sum(d['wall_s'] for d in draws) / len(draws),
                       'where': args.scheduler or (f'{args.workers} local workers'
                                                   if args.workers else 'in process'
                                                   if args.workers == 0 else 'local cores')},
              'draws': draws}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'study.json').write_text(json.dumps(result, indent=1))
    study_figure(out / 'study.png', result)
    for name, s in result['summary'].items():
        lo, hi = s['p_interval_95']
        top = ', '.join(f'{k} {v:+.2f}' for k, v in list(s['spearman_ratio'].items())[:3])
        print(f'{name}: P(adaptive < PID) = {s["p_adaptive_better"]:.3f} [{lo:.3f}, {hi:.3f}] '
              f'over {s["draws"]} draws; ratio median {s["ratio_quantiles"]["q50"]:.3f} '
              f'(5-95 %: {s["ratio_quantiles"]["q05"]:.3f}-{s["ratio_quantiles"]["q95"]:.3f}); '
              f'rank correlation: {top}; runs flagged (supervisor trip, clutch at its limit): '
              f'adaptive {s["adaptive_runs_flagged"]}, PID {s["pid_runs_flagged"]}')
    c = result['cost']
    print(f'cost: {c["arm_s_per_draw"]:.0f} arm-s per draw, {c["arm_s_per_wall_s"]:.0f} arm-s '
          f'per wall-s, {wall:.0f} s ({c["where"]}); wrote {out / "study.json"}, '
          f'{out / "study.png"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
