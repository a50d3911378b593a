"""Benchmark: the work of arm_sim and torque_controller per lockstep step without DDS.

Both nodes are built as they run (lockstep, ``use_sim_time``) in one process, their publishers
replaced by a capture of the bytes; then ``torque_controller._sensors_cb(sensors)`` and
``arm_sim._commands_cb(command)`` take turns, one simulated step each. Prints µs per step and
cProfile's heaviest functions: the part of a step that is the nodes' own Python and numba,
against the DDS floor of benchmarks/lockstep_floor.py.

The package is imported from this checkout's source tree. ``--baseline-tree DIR`` also
measures another checkout (e.g. ``git worktree add /tmp/wt_base <commit>``) in the same
invocation: children on either tree, alternating (benchmarks/_ab.py), medians and their ratio.

    python benchmarks/bench_node_work.py [--steps 20000] [--profile] [--mode adaptive|pid]
        [--baseline-tree DIR [--rounds 3]]

``BENCH_PROFILE_ROWS`` (default 15): how many of cProfile's functions ``--profile`` prints.
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import sys
import time

if '--child' not in sys.argv:       # a child imports from the tree its PYTHONPATH names
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

import rclpy  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--steps', type=int, default=20000)
    ap.add_argument('--profile', action='store_true', help='also print cProfile of the steps')
    ap.add_argument('--mode', default='adaptive', choices=('adaptive', 'pid'),
                    help="torque_controller's mode")
    ap.add_argument('--baseline-tree', help='also measure this checkout, alternating')
    ap.add_argument('--rounds', type=int, default=3, help='A B rounds with --baseline-tree')
    ap.add_argument('--child', action='store_true', help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.baseline_tree:
        from _ab import compare
        print(f'{time.strftime("%Y-%m-%d %H:%M")}: arm_sim + torque_controller work, no DDS, '
              f'{a.steps} steps, mode {a.mode}:')
        compare(os.path.abspath(__file__), ['--steps', str(a.steps), '--mode', a.mode],
                a.baseline_tree, a.rounds, 'us per simulated step', higher_is_better=False)
        return 0
    rclpy.init(args=['--ros-args', '-p', 'timing:=lockstep', '-p', 'use_sim_time:=true',
                     '-p', f'torque_controller:mode:={a.mode}', '--log-level', 'warn'])
    from mr_actuator_ros.nodes.arm_sim import ArmSim
    from mr_actuator_ros.nodes.torque_controller import TorqueController
    sim, ctl = ArmSim(), TorqueController()
    box = {}

    def capture(name):
        def publish(raw):
            box[name] = raw
        return publish

    for name, pub in (('sensors', sim.sensors_pub), ('truth', sim.truth_pub),
                      ('js', sim.js_pub), ('clock', sim.clock_pub), ('cmd', ctl.cmd_pub),
                      ('state', ctl.state_pub)):
        pub.publish = capture(name)
    sim._publish_step()

    def run(n):
        for _ in range(n):
            ctl._sensors_cb(box['sensors'])
            sim._commands_cb(box['cmd'])

    run(2000)
    t = time.perf_counter()
    run(a.steps)
    us = 1e6 * (time.perf_counter() - t) / a.steps
    if a.child:
        print(json.dumps({'us_per_step': us}))
        sim.destroy_node()
        ctl.destroy_node()
        rclpy.shutdown()
        return 0
    print(f'{time.strftime("%Y-%m-%d %H:%M")}: arm_sim + torque_controller work, no DDS: '
          f'{us:.1f} us per simulated step ({a.steps} steps)')
    if a.profile:
        prof = cProfile.Profile()
        prof.runcall(run, a.steps)
        rows = int(os.environ.get('BENCH_PROFILE_ROWS', '15'))
        pstats.Stats(prof).sort_stats('tottime').print_stats(rows)
    sim.destroy_node()
    ctl.destroy_node()
    rclpy.shutdown()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
