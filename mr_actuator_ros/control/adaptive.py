"""The paper's adaptive, sensorless torque controller (Yadmellat & Kermani, section IV, eq. 6-16).

Per clutch, per sample (dt_s), from the measured field B (Hall), the slip speed omega and the
desired torque T_d with its derivative dT_d/dt:

- eq. 6 (torque estimate, no torque sensor):   T_hat = p1 * tau_y(B) + p2 * omega,
  tau_y the manufacturer (datasheet) curve, not the plant's true fluid;
- error:                                        e_T = T_d - T_hat;
- eq. 11 (hysteresis estimate):                 H_hat(B) = sum_{i=0..m} alpha_hat_i B^i;
- eq. 12 (control law, v_hat = 1/theta_hat):
      i = v_hat * (dT_d/dt - p2*domega/dt + a*e_T + p1*H_hat(B)*g(B)) / (p1*g(B)),
  g = d tau_y/dB;
- eq. 14 (u_c):                                 u_c = dT_d/dt - p2*domega/dt + p1*H_hat*g + a*e_T;
- eq. 15:                                       d v_hat/dt     = sgn(theta) * nu * u_c * e_T;
- eq. 16:                                       d alpha_hat_i/dt = p1 * g(B) * kappa * e_T * B^i.

What the paper leaves open (documented choices, all in config/controller.yaml):

- dT_d/dt comes from the caller (SetpointPrefilter: a 2nd-order backward difference of the
  stream, O(dt^2); the quintic of a step exactly); no differentiation here.
- domega/dt: a first-order filtered difference of the measured slip speed (cut-off from config).
- 1/g where g -> 0 (saturated fluid, or a curve flat at B = 0): g_r = sqrt(g^2 + delta^2),
  delta = dtau_db_floor_frac * max(g on the table). The law is written so the hysteresis term
  cancels exactly as in the paper (i = v_hat*(X/(p1*g_r) + H_hat), X = dT_d/dt - p2*domega/dt +
  a*e_T); u_c for eq. 15 is the *realised* rate u_c = X*g/g_r + p1*g*H_hat, which equals the
  paper's u_c whenever g >> delta and keeps the Lyapunov cancellation of eq. 18-19 otherwise.
  g is d tau_y/d|B| >= 0 (the clutches run with B >= 0; the current floor keeps them there).
- current saturation [current_min_a, current_limit_a]: the law above gives the unsaturated
  command; while saturated, adaptation is frozen ('freeze') or only the components that move the
  command back inside the limits are kept ('directional'). No wind-up either way.
- robust modification (off-switchable; robust.enabled = false runs the paper's plain eq. 15/16):
  projection of v_hat into sgn*[v_hat_min, v_hat_max] and of each |alpha_i| <= alpha_abs_max_i,
  sigma-modification (leakage to the prior at rate sigma), and a dead zone on |e_T|.
- sgn(theta) from config (+1/-1) or 'step' (paper footnote 2): the first probe_s seconds apply a
  step of probe_current_a and take sgn(B_end - B_start); control starts after the probe.

One numba kernel loops over a batch n (one clutch of one arm per lane): the ROS node calls it with
n = 3 (or 1), batched offline runs with n = 3 x (number of arms).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from ..jit import njit

from ._curve import ClutchLanes, CurveTables, curve_eval, curve_tables, saturate
from ._curve import lane as _lane

# layout of the scalar configuration vector passed to the kernel
_C_DT, _C_A, _C_NU, _C_KAPPA, _C_WF, _C_ROBUST, _C_PROJ, _C_VMIN, _C_VMAX, _C_SIGMA, \
    _C_DZ, _C_SATMODE, _C_PROBE_I = range(13)
_NCFG = 13


@dataclass(frozen=True)
class RobustParams:
    """Robust modification of eq. 15/16 against drift under sensor noise (chosen here)."""
    enabled: bool = True                 # false: the paper's plain laws (saturation freeze stays)
    projection: bool = True              # project v_hat and alpha_hat into the bounds below
    v_hat_min: float = 0.0               # |v_hat| lower bound (A*s/T), > 0 keeps 1/theta finite
    v_hat_max: float = np.inf            # |v_hat| upper bound (A*s/T)
    alpha_abs_max: tuple = ()            # |alpha_i| bounds, (m+1,) (T/s per T^i); () = unbounded
    sigma_per_s: float = 0.0             # sigma-modification leakage toward the prior (1/s)
    deadzone_nm: float = 0.0             # no adaptation while |e_T| < deadzone (N*m)


@dataclass(frozen=True)
class AdaptiveParams:
    """Gains and choices of the adaptive controller (config/controller.yaml, section adaptive)."""
    a_per_s: float                        # eq. 12 error gain a (1/s)
    nu: float                             # eq. 15 gain, A*s/(T*N^2*m^2)
    kappa: float                          # eq. 16 gain, T^(2-2i)/(s^2*N^2*m^2) on alpha_i
    m: int                                # eq. 10/11 polynomial degree
    v_hat0: float                         # initial 1/theta_hat (A*s/T)
    alpha0: tuple                         # initial alpha_hat_0..m (T/s / T^i)
    theta_sign: str = '+1'                # '+1', '-1' or 'step'
    probe_current_a: float = 0.5          # step amplitude for theta_sign = 'step' (A)
    probe_s: float = 0.02                 # its duration (s)
    dtau_db_floor_frac: float = 0.02      # delta / max(d tau_y/dB) for the regularised inverse
    omega_dot_filter_hz: float = 20.0     # cut-off of the filtered d omega/dt (Hz)
    current_min_a: float = 0.0            # lower current limit (A)
    saturation_adaptation: str = 'freeze'  # 'freeze' or 'directional'
    robust: RobustParams = field(default_factory=RobustParams)

    def __post_init__(self):
        if self.m < 0:
            raise ValueError(f'adaptive.m: polynomial degree must be >= 0, got {self.m}')
        if len(self.alpha0) != self.m + 1:
            raise ValueError(f'adaptive.alpha0: needs m+1 = {self.m + 1} coefficients, '
                             f'got {len(self.alpha0)}')
        if self.robust.alpha_abs_max and len(self.robust.alpha_abs_max) != self.m + 1:
            raise ValueError(f'adaptive.robust.alpha_abs_max: needs m+1 = {self.m + 1} values, '
                             f'got {len(self.robust.alpha_abs_max)}')
        if self.theta_sign not in ('+1', '-1', 'step'):
            raise ValueError("adaptive.theta_sign: must be '+1', '-1' or 'step', "
                             f'got {self.theta_sign!r}')
        if self.saturation_adaptation not in ('freeze', 'directional'):
            raise ValueError('adaptive.saturation_adaptation: must be freeze or directional')


class AdaptivePrior(NamedTuple):
    """What sigma-modification leaks toward and projection clips to: v0 (n,) the prior v_hat
    (A*s/T, signed), alpha0 (n,m+1) the prior alpha_hat, alpha_max (m+1,) the |alpha_i| bounds."""
    v0: np.ndarray
    alpha0: np.ndarray
    alpha_max: np.ndarray


class AdaptiveState(NamedTuple):
    """The kernel's per-lane state, updated in place: v_hat (n,) = 1/theta_hat (A*s/T), alpha
    (n,m+1) alpha_hat (eq. 11), sgn (n,) sgn(theta), probe_left (n,) int samples of the step
    probe, b_probe0 (n,) T the field at its start, w_prev, wdot (n,) the filtered d omega/dt
    (rad/s, rad/s^2), started (n,) int."""
    v_hat: np.ndarray
    alpha: np.ndarray
    sgn: np.ndarray
    probe_left: np.ndarray
    b_probe0: np.ndarray
    w_prev: np.ndarray
    wdot: np.ndarray
    started: np.ndarray


class AdaptiveOutputs(NamedTuple):
    """The kernel's (n,) outputs: current A, estimate T_hat and error e_T N*m (eq. 6), saturated
    bool, u_c (eq. 14, N*m/s)."""
    current_a: np.ndarray
    estimate_nm: np.ndarray
    error_nm: np.ndarray
    saturated: np.ndarray
    u_c: np.ndarray


@njit(cache=True)
def adaptive_kernel(b_t, w_rad_s, td_nm, tdd_nm_s, lanes, curve, cfg, prior, state, out):
    """One sample of eq. 6, 11, 12, 14, 15, 16 for each lane j < n.

    Inputs (n,): field B (T), slip omega (rad/s), T_d (N*m), dT_d/dt (N*m/s). ``lanes``,
    ``curve``, ``prior``, ``state`` and ``out`` are plain tuples in the order of ClutchLanes,
    CurveTables, AdaptivePrior, AdaptiveState and AdaptiveOutputs (state and out are updated in
    place); ``cfg`` is the scalar vector indexed by the _C_* names. The command uses the
    parameters of this sample; the adaptation (forward Euler, dt) prepares the next one.
    """
    p1, p2, i_min, i_max, delta = lanes
    b_grid, tau_grid, dtau_grid, rows = curve
    v0, alpha0, alpha_max = prior
    v_hat, alpha, sgn, probe_left, b_probe0, w_prev, wdot, started = state
    out_i, out_est, out_err, out_sat, out_uc = out
    n = b_t.shape[0]
    mp1 = alpha.shape[1]
    dt = cfg[_C_DT]
    a = cfg[_C_A]
    nu = cfg[_C_NU]
    kappa = cfg[_C_KAPPA]
    wf = cfg[_C_WF]                   # filter coefficient of d omega/dt, in (0, 1]
    robust = cfg[_C_ROBUST] > 0.5
    proj = robust and cfg[_C_PROJ] > 0.5
    vmin = cfg[_C_VMIN]
    vmax = cfg[_C_VMAX]
    sigma = cfg[_C_SIGMA] if robust else 0.0
    dz = cfg[_C_DZ] if robust else 0.0
    directional = cfg[_C_SATMODE] > 0.5
    probe_i = cfg[_C_PROBE_I]
    for j in range(n):
        b = b_t[j]
        w = w_rad_s[j]
        babs = abs(b)
        tau, g = curve_eval(babs, b_grid, tau_grid[rows[j]], dtau_grid[rows[j]])
        if g < 0.0:
            g = 0.0
        est = p1[j] * tau + p2[j] * w                      # eq. 6
        e = td_nm[j] - est
        # filtered d omega / dt
        if started[j] == 0:
            w_prev[j] = w
            wdot[j] = 0.0
            started[j] = 1
        wdot[j] += wf * ((w - w_prev[j]) / dt - wdot[j])
        w_prev[j] = w
        out_est[j] = est
        out_err[j] = e
        if probe_left[j] > 0:                               # sgn(theta) from a step (footnote 2)
            probe_left[j] -= 1
            if probe_left[j] == 0:
                d = b - b_probe0[j]
                sgn[j] = 1.0 if d >= 0.0 else -1.0
                out_i[j] = 0.0
            else:
                out_i[j] = probe_i
            out_sat[j] = False
            out_uc[j] = 0.0
            continue
        # eq. 11
        h = 0.0
        bp = 1.0
        for k in range(mp1):
            h += alpha[j, k] * bp
            bp *= b
        g_r = np.sqrt(g * g + delta[j] * delta[j])
        x = tdd_nm_s[j] - p2[j] * wdot[j] + a * e
        vh = v_hat[j]
        i_raw = vh * (x / (p1[j] * g_r) + h)               # eq. 12 (regularised 1/g)
        uc = x * (g / g_r) + p1[j] * g * h                  # u_c of eq. 14 (realised rate)
        out_uc[j] = uc
        i_cmd, sat_hi, sat_lo = saturate(i_raw, i_min[j], i_max[j])   # NaN: held at the floor
        out_i[j] = i_cmd
        out_sat[j] = sat_hi or sat_lo
        # adaptation, eq. 15 and 16
        adapt = 1.0
        if dz > 0.0 and abs(e) < dz:
            adapt = 0.0
        dv = adapt * sgn[j] * nu * uc * e                   # eq. 15
        if sigma > 0.0:
            dv -= sigma * (vh - v0[j])
        if (sat_hi or sat_lo) and not directional:
            dv = 0.0
        elif sat_hi or sat_lo:
            # d i_raw / d v_hat = i_raw / v_hat ; keep only the part moving i back inside
            di = dv * (x / (p1[j] * g_r) + h)
            if (sat_hi and di > 0.0) or (sat_lo and di < 0.0):
                dv = 0.0
        vn = vh + dt * dv
        if proj:
            s = sgn[j]
            mag = s * vn
            if mag < vmin:
                mag = vmin
            elif mag > vmax:
                mag = vmax
            vn = s * mag
        v_hat[j] = vn
        bp = 1.0
        pg = p1[j] * g * kappa * e * adapt
        for k in range(mp1):
            da = pg * bp                                    # eq. 16
            if sigma > 0.0:
                da -= sigma * (alpha[j, k] - alpha0[j, k])
            if sat_hi or sat_lo:
                if not directional:
                    da = 0.0
                else:
                    di = vh * bp * da                        # d i_raw / d alpha_k = v_hat B^k
                    if (sat_hi and di > 0.0) or (sat_lo and di < 0.0):
                        da = 0.0
            an = alpha[j, k] + dt * da
            if proj:
                am = alpha_max[k]
                if an > am:
                    an = am
                elif an < -am:
                    an = -am
            alpha[j, k] = an
            bp *= b



class AdaptiveController:
    """Batch of n adaptive clutch torque controllers (eq. 6, 11, 12, 15, 16), one sample per step.

    ``p1_m3``, ``p2_nm_s`` and ``current_limit_a`` may be scalars or per-lane (n,) arrays (so the
    three clutches of the arm can share one instance). ``fluid`` is the datasheet FluidCurve.
    """

    def __init__(self, params: AdaptiveParams, p1_m3, p2_nm_s, fluid, dt_s: float, n: int = 1,
                 current_limit_a=None):
        if not (isinstance(n, (int, np.integer)) and n >= 1):
            raise ValueError(f'n: number of lanes must be an integer >= 1, got {n!r}')
        if not (np.isfinite(dt_s) and dt_s > 0):
            raise ValueError(f'dt_s: must be > 0, got {dt_s}')
        self.params = params
        self.n = int(n)
        self.dt_s = float(dt_s)
        self.m = int(params.m)
        self.p1 = _lane(p1_m3, n, 'p1_m3')
        self.p2 = _lane(p2_nm_s, n, 'p2_nm_s')
        if np.any(self.p1 <= 0):
            raise ValueError('p1_m3: must be > 0')
        if current_limit_a is None:
            raise ValueError('current_limit_a: required (the amplifier limit, A)')
        self.i_max = _lane(current_limit_a, n, 'current_limit_a')
        self.i_min = np.full(n, float(params.current_min_a))
        if np.any(self.i_max <= self.i_min):
            raise ValueError('current_limit_a: must exceed adaptive.current_min_a')
        self.b_grid, self.tau_grid, self.dtau_grid, self.rows = curve_tables(fluid, self.n)
        self.fluid = fluid
        self.delta = params.dtau_db_floor_frac * np.max(self.dtau_grid, axis=1)[self.rows]
        r = params.robust
        wc = 2 * np.pi * params.omega_dot_filter_hz * self.dt_s
        cfg = np.zeros(_NCFG)
        cfg[_C_DT] = self.dt_s
        cfg[_C_A] = params.a_per_s
        cfg[_C_NU] = params.nu
        cfg[_C_KAPPA] = params.kappa
        cfg[_C_WF] = wc / (1.0 + wc)
        cfg[_C_ROBUST] = float(r.enabled)
        cfg[_C_PROJ] = float(r.projection)
        cfg[_C_VMIN] = r.v_hat_min
        cfg[_C_VMAX] = r.v_hat_max if np.isfinite(r.v_hat_max) else 1e300
        cfg[_C_SIGMA] = r.sigma_per_s
        cfg[_C_DZ] = r.deadzone_nm
        cfg[_C_SATMODE] = 1.0 if params.saturation_adaptation == 'directional' else 0.0
        cfg[_C_PROBE_I] = params.probe_current_a
        self._cfg = cfg
        am = np.asarray(r.alpha_abs_max if r.alpha_abs_max else [1e300] * (self.m + 1), float)
        self._alpha_max = np.ascontiguousarray(am)
        self._v0 = np.full(n, float(params.v_hat0))
        self._alpha0 = np.tile(np.asarray(params.alpha0, float), (n, 1))
        # outputs (reused buffers: no allocation per step)
        self.current_a = np.zeros(n)
        self.estimate_nm = np.zeros(n)
        self.error_nm = np.zeros(n)
        self.saturated = np.zeros(n, dtype=np.bool_)
        self.u_c = np.zeros(n)
        # the kernel's argument groups, as plain tuples (numba types those in C, ~2 us faster
        # per call than NamedTuples); they hold these same arrays, updated in place
        self._lanes = tuple(ClutchLanes(self.p1, self.p2, self.i_min, self.i_max, self.delta))
        self._curve = tuple(CurveTables(self.b_grid, self.tau_grid, self.dtau_grid, self.rows))
        self._prior = tuple(AdaptivePrior(self._v0, self._alpha0, self._alpha_max))
        self._out = tuple(AdaptiveOutputs(self.current_a, self.estimate_nm, self.error_nm,
                                          self.saturated, self.u_c))
        self.reset()

    def reset(self):
        """Back to the prior parameters (and, for theta_sign = 'step', a new probe)."""
        p = self.params
        n = self.n
        self.v_hat = self._v0.copy()
        self.alpha = self._alpha0.copy()
        if p.theta_sign == 'step':
            self.theta_sign = np.ones(n)
            self._probe_left = np.full(n, max(2, int(round(p.probe_s / self.dt_s))),
                                       dtype=np.int64)
        else:
            self.theta_sign = np.full(n, float(p.theta_sign))
            self._probe_left = np.zeros(n, dtype=np.int64)
        self._b_probe0 = np.zeros(n)
        self._w_prev = np.zeros(n)
        self._wdot = np.zeros(n)
        self._started = np.zeros(n, dtype=np.int64)
        self._first = True
        self._probing = bool(self._probe_left.any())    # False: no lane can be probing again
        self.current_a[:] = 0.0
        self.saturated[:] = False
        self._state = tuple(AdaptiveState(self.v_hat, self.alpha, self.theta_sign,
                                          self._probe_left, self._b_probe0, self._w_prev,
                                          self._wdot, self._started))
        # adaptive_kernel's arguments after the four inputs (state and outputs in place)
        self.kernel_args = (self._lanes, self._curve, self._cfg, self._prior, self._state,
                            self._out)

    def set_gains(self, a_per_s=None, nu=None, kappa=None):
        """Change the eq. 12, 15, 16 gains between samples (the node's ``ros2 param set``)."""
        for slot, value, name in ((_C_A, a_per_s, 'a_per_s'), (_C_NU, nu, 'nu'),
                                  (_C_KAPPA, kappa, 'kappa')):
            if value is None:
                continue
            if not (np.isfinite(value) and value >= 0 and (value > 0 or slot != _C_A)):
                raise ValueError(f'{name}: must be finite and >= 0 (a_per_s > 0), got {value}')
            self._cfg[slot] = float(value)

    @property
    def gains(self) -> dict:
        """The eq. 12, 15, 16 gains in effect: a_per_s (1/s), nu, kappa."""
        return {'a_per_s': float(self._cfg[_C_A]), 'nu': float(self._cfg[_C_NU]),
                'kappa': float(self._cfg[_C_KAPPA])}

    @property
    def probing(self) -> np.ndarray:
        """(n,) bool: still in the sgn(theta) step probe (theta_sign = 'step')."""
        return self._probe_left > 0

    def set_v_hat_sign_from_theta(self):
        """After the probe: v_hat carries sgn(theta) (v_hat = 1/theta_hat)."""
        self.v_hat[:] = self.theta_sign * np.abs(self.v_hat)

    def step(self, field_t, slip_rad_s, torque_des_nm, torque_des_dot_nm_s) -> np.ndarray:
        """Advance one sample; returns the (n,) current command (A). Inputs are (n,) arrays."""
        self.before_kernel(field_t)
        adaptive_kernel(field_t, slip_rad_s, torque_des_nm, torque_des_dot_nm_s,
                        *self.kernel_args)
        self.after_kernel()
        return self.current_a


    def before_kernel(self, field_t=None):
        """What a sample does before the kernel: the step probe's starting field is the first
        sample's (``field_t``; None: returns the (n,) array the caller fills with it, or None
        after the first sample)."""
        if not self._first:
            return None
        self._first = False
        if field_t is None:
            return self._b_probe0
        self._b_probe0[:] = field_t
        return None

    def after_kernel(self) -> None:
        """What a sample does after the kernel: v_hat takes sgn(theta) once the probe ends."""
        # the probe's samples only count down (reset restarts them): once every lane is done,
        # the test is skipped for good
        if self._probing and not self._probe_left.any():
            self._probing = False
            self.set_v_hat_sign_from_theta()
            self._v0[:] = self.theta_sign * np.abs(self._v0)
