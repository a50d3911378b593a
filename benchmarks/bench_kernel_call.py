"""Benchmark of a numba kernel's call cost by how its arrays are passed, and of one
``ArmPlant.step`` (not a test). This shows why the kernels take their array groups as plain
tuples: numba's dispatcher types a plain tuple of arrays in C and a NamedTuple in Python.

    python benchmarks/bench_kernel_call.py
"""
from __future__ import annotations

import os
import sys
import time
from typing import NamedTuple

os.environ.setdefault('NUMBA_NUM_THREADS', '1')
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from mr_actuator_ros.model import ArmPlant, load_plant_params  # noqa: E402

N = 12


class Twelve(NamedTuple):
    a0: np.ndarray
    a1: np.ndarray
    a2: np.ndarray
    a3: np.ndarray
    a4: np.ndarray
    a5: np.ndarray
    a6: np.ndarray
    a7: np.ndarray
    a8: np.ndarray
    a9: np.ndarray
    a10: np.ndarray
    a11: np.ndarray


@njit
def by_position(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11):
    a0[0, 0] += 1.0


@njit
def by_tuple(t):
    t[0][0, 0] += 1.0


def best_us(fn, args, calls=100_000, repeats=3) -> float:
    fn(*args)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(*args)
        best = min(best, (time.perf_counter() - t0) / calls * 1e6)
    return best


def plant_step_us(steps=20_000, repeats=5) -> float:
    plant = ArmPlant(load_plant_params().arm, n=1, seed=1, mode='blocked')
    cmd = np.array([[1.0, 0.5, 1.5]])
    for _ in range(2000):
        plant.step(cmd)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            plant.step(cmd)
        best = min(best, (time.perf_counter() - t0) / steps * 1e6)
    return best


def main() -> int:
    arrays = [np.zeros((1, 3)) for _ in range(N)]
    print(f'{N} arrays as positionals:  {best_us(by_position, arrays):.2f} us per call')
    print(f'{N} arrays, one NamedTuple: {best_us(by_tuple, [Twelve(*arrays)]):.2f} us per call')
    print(f'{N} arrays, one tuple:      {best_us(by_tuple, [tuple(arrays)]):.2f} us per call')
    print(f'ArmPlant.step (blocked, n = 1): {plant_step_us():.1f} us')
    return 0


if __name__ == '__main__':
    sys.exit(main())
