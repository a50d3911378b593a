"""SetpointPrefilter: a sampled setpoint stream -> (T_d, dT_d/dt) for eq. 12 (the paper leaves it
open).

The controller law (eq. 12) needs dT_d/dt. The setpoint arrives one sample at a time (a ROS topic
at 1 kHz, or the offline runner feeding the same samples), and may step. Per lane:

- smooth stream: passes through unchanged, y_k = x_k, with the derivative from the 2nd-order
  backward difference dy_k = (3 x_k - 4 x_{k-1} + x_{k-2}) / (2 dt)  (error O(dt^2) x''').
- step: a sample whose residual from the linear extrapolation of the last two samples exceeds
  max(max_smooth_accel_nm_s2 * dt^2, min_step_nm) is taken as a jump J. The stream's history is
  shifted by J (so the derivative does not see it) and the output becomes y = x + r(t) with an
  offset r that starts at (r_prev - J, dr_prev, ddr_prev) and goes to (0, 0, 0) along a quintic in
  step_transition_s: y, dy/dt, d2y/dt2 stay continuous, dy/dt is exact (analytic in r), no impulse.
  A step during a transition restarts the quintic from the current offset state.

A numba kernel over n lanes: the ROS node and the offline runner call the same code per sample.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ..jit import njit


@dataclass(frozen=True)
class PrefilterParams:
    max_smooth_accel_nm_s2: float = 2.0e4   # |d2T/dt2| a stream may have and still pass through
    min_step_nm: float = 0.02               # smaller residuals are never steps (noise floor)
    step_transition_s: float = 0.03         # duration of the smooth transition after a step


@njit(cache=True)
def prefilter_kernel(x, dt, thr, t_tr, count, x1, x2, coef, tau, active, out_y, out_dy):
    n = x.shape[0]
    for j in range(n):
        xj = x[j]
        if count[j] == 0:
            x1[j] = xj
            x2[j] = xj
            count[j] = 1
            active[j] = 0
            out_y[j] = xj
            out_dy[j] = 0.0
            continue
        if count[j] == 1:
            xp = x1[j]
        else:
            xp = 2.0 * x1[j] - x2[j]
        jump = xj - xp
        # current offset state at this sample (before any new jump)
        r = 0.0
        dr = 0.0
        ddr = 0.0
        if active[j] == 1:
            tj = tau[j] + dt
            if tj >= t_tr:
                active[j] = 0
            else:
                tau[j] = tj
                c0 = coef[j, 0]
                c1 = coef[j, 1]
                c2 = coef[j, 2]
                c3 = coef[j, 3]
                c4 = coef[j, 4]
                c5 = coef[j, 5]
                r = c0 + tj * (c1 + tj * (c2 + tj * (c3 + tj * (c4 + tj * c5))))
                dr = c1 + tj * (2 * c2 + tj * (3 * c3 + tj * (4 * c4 + tj * 5 * c5)))
                ddr = 2 * c2 + tj * (6 * c3 + tj * (12 * c4 + tj * 20 * c5))
        if count[j] >= 2 and abs(jump) > thr:   # (the second sample has no slope to judge by)
            # shift the history so the stream's derivative ignores the jump
            x1[j] += jump
            x2[j] += jump
            r0 = r - jump
            T = t_tr
            coef[j, 0] = r0
            coef[j, 1] = dr
            coef[j, 2] = 0.5 * ddr
            coef[j, 3] = (-20.0 * r0 - 12.0 * dr * T - 3.0 * ddr * T * T) / (2.0 * T ** 3)
            coef[j, 4] = (30.0 * r0 + 16.0 * dr * T + 3.0 * ddr * T * T) / (2.0 * T ** 4)
            coef[j, 5] = (-12.0 * r0 - 6.0 * dr * T - ddr * T * T) / (2.0 * T ** 5)
            tau[j] = 0.0
            active[j] = 1
            r = r0
        if count[j] == 1:
            dx = (xj - x1[j]) / dt
        else:
            dx = (3.0 * xj - 4.0 * x1[j] + x2[j]) / (2.0 * dt)
        x2[j] = x1[j]
        x1[j] = xj
        if count[j] < 2:
            count[j] += 1
        out_y[j] = xj + r
        out_dy[j] = dx + dr


class SetpointPrefilter:
    """n lanes of setpoint prefilters; ``step(x)`` -> (y, dy/dt), each an (n,) array (reused)."""

    def __init__(self, params: PrefilterParams, dt_s: float, n: int = 1, initial_nm=0.0):
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f'dt_s: must be > 0, got {dt_s}')
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f'n: number of lanes must be an integer >= 1, got {n!r}')
        if params.step_transition_s < 2 * dt_s:
            raise ValueError(f'prefilter.step_transition_s: must be >= 2 samples '
                             f'({2 * dt_s:g} s), got {params.step_transition_s:g}')
        self.params = params
        self.dt_s = float(dt_s)
        self.n = int(n)
        self.threshold_nm = max(params.max_smooth_accel_nm_s2 * dt_s * dt_s, params.min_step_nm)
        self.y = np.zeros(n)
        self.dy = np.zeros(n)
        self.reset(initial_nm)

    def reset(self, initial_nm=0.0):
        """Start from a resting setpoint ``initial_nm`` (default 0: an idle clutch), so a first
        sample far from it is a step and gets a smooth transition; None: start at the first
        sample."""
        n = self.n
        if initial_nm is None:
            self._count = np.zeros(n, dtype=np.int64)
            self._x1 = np.zeros(n)
            self._x2 = np.zeros(n)
        else:
            self._count = np.full(n, 2, dtype=np.int64)
            self._x1 = np.full(n, float(initial_nm))
            self._x2 = np.full(n, float(initial_nm))
        self._coef = np.zeros((n, 6))
        self._tau = np.zeros(n)
        self._active = np.zeros(n, dtype=np.int64)
        # prefilter_kernel's arguments after the samples (its state and outputs, in place)
        self.kernel_args = (self.dt_s, self.threshold_nm, self.params.step_transition_s,
                            self._count, self._x1, self._x2, self._coef, self._tau,
                            self._active, self.y, self.dy)

    def step(self, x):
        """Feed one sample per lane; returns (y, dy) views of reused (n,) buffers."""
        x = np.asarray(x, dtype=np.float64)
        if x.ndim == 0:
            x = np.full(self.n, float(x))
        if x.shape != (self.n,):
            raise ValueError(f'setpoint: expected shape ({self.n},), got {x.shape}')
        prefilter_kernel(x, *self.kernel_args)
        return self.y, self.dy
