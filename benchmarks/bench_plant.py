"""Benchmark of the simulated plant: simulated seconds per wall second (not a test).

2-DOF arm stepped at 1 kHz with its internal integration (substeps from config/plant.yaml),
single arm (n=1, step + measure + truth per sample, as a closed loop or the ROS node uses it)
and batches (many independent arms stepped together: arm-seconds per wall second). One thread.
Targets (issue 2): n=1 >= 20x real time; batch >= 500 arm-s per wall-s.

``--baseline-tree DIR`` also measures another checkout (e.g. ``git worktree add /tmp/wt_base
<commit>``) in the same invocation: children on either tree, alternating (benchmarks/_ab.py),
each case's medians and their ratio.

    python benchmarks/bench_plant.py [--seconds S] [--baseline-tree DIR [--rounds 3]]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault('NUMBA_NUM_THREADS', '1')
if '--child' not in sys.argv:       # a child imports from the tree its PYTHONPATH names
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

import numpy as np  # noqa: E402

from mr_actuator_ros.model import ArmPlant, BenchPlant, load_plant_params  # noqa: E402


def run(plant, n, n_steps, nc=3):
    rng = np.random.default_rng(0)
    base = rng.uniform(0.5, 2.5, (n, nc))
    cmd = base.copy()
    plant.step(cmd)  # compile / warm up
    t0 = time.perf_counter()
    for k in range(n_steps):
        s = np.sin(2 * np.pi * 5.0 * k * plant.dt_s)
        cmd[:, 0] = base[:, 0] + 0.4 * s
        if nc > 1:
            cmd[:, 1] = base[:, 1] - 0.4 * s
        plant.step(cmd)
        plant.measure()
        plant.truth()
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seconds', type=float, default=2.0,
                    help='wall seconds budget per case (approx)')
    ap.add_argument('--baseline-tree', help='also measure this checkout, alternating')
    ap.add_argument('--rounds', type=int, default=3, help='A B rounds with --baseline-tree')
    ap.add_argument('--child', action='store_true', help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.baseline_tree:
        from _ab import compare
        print('plant benchmark, A/B (x real time for n=1, arm-s per wall-s for batches):')
        med = compare(os.path.abspath(__file__), ['--seconds', str(args.seconds)],
                      args.baseline_tree, args.rounds, 'simulated s per wall s',
                      higher_is_better=True)
        single = min(a for case, (a, _) in med.items()
                     if case.startswith('arm') and case.endswith(' n=1'))
        print(f'single arm (A, the slower mode): {single:.1f}x real time')
        return 0
    params = load_plant_params()
    arm = params.arm
    print(f'plant benchmark: arm dt {arm.dt_s * 1e3:g} ms, {arm.substeps} substeps '
          f'({arm.substep_s * 1e6:g} us), bench dt {params.bench.dt_s * 1e3:g} ms')
    rows = []
    for mode in ('blocked', 'free'):
        for n in (1, 256, 1024):
            plant = ArmPlant(arm, n=n, seed=0, mode=mode)
            probe = max(20, int(200 / n))
            w = run(plant, n, probe)
            steps = max(50, int(args.seconds / max(w / probe, 1e-9)))
            w = run(ArmPlant(arm, n=n, seed=0, mode=mode), n, steps)
            rate = n * steps * arm.dt_s / w
            rows.append((f'arm {mode}', n, rate))
            label = 'x real time' if n == 1 else 'arm-s per wall-s'
            if args.child:
                continue
            print(f'  arm  {mode:8s} n={n:5d}: {rate:9.1f} {label}  '
                  f'({w / steps * 1e6:.1f} us/step)')
    b = BenchPlant(params.bench, n=1, seed=0)
    steps = 2000
    w = run(b, 1, steps, nc=1)
    if args.child:
        figs = {f'{m} n={n}': r for m, n, r in rows}
        figs['bench blocked n=1'] = steps * b.dt_s / w
        print(json.dumps(figs))
        return 0
    print(f'  bench blocked  n=    1: {steps * b.dt_s / w:9.1f} x real time (250 Hz)')
    single = min(r for m, n, r in rows if n == 1)
    batch = max(r for m, n, r in rows if n > 1 and m == 'arm free')
    batch_b = max(r for m, n, r in rows if n > 1 and m == 'arm blocked')
    ok = single >= 20 and min(batch, batch_b) >= 500
    print(f'targets: single >= 20x ({single:.0f}x), batch >= 500 arm-s/s '
          f'(blocked {batch_b:.0f}, free {batch:.0f}): {"OK" if ok else "NOT MET"}')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
