"""``mr_arm characterize --out DIR [--config PATH] [--clutch NAME] [--freqs F ...]``

Current sweeps of one clutch of the simulated plant (blocked, motor turning) at several
frequencies; writes DIR/hysteresis.png (current->field and current->torque loops) and
DIR/hysteresis.json (per frequency: freq_hz, loop_area [A*N*m], remanent_field_t [T],
coercive_current_a [A], peak_torque_nm [N*m], ...). See experiments/characterize.py.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..config import ConfigError


def build_parser() -> argparse.ArgumentParser:
    from ..experiments.characterize import CLUTCH_CHOICES, DEFAULT_FREQS_HZ
    p = argparse.ArgumentParser(prog='mr_arm characterize', description=__doc__.split('\n\n')[1])
    p.add_argument('--out', required=True, help='output directory (created if missing)')
    p.add_argument('--config', default=None,
                   help='plant YAML (default: the shipped config/plant.yaml)')
    p.add_argument('--clutch', default='joint1_pos', choices=CLUTCH_CHOICES,
                   help='which clutch to sweep (default joint1_pos; bench = the 75 N*m clutch)')
    p.add_argument('--freqs', type=float, nargs='+', default=list(DEFAULT_FREQS_HZ),
                   help='sweep frequencies in Hz (default %(default)s)')
    p.add_argument('--cycles', type=int, default=3,
                   help='cycles per frequency (last one analysed)')
    p.add_argument('--seed', type=int, default=0, help='sensor-noise seed')
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from ..experiments.characterize import characterize, plot_loops
    from ..model import load_plant_params
    if args.cycles < 2:
        print('mr_arm characterize: --cycles must be >= 2 (the first cycle has the virgin curve)',
              file=sys.stderr)
        return 2
    if any(not f > 0 for f in args.freqs):
        print('mr_arm characterize: --freqs must be > 0', file=sys.stderr)
        return 2
    try:
        params = load_plant_params(args.config)
    except ConfigError as exc:
        print(f'mr_arm characterize: {exc}', file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, sweeps = characterize(params, args.clutch, sorted(args.freqs), args.cycles, args.seed)
    plot_loops(sweeps, out / 'hysteresis.png',
               f'clutch {args.clutch}: bipolar current sweeps, output blocked')
    (out / 'hysteresis.json').write_text(json.dumps(results, indent=2) + '\n')
    for r in results:
        print(f"{r['freq_hz']:6.2f} Hz  loop area {r['loop_area']:7.3f} A*N*m  "
              f"B_r {r['remanent_field_t'] * 1e3:6.1f} mT  i_c {r['coercive_current_a']:.3f} A  "
              f"peak {r['peak_torque_nm']:6.2f} N*m (capacity {r['capacity_nm']:.2f})")
    print(f'wrote {out / "hysteresis.png"} and {out / "hysteresis.json"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
