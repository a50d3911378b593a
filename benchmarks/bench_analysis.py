"""Benchmark: offline analysis against the length of the recording. A recorded bag (by default a
fresh 10 s lockstep run of 2dof_sine_1hz, adaptive) is repeated ``--repeat`` times back to back,
log times and header stamps shifted, into one long bag; then ``mr_arm analyze`` and ``mr_arm
replay`` run on it in child processes. Prints recorded seconds per wall second and each child's
peak RSS.

    python benchmarks/bench_analysis.py [--bag DIR] [--repeat 60] [--keep DIR]
"""
from __future__ import annotations

import argparse
import os
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from mr_actuator_ros.bag.reader import BagReader  # noqa: E402
from mr_actuator_ros.bag.writer import BagWriter  # noqa: E402

STAMP = struct.Struct('<iI')


def long_bag(src: Path, out: Path, repeat: int) -> float:
    """``src`` repeated ``repeat`` times into ``out``; returns its recorded length, s."""
    reader = BagReader(src)
    msgs = list(reader.messages())
    t0, t1 = msgs[0].log_time_ns, msgs[-1].log_time_ns
    span = t1 - t0 + 1_000_000
    writer = BagWriter(out, custom_data=dict((reader.metadata or {}).get('custom_data') or {}))
    stamped = {}
    for name, info in reader.topics.items():
        writer.add_topic(name, info.type, offered_qos_profiles=info.offered_qos_profiles,
                         type_hash=info.type_hash or None, definition=info.definition or None)
        stamped[name] = info.type != 'std_msgs/msg/Float64'     # starts with a Header
    for r in range(repeat):
        shift = r * span
        for m in msgs:
            data = m.data
            if stamped[m.topic] and shift:
                sec, nsec = STAMP.unpack_from(data, 4)
                ns = sec * 1_000_000_000 + nsec + shift
                buf = bytearray(data)
                STAMP.pack_into(buf, 4, *divmod(ns, 1_000_000_000))
                data = bytes(buf)
            writer.write(m.topic, m.log_time_ns + shift, m.publish_time_ns + shift, data,
                         m.sequence)
    writer.close()
    return repeat * span * 1e-9


WRAP = ('import resource, sys\nfrom mr_actuator_ros.cli import main\nrc = main(sys.argv[1:])\n'
        'print("maxrss_kb", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n'
        'sys.exit(rc)\n')


def timed(args: list) -> tuple[float, float]:
    """(wall s, peak RSS MB) of ``mr_arm ARGS`` in a child process of its own."""
    t = time.perf_counter()
    r = subprocess.run([sys.executable, '-c', WRAP] + args, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t
    kb = int(r.stderr.rsplit('maxrss_kb ', 1)[1].split()[0])
    return wall, kb / 1024.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--bag', help='source bag (default: record a 10 s lockstep run)')
    ap.add_argument('--repeat', type=int, default=60, help='copies (60 x 10 s = 10 minutes)')
    ap.add_argument('--keep', help='write the long bag here instead of a temporary folder')
    a = ap.parse_args(argv)
    tmp = Path(tempfile.mkdtemp(prefix='bench_analysis_'))
    src = Path(a.bag) if a.bag else None
    if src is None:
        from mr_actuator_ros.tools.ros_experiment import run_over_ros
        run_over_ros('2dof_sine_1hz', 'adaptive', 10.0, tmp / 'run')
        src = tmp / 'run' / 'bag'
    out = Path(a.keep) if a.keep else tmp / 'long'
    t = time.perf_counter()
    seconds = long_bag(src, out, a.repeat)
    size = sum(f.stat().st_size for f in out.glob('*.mcap'))
    print(f'long bag: {seconds:.0f} recorded s, {size / 1e6:.0f} MB, written in '
          f'{time.perf_counter() - t:.0f} s')
    for name, args in (('analyze', ['analyze', str(out), '--out', str(tmp / 'an')]),
                       ('replay', ['replay', str(out)])):
        wall, rss = timed(args)
        print(f'mr_arm {name}: {wall:.1f} s wall, {seconds / wall:.1f} recorded s per wall s, '
              f'peak RSS {rss:.0f} MB')
    return 0


if __name__ == '__main__':
    sys.exit(main())
