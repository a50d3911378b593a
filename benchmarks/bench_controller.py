"""Benchmark: per-step cost of the controllers at n = 1 (what the 1 kHz ROS node pays per clutch
loop / per arm tick) and the wall time of `mr_arm experiment --offline --paper-table`.

    python benchmarks/bench_controller.py [--no-table]
"""
from __future__ import annotations

import subprocess
import sys
import time

import numpy as np


def per_call_us(fn, reps=20000):
    for _ in range(200):
        fn()
    t0 = time.perf_counter()
    for _ in range(reps):
        fn()
    return (time.perf_counter() - t0) / reps * 1e6


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    from mr_actuator_ros.control import (AdaptiveController, JointTorqueAllocator, PidController,
                                         SetpointPrefilter, load_controller_params, load_pid_gains)
    from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
    from mr_actuator_ros.model import load_plant_params
    pp = load_plant_params()
    cp = load_controller_params(plant='arm')
    c0 = pp.arm.clutches[0]
    fluid = c0.fluid_datasheet
    b, w, td, tdd = np.array([0.4]), np.array([20.0]), np.array([5.0]), np.array([10.0])
    ad = AdaptiveController(cp.adaptive, c0.p1_m3, c0.p2_nm_s, fluid, 1e-3, n=1,
                            current_limit_a=c0.current_limit_a)
    gains = load_pid_gains('2dof_sine_1hz')
    pid = PidController(gains, c0.p1_m3, c0.p2_nm_s, fluid, 1e-3, c0.current_limit_a, n=1,
                        settings=cp.pid)
    pf = SetpointPrefilter(cp.prefilter, 1e-3, n=2)
    al = JointTorqueAllocator(cp.allocator, pp.arm.spring_torque_nm,
                              [c.capacity_datasheet_nm for c in pp.arm.clutches])
    x2 = np.array([1.0, 0.0])
    loop_a = ArmTorqueLoop('adaptive', pp.arm, cp, 1e-3, n=1)
    loop_p = ArmTorqueLoop('pid', pp.arm, cp, 1e-3, n=1, pid_gains=gains)
    sp = np.array([[1.0, 0.0]])
    f3 = np.array([[0.4, 0.3, 0.35]])
    s3 = np.array([[20.0, 20.0, 20.0]])
    lc = np.array([[1.0, 0.0]])
    print('per-step cost, n = 1 (us per call, mean of 20000):')
    print(f'  AdaptiveController.step (1 clutch)        '
          f'{per_call_us(lambda: ad.step(b, w, td, tdd)):7.2f}')
    print(f'  PidController.step (1 clutch)             '
          f'{per_call_us(lambda: pid.step(td, w, td, tdd)):7.2f}')
    print(f'  SetpointPrefilter.step (2 joints)         {per_call_us(lambda: pf.step(x2)):7.2f}')
    print(f'  JointTorqueAllocator.allocate             '
          f'{per_call_us(lambda: al.allocate(1.0, 0.0, 0.0, 0.0)):7.2f}')
    print(f'  ArmTorqueLoop.step adaptive (3 clutches)  '
          f'{per_call_us(lambda: loop_a.step(sp, f3, s3)):7.2f}')
    print(f'  ArmTorqueLoop.step pid (3 clutches)       '
          f'{per_call_us(lambda: loop_p.step(sp, f3, s3, lc)):7.2f}')
    if '--no-table' not in argv:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-m', 'mr_actuator_ros.cli', 'experiment', '--offline',
                        '--paper-table', '--out', 'out/bench_paper_table'], check=True,
                       stdout=subprocess.DEVNULL)
        print(f'mr_arm experiment --offline --paper-table: {time.perf_counter() - t0:.1f} s wall '
              f'(budget 60 s)')


if __name__ == '__main__':
    main()
