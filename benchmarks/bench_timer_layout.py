"""Benchmark: one 1 kHz timer serving three loops vs one 1 kHz timer per loop (rclpy, 30 s).

The torque_controller's choice (issue 4: "measure which keeps the budget"). Each variant runs in
its own process with the same work per loop and period: the ArmTorqueLoop kernel for one clutch
lane and one std_msgs/Float64 current command per loop, under rclpy's EventsExecutor, and
reports its CPU share of one core and the achieved rate of each loop. No other node runs.

    python benchmarks/bench_timer_layout.py [--duration 30]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))

CHILD = r'''
import sys, time, numpy as np, rclpy
from rclpy.node import Node
from std_msgs.msg import Float64
from rclpy.experimental.events_executor import EventsExecutor
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
layout, duration = sys.argv[1], float(sys.argv[2])
rclpy.init()
node = Node('layout_' + layout)
loop = ArmTorqueLoop('adaptive', load_plant_params().arm, load_controller_params(), 1e-3)
sp, f, w = np.zeros((1, 2)), np.full((1, 3), 0.3), np.full((1, 3), 20.0)
pubs = [node.create_publisher(Float64, f'/x/c{k}/current_command', 10) for k in range(3)]
msg = Float64()
ticks = [0, 0, 0]
def all_loops():
    i = loop.step(sp, f, w)
    for k in range(3):
        msg.data = float(i[0, k]); pubs[k].publish(msg); ticks[k] += 1
def one_loop(k):
    def cb():
        i = loop.step(sp, f, w)       # the same kernel call per loop (a lane each in reality)
        msg.data = float(i[0, k]); pubs[k].publish(msg); ticks[k] += 1
    return cb
if layout == 'single':
    node.create_timer(0.001, all_loops)
else:
    for k in range(3):
        node.create_timer(0.001, one_loop(k))
ex = EventsExecutor(); ex.add_node(node)
t0 = time.time(); c0 = time.process_time()
while time.time() - t0 < duration:
    ex.spin_once(timeout_sec=0.1)
dt = time.time() - t0
print(f'{layout}: CPU {100 * (time.process_time() - c0) / dt:.1f} % of one core, '
      f'rates {", ".join(f"{t / dt:.1f}" for t in ticks)} Hz')
'''


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--duration', type=float, default=30.0)
    args = ap.parse_args(argv)
    from mr_actuator_ros.experiments.processes import ros_env, pick_domain_id
    env = ros_env(pick_domain_id())
    for layout in ('single', 'per_loop'):
        out = subprocess.run([sys.executable, '-c', CHILD, layout, str(args.duration)], env=env,
                             capture_output=True, text=True, timeout=args.duration + 60)
        print(out.stdout.strip() or out.stderr.strip()[-500:])
        time.sleep(1.0)
    return 0


if __name__ == '__main__':
    sys.exit(main())
