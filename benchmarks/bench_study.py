"""Benchmark of `mr_arm study` (issue 24): arm-seconds per wall second of the study on this
machine, in one process and on a dask LocalCluster of 2 workers, against the batch plant's own
rate (1024 free arms stepped together, one thread), in one invocation. Not a test.

The floor, in the same invocation: draws run one at a time (a chunk of one draw: the study as
it was before lane groups). Then chunks of draws run as one batch, in one process and on 2
workers. Prints the cost of one draw (calibrations + tuning + runs, in arm-seconds and wall
seconds), the 2-worker speed-up over one process (target >= 1.7x), and the projected wall time
of a 1,000-draw study here and on N workers.

    python benchmarks/bench_study.py [--draws 16] [--floor-draws 3] [--chunk-draws 8]
    python benchmarks/bench_study.py --sizes 1,2,4,8,16     # the rate by chunk size
"""
from __future__ import annotations

import argparse
import datetime
import os
import resource
import sys
import time

os.environ.setdefault('NUMBA_NUM_THREADS', '1')
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

import numpy as np  # noqa: E402

from mr_actuator_ros.experiments.study import load_study_spec, run_chunk  # noqa: E402
from mr_actuator_ros.experiments.study_runner import (CHUNK_DRAWS_MAX, local_cluster,  # noqa: E402
                                                      run_chunks)
from mr_actuator_ros.model import ArmPlant, load_plant_params  # noqa: E402


def batch_plant_rate(n=1024, steps=400) -> float:
    """arm-s per wall-s of n free arms stepped together (benchmarks/bench_plant.py's case)."""
    pp = load_plant_params()
    plant = ArmPlant(pp.arm, n=n, seed=0, mode='free')
    cmd = np.random.default_rng(0).uniform(0.5, 2.5, (n, 3))
    plant.step(cmd)
    t0 = time.perf_counter()
    for _ in range(steps):
        plant.step(cmd)
        plant.measure()
        plant.truth()
    return n * steps * pp.arm.dt_s / (time.perf_counter() - t0)


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _strip(draws):
    return [{k: v for k, v in d.items() if k != 'wall_s'} for d in draws]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--draws', type=int, default=16,
                    help='draws of the batched cases (2 chunks of --chunk-draws)')
    ap.add_argument('--floor-draws', type=int, default=3,
                    help='draws of the floor: one at a time, as before lane groups')
    ap.add_argument('--chunk-draws', type=int, default=CHUNK_DRAWS_MAX)
    ap.add_argument('--config', default=None, help='study YAML (default: config/study.yaml)')
    ap.add_argument('--sizes', default=None,
                    help='only the rate of one chunk of each size, e.g. 1,2,4,8,16')
    args = ap.parse_args(argv)
    if min(args.draws, args.floor_draws, args.chunk_draws) < 1:
        ap.error('--draws, --floor-draws and --chunk-draws must be >= 1')
    spec = load_study_spec(args.config)
    pp0 = load_plant_params()
    print(f'study benchmark {datetime.date.today()}: {os.cpu_count()} cores, '
          f'scenarios {", ".join(spec.scenarios)}, tuner {spec.tuning_batch} sets x '
          f'{spec.tuning_rounds + 1} evaluations')
    run_chunk(spec, 999, [0, 1], pp0)                 # compile the kernels (numba cache)
    plant_rate = batch_plant_rate()
    print(f'  batch plant, 1024 free arms, one thread: {plant_rate:7.0f} arm-s per wall-s')

    def rate(label, draws, wall):
        a = sum(d['arm_s'] for d in draws)
        print(f'  {label}: {len(draws)} draws in {wall:6.1f} s: {a / wall:7.1f} arm-s per '
              f'wall-s ({a / wall / plant_rate:.1%} of the batch plant), '
              f'{wall / len(draws):.1f} s per draw', flush=True)
        return a / wall

    if args.sizes:
        for g in (int(x) for x in args.sizes.split(',')):
            t0 = time.perf_counter()
            rate(f'one chunk of {g:2d} draws', run_chunk(spec, 0, list(range(g)), pp0),
                 time.perf_counter() - t0)
        print(f'  peak resident memory: {peak_rss_mb():.0f} MB')
        return 0

    t0 = time.perf_counter()
    floor = run_chunks(spec, 0, args.floor_draws, chunk_draws=1, workers=0, pp0=pp0)
    r0 = rate('floor, one process, one draw at a time', floor, time.perf_counter() - t0)
    t0 = time.perf_counter()
    one = run_chunks(spec, 0, args.draws, chunk_draws=args.chunk_draws, workers=0, pp0=pp0)
    w1 = time.perf_counter() - t0
    r1 = rate(f'one process, chunks of {args.chunk_draws} draws', one, w1)
    print(f'    peak resident memory of this process so far: {peak_rss_mb():.0f} MB')
    print(f'    {r1 / r0:.2f}x the floor; the floor\'s draws the same numbers: '
          f'{_strip(floor) == _strip(one[:args.floor_draws])}')

    client, cluster = local_cluster(2)
    try:
        client.run(run_chunk, spec, 998, [0, 1], pp0)     # every worker loads its kernels
        t0 = time.perf_counter()
        two = run_chunks(spec, 0, args.draws, chunk_draws=args.chunk_draws, client=client,
                         pp0=pp0)
        w2 = time.perf_counter() - t0
    finally:
        client.close()
        cluster.close()
    same = _strip(one) == _strip(two)
    r2 = rate(f'2 workers, chunks of {args.chunk_draws} draws', two, w2)
    speedup = r2 / r1
    print(f'    {speedup:.2f}x one process (target >= 1.7x: '
          f'{"met" if speedup >= 1.7 else "NOT met"}); same numbers: {same}')
    arm_s = sum(d['arm_s'] for d in one) / len(one)
    per_draw_s = w1 / args.draws
    print(f'  one draw: {arm_s:.0f} arm-s (2-DOF arm and 1-DOF bench seconds, lanes x '
          f'duration), {per_draw_s:.1f} s on one core in a chunk, '
          f'{sum(d["wall_s"] for d in floor) / len(floor):.1f} s alone')
    eff = speedup / 2
    print(f'  1,000 draws: {1000 * per_draw_s / 3600:.1f} h in one process, '
          f'{1000 * w2 / args.draws / 3600:.1f} h on 2 local workers; on N workers of this '
          f'speed ~{1000 * per_draw_s / 3600:.1f} h / (N x {eff:.2f}), the 2-worker efficiency '
          f'(e.g. {1000 * per_draw_s / (32 * eff) / 60:.0f} min on 32)')
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
