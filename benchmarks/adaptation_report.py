"""The adaptation report (issue 35): a calibrated scenario run long, the adapted parameters of
eq. 15-16 per clutch over time beside the tracking error, for the variants that tell what the
parameters' walk follows (mr_actuator_ros/experiments/adaptation.py). Not a test.

Writes OUT/<scenario>_<variant>_<law>.json per run, OUT/<scenario>_<law>.png (every variant of
the scenario overlaid) and OUT/summary.json; prints a table (short window, long window, after
the settling rule, the parameters at the end). Default: the four variants as_made, true_curve,
no_noise, true_curve_no_noise (narrow_loop with --variant narrow_loop).

    python benchmarks/adaptation_report.py [--scenario 2dof_sine_5hz ...] [--variant as_made ...]
        [--law default|paper|sigma ...] [--sigma-per-s 0.1] [--duration 180] [--window 10]
        [--seed 0] [--out out/adaptation_report] [--no-pid]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

from mr_actuator_ros.experiments.adaptation import (LAWS, VARIANTS,  # noqa: E402
                                                    adaptation_figure, adaptation_run)

SCENARIOS = ('2dof_sine_1hz', '2dof_sine_5hz', '1dof_multisine')


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--scenario', action='append', choices=SCENARIOS + ('1dof_multisine_250hz',))
    p.add_argument('--variant', action='append', choices=VARIANTS)
    p.add_argument('--law', action='append', choices=LAWS)
    p.add_argument('--sigma-per-s', type=float, default=0.1,
                   help='law sigma: the sigma-modification leakage (1/s)')
    p.add_argument('--duration', type=float, default=180.0, help='run length (s)')
    p.add_argument('--window', type=float, default=10.0, help='window of the figures (s)')
    p.add_argument('--threshold', type=float, default=0.01,
                   help='settling rule: normalised parameter change per window below this')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--out', default='out/adaptation_report')
    p.add_argument('--no-pid', action='store_true', help='skip the PID runs beside')
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = []
    print(f'{"scenario":<15} {"variant":<20} {"law":<8} {"short":>7} {"long":>7} {"PIDlong":>7} '
          f'{"ratio":>6} {"settled":>7}  final v_hat / alpha (first clutch)')
    for name in a.scenario or SCENARIOS:
        for law in a.law or ['default']:
            runs = []
            for variant in a.variant or VARIANTS[:4]:      # narrow_loop when asked
                t0 = time.perf_counter()
                r = adaptation_run(name, variant, law, sigma_per_s=a.sigma_per_s,
                                   duration_s=a.duration, window_s=a.window, seed=a.seed,
                                   threshold=a.threshold, with_pid=not a.no_pid,
                                   keep_series=True)
                r['wall_s'] = time.perf_counter() - t0
                runs.append(r)
                body = {k: v for k, v in r.items() if k != '_series'}
                path = out / f'{name}_{variant}_{law}.json'
                path.write_text(json.dumps(body, indent=1) + '\n')
                summary.append(body)
                c0 = r['clutches'][0]
                lg, st = r['long'], r['settle_rule']['settled_at_s']
                print(f'{name:<15} {variant:<20} {law:<8} {r["short"]["adaptive_rmse_nm"]:7.4f} '
                      f'{lg["adaptive_rmse_nm"]:7.4f} {lg.get("pid_rmse_nm", float("nan")):7.4f} '
                      f'{lg.get("ratio", float("nan")):6.3f} '
                      f'{"-" if st is None else format(st, ".0f"):>7}  '
                      f'{r["final"]["v_hat_mean"][c0]:.5f} / '
                      + ', '.join(f'{x:.1f}' for x in r['final']['alpha_mean'][c0]), flush=True)
            f = adaptation_figure(out / f'{name}_{law}.png', runs,
                                  f'{name}, law {law}: adapted parameters and errors, '
                                  f'{a.duration:g} s, seed {a.seed}')
            print(f'wrote {f}')
    (out / 'summary.json').write_text(json.dumps(summary, indent=1) + '\n')
    print(f'wrote {out / "summary.json"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
