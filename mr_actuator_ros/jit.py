"""numba's ``njit`` where numba is installed; otherwise the same kernels as plain Python.

Without numba (Ubuntu 24.04: `apt install python3-numba`, or pip) a single arm still runs faster
than real time, but the batched tools (`mr_arm tune-pid`, `--sensitivity`, the paper table) are
impractically slow (docs/measurements.md "Without numba"). One warning says so, once per process.
"""
from __future__ import annotations

import sys

try:
    from numba import njit
    HAVE_NUMBA = True
except ImportError:                    # the kernels are written to run as plain Python too
    HAVE_NUMBA = False
    print('mr_actuator_ros: warning: numba is not importable; the plant and controller kernels '
          'run as plain Python: ~1.4x (controller) / ~5.5x (plant) slower per step for one arm, '
          '~90x for batched tools (tune-pid, sensitivity, paper table). Install numba '
          '(apt install python3-numba, or pip install numba) for full speed.',
          file=sys.stderr, flush=True)

    def njit(*args, **kwargs):
        """@njit or @njit(cache=True, ...) without numba: the function itself."""
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]
        return lambda fn: fn

__all__ = ['njit', 'HAVE_NUMBA']
