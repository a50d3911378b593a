"""``mr_arm bag``: bag utilities.

    mr_arm bag info DIR [--json]        files, duration, topics with type/count/QoS, cut files
    mr_arm bag repair DIR [--backup] [--force]   rebuild the summary of cut MCAP files and
                                                 metadata.yaml
"""
from __future__ import annotations

import argparse
import json
import sys

from mr_actuator_ros.bag.reader import BagError, bag_info
from mr_actuator_ros.bag.repair import repair_bag


def _info(args: argparse.Namespace) -> int:
    info = bag_info(args.bag)
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"bag:        {info['path']}")
    print(f"storage:    {info['storage']}  files: {', '.join(info['files'])}")
    if info['metadata_yaml']:
        print(f"metadata:   version {info['version']}, ros_distro {info['ros_distro']}, "
              f"duration {info['duration_s']:.3f} s, "
              f"{'matches' if info['metadata_matches_files'] else 'DIFFERS FROM'} the files")
    else:
        print('metadata:   no metadata.yaml (run `mr_arm bag repair`)')
    if info['cut_files']:
        print(f"CUT FILES:  {', '.join(info['cut_files'])} (no summary: run `mr_arm bag repair`)")
    print(f"messages:   {info['message_count']}")
    width = max((len(n) for n in info['topics']), default=10)
    for name, t in info['topics'].items():
        qos = t['qos'][0] if t['qos'] else {}
        q = f"{qos.get('reliability', '?')}/{qos.get('durability', '?')}" if qos else 'no qos'
        print(f"  {name:<{width}}  {t['count']:>9}  {t['type']}  ({q})")
    return 0


def _repair(args: argparse.Namespace) -> int:
    rep = repair_bag(args.bag, backup=args.backup, force=args.force)
    print(rep.summary())
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='mr_arm bag', description='bag utilities')
    sub = ap.add_subparsers(dest='cmd', required=True)
    p = sub.add_parser('info', help='what a bag holds')
    p.add_argument('bag', help='bag directory (or .mcap/.db3 file)')
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(func=_info)
    p = sub.add_parser('repair', help='rebuild summaries and metadata.yaml of a killed bag')
    p.add_argument('bag', help='bag directory')
    p.add_argument('--backup', action='store_true',
                   help='keep each damaged file as <file>.orig (hard link)')
    p.add_argument('--force', action='store_true',
                   help='repair even if a file changed in the last 5 s (still recording?)')
    p.set_defaults(func=_repair)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (BagError, OSError, ValueError, RuntimeError) as exc:
        print(f'mr_arm bag {args.cmd}: {exc}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    sys.exit(main())
