"""\
``mr_arm urdf``: the URDF of the simulated arm and bench, generated from config/plant.yaml.

    mr_arm urdf                   # print the arm's URDF
    mr_arm urdf --bench           # print the bench's
    mr_arm urdf --plant-config F  # from another plant.yaml
    mr_arm urdf --write           # (re)write urdf/mr_arm.urdf and urdf/mr_bench.urdf
    mr_arm urdf --check           # exit 1 if either file differs from plant.yaml's
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mr_actuator_ros.config import config_dir
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.model.urdf import arm_urdf, bench_urdf
from mr_actuator_ros.tools.generated_files import check_files, write_files


def urdf_dir() -> Path:
    """urdf/ beside config/: the checkout's, or the installed share/mr_actuator_ros/urdf."""
    return config_dir().parent / 'urdf'


def generated(plant_config=None) -> dict[str, str]:
    """File name -> URDF text of the arm and the bench."""
    pp = load_plant_params(plant_config)
    return {'mr_arm.urdf': arm_urdf(pp.arm), 'mr_bench.urdf': bench_urdf(pp.bench)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='mr_arm urdf', description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--bench', action='store_true', help="print the bench's URDF")
    ap.add_argument('--plant-config', help='plant.yaml to describe (default: the shipped one)')
    what = ap.add_mutually_exclusive_group()
    what.add_argument('--write', action='store_true', help=f'write the files into {urdf_dir()}')
    what.add_argument('--check', action='store_true', help='exit 1 if the files are stale')
    args = ap.parse_args(argv)
    files = generated(args.plant_config)
    if args.write:
        return write_files(files, urdf_dir())
    if args.check:
        return check_files(files, urdf_dir(), 'mr_arm urdf --write')
    sys.stdout.write(files['mr_bench.urdf' if args.bench else 'mr_arm.urdf'])
    return 0


if __name__ == '__main__':
    sys.exit(main())
