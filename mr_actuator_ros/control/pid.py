"""The baseline: a PID on the measured (load-cell) torque, as the paper's comparison (section V).

Per clutch, per sample:

    e      = T_d - T_meas
    i_ff   = v_hat0 * ( H_hat0(B_d) + dT_d/dt / (p1 * g_r(B_d)) ),
             B_d = tau_y^-1((T_d - p2*w)/p1)
    i      = clip(i_ff + kp*e + I + kd*(dT_d/dt - dT_meas/dt|filtered), current_min_a, limit)
    I     += ki*e*dt   unless the output is saturated and e pushes further (conditional
             integration: anti-wind-up)

The feed-forward i_ff is eq. 12 with e_T = 0 evaluated at the desired field B_d (the datasheet
curve inverted) with the *prior* magnetic parameters v_hat0, alpha0 the adaptive controller
starts from: both controllers are given the same manufacturer curve and the same prior; the PID
adds the load cell, the adaptive controller adapts instead. ``feedforward: false`` turns it off.

Gains may be per lane, so one batch runs many gain sets at once (``mr_arm tune-pid``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ..jit import njit

from ._curve import ClutchLanes, CurveTables, curve_eval, curve_inverse, curve_tables, saturate
from ._curve import lane as _lane


@dataclass(frozen=True)
class PidGains:
    """PID gains (scalars or (n,) arrays): kp (A/(N*m)), ki (A/(N*m*s)), kd (A*s/(N*m))."""
    kp_a_per_nm: object
    ki_a_per_nm_s: object
    kd_a_s_per_nm: object = 0.0


@dataclass(frozen=True)
class PidSettings:
    """Structure of the PID (config/controller.yaml section pid; not tuned)."""
    derivative_filter_hz: float = 100.0   # cut-off of the measured-torque derivative (Hz)
    feedforward: bool = True              # the datasheet-curve feed-forward above
    ff_v_hat: float = 0.0                 # prior v_hat0 of the adaptive controller (A*s/T)
    ff_alpha: tuple = (0.0,)              # prior alpha0 of the adaptive controller
    dtau_db_floor_frac: float = 0.02      # same regularisation of 1/g as the adaptive law
    current_min_a: float = 0.0            # lower current limit (A)


@njit(cache=True)
def pid_kernel(t_meas, w, td, tdd, lanes, curve, gains, ff, dt, df, state, out):
    """One PID sample per lane j < n.

    Inputs (n,): measured torque (N*m), slip omega (rad/s), T_d (N*m), dT_d/dt (N*m/s).
    Plain tuples: ``lanes`` and ``curve`` in the order of ClutchLanes and CurveTables; ``gains``
    (kp, ki, kd) (n,) each; ``ff`` (on, v_hat, alpha (m+1,)) the datasheet feed-forward; ``state``
    (integral A, previous torque N*m, its filtered rate N*m/s, started) and ``out`` (current A,
    saturated, feed-forward A), updated in place. ``dt`` s; ``df`` the rate filter coefficient.
    """
    p1, p2, i_min, i_max, delta = lanes
    b_grid, tau_grid, dtau_grid, rows = curve
    kp, ki, kd = gains
    ff_on, ff_v, ff_alpha = ff
    integ, tm_prev, tmdot, started = state
    out_i, out_sat, out_ff = out
    n = t_meas.shape[0]
    mp1 = ff_alpha.shape[0]
    for j in range(n):
        e = td[j] - t_meas[j]
        if started[j] == 0:
            tm_prev[j] = t_meas[j]
            tmdot[j] = 0.0
            started[j] = 1
        tmdot[j] += df * ((t_meas[j] - tm_prev[j]) / dt - tmdot[j])
        tm_prev[j] = t_meas[j]
        ff = 0.0
        if ff_on:
            need = (td[j] - p2[j] * w[j]) / p1[j]
            bd = curve_inverse(need, b_grid, tau_grid[rows[j]])
            tau, g = curve_eval(bd, b_grid, tau_grid[rows[j]], dtau_grid[rows[j]])
            if g < 0.0:
                g = 0.0
            g_r = np.sqrt(g * g + delta[j] * delta[j])
            h = 0.0
            bp = 1.0
            for k in range(mp1):
                h += ff_alpha[k] * bp
                bp *= bd
            ff = ff_v * (h + tdd[j] / (p1[j] * g_r))
        out_ff[j] = ff
        i_raw = ff + kp[j] * e + integ[j] + kd[j] * (tdd[j] - tmdot[j])
        i_cmd, hi, lo = saturate(i_raw, i_min[j], i_max[j])
        out_i[j] = i_cmd
        out_sat[j] = hi or lo
        # conditional integration (anti-wind-up)
        if not ((hi and e > 0.0) or (lo and e < 0.0)):
            integ[j] += ki[j] * e * dt



class PidController:
    """Batch of n PID torque controllers on measured torque (see module docstring)."""

    def __init__(self, gains: PidGains, p1_m3, p2_nm_s, fluid, dt_s: float, current_limit_a,
                 n: int = 1, settings: PidSettings | None = None):
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f'n: number of lanes must be an integer >= 1, got {n!r}')
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f'dt_s: must be > 0, got {dt_s}')
        s = settings or PidSettings()
        self.settings = s
        self.n = int(n)
        self.dt_s = float(dt_s)
        self.p1 = _lane(p1_m3, n, 'p1_m3')
        self.p2 = _lane(p2_nm_s, n, 'p2_nm_s')
        if np.any(self.p1 <= 0):
            raise ValueError('p1_m3: must be > 0')
        self.i_max = _lane(current_limit_a, n, 'current_limit_a')
        self.i_min = np.full(n, float(s.current_min_a))
        if np.any(self.i_max <= self.i_min):
            raise ValueError('current_limit_a: must exceed pid.current_min_a')
        self.kp = _lane(gains.kp_a_per_nm, n, 'kp_a_per_nm')
        self.ki = _lane(gains.ki_a_per_nm_s, n, 'ki_a_per_nm_s')
        self.kd = _lane(gains.kd_a_s_per_nm, n, 'kd_a_s_per_nm')
        for name, g in (('kp_a_per_nm', self.kp), ('ki_a_per_nm_s', self.ki),
                        ('kd_a_s_per_nm', self.kd)):
            if np.any(g < 0):
                raise ValueError(f'{name}: PID gains must be >= 0')
        self.b_grid, self.tau_grid, self.dtau_grid, self.rows = curve_tables(fluid, self.n)
        self.delta = s.dtau_db_floor_frac * np.max(self.dtau_grid, axis=1)[self.rows]
        self._ff_alpha = np.ascontiguousarray(np.asarray(s.ff_alpha, dtype=np.float64))
        wc = 2 * np.pi * s.derivative_filter_hz * self.dt_s
        self._df = wc / (1.0 + wc)
        self.current_a = np.zeros(n)
        self.saturated = np.zeros(n, dtype=np.bool_)
        self.feedforward_a = np.zeros(n)
        # the kernel's argument groups as plain tuples of these same arrays (adaptive.py says why)
        self._lanes = tuple(ClutchLanes(self.p1, self.p2, self.i_min, self.i_max, self.delta))
        self._curve = tuple(CurveTables(self.b_grid, self.tau_grid, self.dtau_grid, self.rows))
        self._gains = (self.kp, self.ki, self.kd)
        self._ff = (bool(s.feedforward), float(s.ff_v_hat), self._ff_alpha)
        self._out = (self.current_a, self.saturated, self.feedforward_a)
        self.reset()

    def set_gains(self, kp_a_per_nm=None, ki_a_per_nm_s=None, kd_a_s_per_nm=None):
        """Change the gains of every lane between samples (the node's ``ros2 param set``)."""
        for arr, value, name in ((self.kp, kp_a_per_nm, 'kp_a_per_nm'),
                                 (self.ki, ki_a_per_nm_s, 'ki_a_per_nm_s'),
                                 (self.kd, kd_a_s_per_nm, 'kd_a_s_per_nm')):
            if value is None:
                continue
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f'{name}: PID gains must be finite and >= 0, got {value}')
            arr[:] = float(value)

    @property
    def gains(self) -> dict:
        """The gains in effect (lane 0; set_gains sets every lane alike)."""
        return {'kp_a_per_nm': float(self.kp[0]), 'ki_a_per_nm_s': float(self.ki[0]),
                'kd_a_s_per_nm': float(self.kd[0])}

    def reset(self):
        self.integral_a = np.zeros(self.n)
        self._tm_prev = np.zeros(self.n)
        self._tmdot = np.zeros(self.n)
        self._started = np.zeros(self.n, dtype=np.int64)
        self._state = (self.integral_a, self._tm_prev, self._tmdot, self._started)
        # pid_kernel's arguments after the four inputs (state and outputs in place)
        self.kernel_args = (self._lanes, self._curve, self._gains, self._ff, self.dt_s,
                            self._df, self._state, self._out)
        self.current_a[:] = 0.0
        self.saturated[:] = False

    def step(self, torque_meas_nm, slip_rad_s, torque_des_nm, torque_des_dot_nm_s) -> np.ndarray:
        """Advance one sample; returns the (n,) current command (A)."""
        pid_kernel(torque_meas_nm, slip_rad_s, torque_des_nm, torque_des_dot_nm_s,
                   *self.kernel_args)
        return self.current_a


    def before_kernel(self, field_t=None):
        """Nothing before the kernel (the adaptive controller's hook): None."""
        return None

    def after_kernel(self) -> None:
        """Nothing after the kernel (as the adaptive controller's hook)."""
