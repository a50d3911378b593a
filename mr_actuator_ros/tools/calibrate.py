"""``mr_arm calibrate --plant {arm,bench} --out FILE.yaml``: the calibration a lab runs once
before sensorless control (experiments/calibrate.py): demagnetise, zero the Hall sensors, ramp
each clutch against its load cell and fit its yield-stress curve. Writes the calibration YAML
that ``mr_arm experiment --calibration FILE`` and the torque_controller's ``calibration_file``
parameter load, and prints the calibration's torque error against the plant's true fluid and a
held-out fluid (config/plant.yaml fluid.held_out), calibrated and not.

    mr_arm calibrate --plant arm --out calib_arm.yaml [--seed 0] [--ramp-s 20] [--json F]
        [--over-ros]

``--over-ros`` runs it through the torque_controller's ~/calibrate action instead (arm_sim and
the controller as processes, lockstep, from step 0: the same file as offline for the seed).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..control.calibration_procedure import OP_TORQUE_NM   # the scenarios' mean clutch torque, N*m


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mr_arm calibrate', description=__doc__.split('\n\n')[0])
    p.add_argument('--plant', choices=('arm', 'bench'), required=True)
    p.add_argument('--out', required=True, help='calibration YAML to write (not overwritten)')
    p.add_argument('--seed', type=int, default=0, help='sensor noise seed')
    p.add_argument('--ramp-s', type=float, default=20.0, help='0 -> limit -> 0 ramp per clutch, s')
    p.add_argument('--op-torque', type=float, default=None,
                   help='operating torque of the report, N*m (default: the scenarios\')')
    p.add_argument('--json', default=None, help='write the report here')
    p.add_argument('--over-ros', action='store_true',
                   help='through the torque_controller\'s ~/calibrate action (arm only)')
    return p


def report(cal, plant: str, op_torque_nm: float) -> dict:
    from ..experiments.calibrate import evaluate, held_out_fluid
    from ..model import load_plant_params
    pp = load_plant_params()
    clutches = pp.arm.clutches if plant == 'arm' else [pp.bench.clutch]
    out = {}
    for c in clutches:
        cc = cal.clutches[c.name]
        ho = held_out_fluid(c, pp)
        out[c.name] = {'hall_zero_t': cc.hall_zero_t, 'b_fit_max_t': cc.b_fit_max_t,
                       **{k: v for k, v in cc.figures.items()},
                       'calibrated': evaluate(cc, c, op_torque_nm),
                       'uncalibrated': evaluate(None, c, op_torque_nm),
                       'calibrated_held_out': evaluate(cc, c, op_torque_nm, ho),
                       'uncalibrated_held_out': evaluate(None, c, op_torque_nm, ho)}
    return {'plant': plant, 'held_out': pp.fluid_held_out, 'clutches': out}


def residual_table(cal) -> str:
    """The fit's residuals from the samples alone (what the torque_controller's calibrate action
    reports too): per clutch, RMS over the ramp's field range and near the operating field, N*m."""
    lines = ['fit residual from the samples (N*m; RMS over the field range | near the operating '
             'field)', f'{"clutch":<11} {"Hall zero mT":>12} {"range":>9} {"op. field T":>11} '
             f'{"near it":>9}']
    for name, c in cal.clutches.items():
        f = c.figures
        lines.append(f'{name:<11} {1e3 * c.hall_zero_t:12.3f} {f["fit_residual_nm"]:9.4f} '
                     f'{f.get("op_field_t", float("nan")):11.4f} '
                     f'{f.get("op_residual_nm", float("nan")):9.4f}')
    return '\n'.join(lines)


def _over_ros(args, out: Path, op: float) -> int:
    from ..control.calibration import load_calibration
    from .ros_experiment import calibrate_over_ros
    if args.plant != 'arm' or args.op_torque is not None:
        print('mr_arm calibrate: --over-ros calibrates the arm (arm_sim) at the scenarios\' '
              'operating torque', file=sys.stderr)
        return 2
    try:
        res = calibrate_over_ros(out, seed=args.seed, ramp_s=args.ramp_s)
    except (ValueError, RuntimeError, TimeoutError) as exc:
        print(f'mr_arm calibrate: {exc}', file=sys.stderr)
        return 2
    print(f"wrote {res['file']} (sha256 {res['sha256']}) through the ~/calibrate action")
    print(residual_table(load_calibration(out, 'arm')))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + '\n')
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from ..experiments.calibrate import calibrate
    out = Path(args.out)
    if out.exists():
        print(f'mr_arm calibrate: {out} exists (not overwritten)', file=sys.stderr)
        return 2
    op = args.op_torque if args.op_torque is not None else OP_TORQUE_NM[args.plant]
    if args.over_ros:
        return _over_ros(args, out, op)
    try:
        cal = calibrate(args.plant, seed=args.seed, ramp_s=args.ramp_s, op_torque_nm=op)
    except ValueError as exc:
        print(f'mr_arm calibrate: {exc}', file=sys.stderr)
        return 2
    rep = report(cal, args.plant, op)
    out.parent.mkdir(parents=True, exist_ok=True)
    cal.save(out)
    print(f'wrote {out}')
    print(residual_table(cal))
    print(f'torque error of the controller\'s curve against the true fluid (N*m; RMS over the '
          f'field range | at {op:g} N*m), held-out fluid: {rep["held_out"]["name"]}')
    print(f'{"clutch":<11} {"Hall zero mT":>12} {"calibrated":>19} {"uncalibrated":>19} '
          f'{"cal., held out":>19} {"uncal., held out":>19}')
    for name, r in rep['clutches'].items():
        cells = [f'{r[k]["rms_error_nm"]:8.4f} | {r[k]["op_error_nm"]:+8.4f}'
                 for k in ('calibrated', 'uncalibrated', 'calibrated_held_out',
                           'uncalibrated_held_out')]
        print(f'{name:<11} {1e3 * r["hall_zero_t"]:12.3f} ' + ' '.join(f'{c:>19}' for c in cells))
    if args.json:
        Path(args.json).write_text(json.dumps(rep, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
