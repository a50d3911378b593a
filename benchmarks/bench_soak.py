"""Benchmark: the soak over ROS, ten simulated minutes with all four nodes (lockstep).

Prints what the suite's 30 s soak asserts, over ten minutes: no NaN, the adaptive parameters
inside their projections, each process's resident memory from a third of the run to its end
(growth < 5 MB), the recorder losing nothing, the run's flags.

    python benchmarks/bench_soak.py [--minutes 10] [--controller adaptive] [--out DIR]
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from mr_actuator_ros.analysis.bag_loading import load_bag
from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.tools.ros_experiment import run_over_ros


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--minutes', type=float, default=10.0)
    ap.add_argument('--controller', default='adaptive', choices=('adaptive', 'pid'))
    ap.add_argument('--scenario', default='2dof_sine_5hz')
    ap.add_argument('--out', type=Path, default=None)
    args = ap.parse_args(argv)
    out = args.out or Path(tempfile.mkdtemp(prefix='soak_'))
    t0 = time.time()
    s = run_over_ros(args.scenario, args.controller, 60.0 * args.minutes, out, timing='lockstep')
    wall = time.time() - t0
    data = load_bag(out / 'bag')
    finite = bool(np.all(np.isfinite(data.joint_states.effort[:, :2])))   # motor effort: NaN
    inside = True
    ad = load_controller_params(plant='arm').adaptive
    for c in CLUTCHES:
        finite &= bool(np.all(np.isfinite(data.currents[c].value)))
        if args.controller == 'adaptive':
            st = data.states[c]
            v = np.abs(st.col('v_hat', 'position'))
            a = np.stack([st.col(f'alpha_{i}', 'position') for i in range(ad.m + 1)], axis=1)
            finite &= bool(np.all(np.isfinite(v)) and np.all(np.isfinite(a)))
            inside &= bool(np.all((v >= ad.robust.v_hat_min - 1e-9)
                                  & (v <= ad.robust.v_hat_max + 1e-9))
                           and np.all(np.abs(a) <= np.asarray(ad.robust.alpha_abs_max) + 1e-9))
    f = s['flags']
    print(f'soak over ROS ({time.strftime("%Y-%m-%d")}): {args.scenario} {args.controller}, '
          f'{args.minutes:g} simulated min in {wall:.0f} s wall '
          f"({s['lockstep']['real_time_factor']:.2f}x real time); bag {out / 'bag'}")
    print(f"  RMSE {s['rmse_nm']:.4f} N*m; steps {s['lockstep']['steps']}, recorded "
          f"{s['lockstep']['recorded_steps']}; recorder dropped {f['recorder_dropped']}, lost "
          f"{f['recorder_lost_upstream']}; supervisor trips {f['supervisor_trips']}; "
          f"run_ok {s['run_ok']}")
    print(f'  no NaN: {finite}; adaptive parameters inside their projections: {inside}')
    for k, m in sorted(s['memory_mb'].items()):
        print(f"  {k:18s} resident {m['at_third']:7.1f} MB at a third -> {m['at_end']:7.1f} MB at "
              f"the end ({m['growth']:+.1f} MB)")
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
