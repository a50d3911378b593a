"""Profile of one step of each node: where each process's CPU goes, per callback and per kind
of work, in µs per 1 kHz step (issue 9, item 1).

Starts arm_sim, torque_controller, torque_reference and bag_recorder (realtime, the shipped
defaults) over DDS on a domain of their own, then samples each process in turn with py-spy
(``py-spy record --nonblocking -f raw``: one stack per sample of a thread running Python; a
thread waiting in the executor or in a blocking call is not sampled) while measuring the
process's CPU time from /proc. Per process it prints:

- per callback (the package frame the executor called: a timer or subscription callback), the
  CPU µs per step;
- per kind of work: publishing (``Publisher.publish`` and below), taking messages, building
  message objects (generated ``*/msg/_*.py`` code), the core (``model``/``control``/``timing``),
  MCAP writing (``bag/writer.py``), the executor's own Python (waits excluded), other;
- the CPU of the threads py-spy does not see (the DDS middleware's threads).

Each Python thread's samples are scaled to that thread's own CPU time from /proc (py-spy counts a
runnable thread waiting for a core as running).

The samples are statistical: at 500 Hz over 8 s a figure under ~20 µs per step is noise.
py-spy is a profiler, not a dependency: ``pip install py-spy==0.4.1`` into the venv.

    python benchmarks/profile_nodes.py [--seconds 8] [--rate 500] [--controller adaptive|pid]
                                       [--json out.json]
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

from mr_actuator_ros.experiments.processes import ProcessSet  # noqa: E402

CLK = os.sysconf('SC_CLK_TCK')
NODES = ('arm_sim', 'torque_controller', 'torque_reference', 'bag_recorder')
KINDS = ('publish', 'take', 'message objects', 'core', 'mcap writing', 'executor', 'other')


def cpu_seconds(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def parse_frame(frame: str) -> tuple[str, str]:
    """'func (path/file.py:12)' -> ('func', 'path/file.py')."""
    func, _, rest = frame.partition(' (')
    return func, rest.rsplit(':', 1)[0]


def _outer(path: str) -> bool:
    return 'rclpy/' in path or path.endswith('threading.py') or path.endswith('nodes/common.py')


def _package(path: str) -> bool:
    return 'mr_actuator_ros/' in path and not path.endswith('nodes/common.py')


def _short(func: str, path: str) -> str:
    return f'{func} ({path.split("mr_actuator_ros/", 1)[1]})'


def callback_of(frames: list[tuple[str, str]]) -> tuple[str, int]:
    """The package function the executor (or a thread's run loop) called -- a timer or
    subscription callback -- and its index; without one (a node's own loop, e.g. the
    recorder's poll), the first package frame below the node's ``main``; (label, -1) for time
    in the executor itself."""
    for i in range(1, len(frames)):
        if _outer(frames[i - 1][1]) and _package(frames[i][1]):
            return _short(*frames[i]), i
    for i in range(1, len(frames)):
        if frames[i - 1][0] == 'main' and _package(frames[i - 1][1]) and _package(frames[i][1]):
            return _short(*frames[i]), i
    if any(_outer(p) for _, p in frames):
        return '[executor: wait, dispatch]', -1
    return '[' + (frames[-1][0] if frames else '?') + ']', -1


def kind_of(frames: list[tuple[str, str]], cb_index: int) -> str:
    if cb_index < 0:
        return 'executor'
    frames = frames[cb_index:]
    for func, path in frames:
        if func == 'publish' and path.endswith('rclpy/publisher.py'):
            return 'publish'
        if func in ('take_message', '_take_subscription'):
            return 'take'
    for _func, path in frames:
        if 'bag/writer.py' in path:
            return 'mcap writing'
    for _func, path in frames:
        if '/msg/_' in path:
            return 'message objects'
    for _func, path in frames:
        if any(f'mr_actuator_ros/{p}/' in path for p in ('model', 'control', 'timing')):
            return 'core'
    return 'other'


def thread_cpu(pid: int) -> dict[int, float]:
    """CPU seconds (utime + stime) of each thread of ``pid``."""
    out = {}
    for tid in os.listdir(f'/proc/{pid}/task'):
        try:
            with open(f'/proc/{pid}/task/{tid}/stat') as f:
                fields = f.read().rsplit(')', 1)[1].split()
        except FileNotFoundError:
            continue
        out[int(tid)] = (int(fields[11]) + int(fields[12])) / CLK
    return out


def profile(pid: int, seconds: float, rate: int, out: str) -> dict:
    """Sample ``pid`` for ``seconds``; returns CPU seconds per callback and per kind of work,
    of the sampled (Python) threads and of the others, and the wall time.

    py-spy counts a thread that is runnable but waiting for a core as running, so its raw
    counts over-state busy threads on a loaded machine. Each Python thread's samples are
    therefore scaled to that thread's CPU time from /proc over the same window."""
    c0, t0 = thread_cpu(pid), time.monotonic()
    subprocess.run([shutil.which('py-spy') or 'py-spy', 'record', '--nonblocking', '--threads',
                    '--gil', '-r', str(rate), '-d', str(int(seconds)), '-f', 'raw', '-o', out,
                    '-p', str(pid)], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    c1, wall = thread_cpu(pid), time.monotonic() - t0
    cpu = {t: c1[t] - c0.get(t, 0.0) for t in c1}
    stacks = collections.defaultdict(list)            # tid -> [(frames, count)]
    with open(out) as f:
        for line in f:
            stack, _, count = line.rstrip('\n').rpartition(' ')
            if not count.isdigit() or not stack.startswith('thread ('):
                continue                      # a frame's text with a line break in it
            head, _, rest = stack.partition(';')
            tid = int(head.split('(', 1)[1].split(')', 1)[0])
            stacks[tid].append(([parse_frame(x) for x in rest.split(';')], int(count)))
    by_cb, by_kind = collections.Counter(), collections.Counter()
    for tid, rows in stacks.items():
        weight = cpu.get(tid, 0.0) / max(1, sum(n for _, n in rows))
        for frames, n in rows:
            label, i = callback_of(frames)
            by_cb[label] += n * weight
            by_kind[kind_of(frames, i)] += n * weight
    python_s = sum(cpu.get(t, 0.0) for t in stacks)
    return {'callbacks': by_cb, 'kinds': by_kind, 'python_threads_s': python_s,
            'other_threads_s': sum(cpu.values()) - python_s, 'cpu_s': sum(cpu.values()),
            'wall_s': wall}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seconds', type=float, default=8.0, help='sampled window per node, s')
    ap.add_argument('--rate', type=int, default=500, help='py-spy samples per second')
    ap.add_argument('--scenario', default='2dof_sine_5hz')
    ap.add_argument('--controller', default='adaptive', choices=('adaptive', 'pid'))
    ap.add_argument('--top', type=int, default=6, help='callbacks listed per node')
    ap.add_argument('--json', help='write the figures to this file')
    args = ap.parse_args(argv)
    if shutil.which('py-spy') is None:
        print('py-spy not found: pip install py-spy==0.4.1', file=sys.stderr)
        return 2
    tmp = tempfile.mkdtemp(prefix='profile_nodes_')
    result = {}
    with ProcessSet(log_dir=os.path.join(tmp, 'logs')) as procs:
        procs.start('arm_sim')
        procs.start('torque_controller', params={'mode': args.controller,
                                                 'pid_scenario': f'ros:{args.scenario}'})
        procs.start('bag_recorder', params={'output': os.path.join(tmp, 'bag')})
        procs.start('torque_reference', params={'scenario': args.scenario})
        time.sleep(8.0)                       # discovery, warm-up, the recorder's subscriptions
        for name in NODES:
            r = profile(procs.procs[name].pid, args.seconds, args.rate,
                        os.path.join(tmp, f'{name}.raw'))
            us = 1e6 / (1000.0 * r['wall_s'])       # µs per 1 kHz step, per CPU second
            result[name] = {
                'cpu_share_of_one_core': r['cpu_s'] / r['wall_s'],
                'cpu_us_per_step': r['cpu_s'] * us,
                'python_threads_us_per_step': r['python_threads_s'] * us,
                'other_threads_us_per_step': r['other_threads_s'] * us,
                'callbacks_us_per_step': {k: v * us for k, v in r['callbacks'].most_common()},
                'kinds_us_per_step': {k: r['kinds'].get(k, 0.0) * us for k in KINDS}}
            f = result[name]
            print(f"\n{name}: {100 * f['cpu_share_of_one_core']:.1f} % of a core = "
                  f"{f['cpu_us_per_step']:.0f} µs per step: Python threads "
                  f"{f['python_threads_us_per_step']:.0f}, middleware (DDS) threads "
                  f"{f['other_threads_us_per_step']:.0f}")
            for cb, v in list(f['callbacks_us_per_step'].items())[:args.top]:
                print(f'  {v:6.0f} µs  {cb}')
            print('  by kind: ' + ', '.join(f'{k} {v:.0f}'
                                            for k, v in f['kinds_us_per_step'].items()))
    if args.json:
        with open(args.json, 'w') as f:
            json.dump({'date': time.strftime('%Y-%m-%d'), 'seconds': args.seconds,
                       'rate': args.rate, 'nodes': result}, f, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
