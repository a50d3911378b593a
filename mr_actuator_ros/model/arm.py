"""The 2-DOF MR-clutch arm (paper section V) as a simulated plant, batched over n arms.

Joint 1: two antagonistic clutches (joint1_pos, joint1_neg) whose input shafts counter-rotate,
driven by one motor under velocity control (constant speed, an ideal stiff speed loop);
joint 2: one clutch (joint2) against a constant-force spring (constant torque). Joint torques:
``tau_1 = T_pos - T_neg``, ``tau_2 = T_j2 - T_spring`` (T_c of eq. 5 in each clutch's frame).

Modes: 'blocked' (outputs held at their initial angles against load cells, the paper's
isometric experiments: each clutch slips at the motor speed) and 'free' (planar two-link arm

    M(q) qdd + C(q, qd) qd + G(q) = tau - b qd + tau_limits

with joint stops as stiff spring-dampers; gravity in the plane, default 0 = horizontal plane).
In free mode the load cells stand for series joint-torque sensors and read tau. In blocked mode
the load cells are the stiff springs that hold the outputs (model/mount.py): the outputs ring on
them (M(q_held) d'' + C d' + K d = tau) and each load cell reads its spring torque K d, not tau.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ..jit import njit

from .clutch import CLUTCH_DIR, CLUTCH_JOINT, CLUTCHES, pack_clutch
from .sensors import HallSensors, LoadCells

# mech layout
M_M1, M_M2, M_L1, M_LC1, M_LC2, M_I1, M_I2, M_IA1, M_IA2, M_G, M_B1, M_B2, \
    M_LO1, M_HI1, M_LO2, M_HI2, M_KLIM, M_BLIM = range(18)


def pack_mech(ap) -> np.ndarray:
    """Packed float64 arm parameters for the kernels."""
    (lo1, hi1), (lo2, hi2) = ap.joint_limits_rad
    return np.array([ap.mass_kg[0], ap.mass_kg[1], ap.length_m[0], ap.com_m[0], ap.com_m[1],
                     ap.inertia_kg_m2[0], ap.inertia_kg_m2[1], ap.actuator_inertia_kg_m2[0],
                     ap.actuator_inertia_kg_m2[1], ap.gravity_m_s2, ap.joint_damping_nm_s[0],
                     ap.joint_damping_nm_s[1], lo1, hi1, lo2, hi2, ap.limit_stiffness_nm_rad,
                     ap.limit_damping_nm_s], dtype=np.float64)


@njit(cache=True, inline="always", fastmath=True)
def mass_matrix(q2, mech):
    """(M11, M12, M22, h) of the planar two-link arm; h = m2*l1*lc2*sin(q2)."""
    m2 = mech[1]
    l1 = mech[2]
    lc2 = mech[4]
    c2 = math.cos(q2)
    m11 = (mech[0] * mech[3] ** 2 + mech[5] + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2)
           + mech[6] + mech[7])
    m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + mech[6]
    m22 = m2 * lc2 * lc2 + mech[6] + mech[8]
    return m11, m12, m22, m2 * l1 * lc2 * math.sin(q2)


@njit(cache=True, inline="always", fastmath=True)
def _stop(q, qd, lo, hi, k, b):
    if q < lo:
        return k * (lo - q) - b * qd
    if q > hi:
        return k * (hi - q) - b * qd
    return 0.0


@njit(cache=True, fastmath=True)
def arm_accel(q1, q2, qd1, qd2, tau1, tau2, mech, e1=0.0, e2=0.0):
    """Joint accelerations under actuator torques tau (N*m), damping, stops and gravity.

    ``e1, e2`` (kg*m^2): dt * (velocity derivative of the actuator's resisting torque) added to
    the mass matrix diagonal, i.e. a linearly implicit Euler step for stiff clutch damping
    (0 gives the explicit accelerations).
    """
    m11, m12, m22, h = mass_matrix(q2, mech)
    m11 += e1
    m22 += e2
    g = mech[9]
    g1 = 0.0
    g2 = 0.0
    if g != 0.0:
        c12 = math.cos(q1 + q2)
        g1 = (mech[0] * mech[3] + mech[1] * mech[2]) * g * math.cos(q1) + mech[1] * mech[4] * g * c12
        g2 = mech[1] * mech[4] * g * c12
    r1 = (tau1 - mech[10] * qd1 + _stop(q1, qd1, mech[12], mech[13], mech[16], mech[17])
          + h * qd2 * (2.0 * qd1 + qd2) - g1)
    r2 = (tau2 - mech[11] * qd2 + _stop(q2, qd2, mech[14], mech[15], mech[16], mech[17])
          - h * qd1 * qd1 - g2)
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


def kinetic_energy_j(ap, q, qd) -> np.ndarray:
    """Kinetic energy 0.5*qd'M(q)qd of arms (n,), J; q, qd (n,2)."""
    mech = pack_mech(ap)
    q = np.atleast_2d(q)
    qd = np.atleast_2d(qd)
    out = np.empty(q.shape[0])
    for p in range(q.shape[0]):
        m11, m12, m22, _ = mass_matrix(q[p, 1], mech)
        out[p] = 0.5 * (m11 * qd[p, 0] ** 2 + 2 * m12 * qd[p, 0] * qd[p, 1] + m22 * qd[p, 1] ** 2)
    return out


@dataclass
class Measurement:
    """What the sensors report (n arms): Hall fields T, load cells N*m, encoders rad, rad/s."""
    field_t: np.ndarray
    load_cell_nm: np.ndarray
    joint_pos_rad: np.ndarray
    joint_vel_rad_s: np.ndarray
    motor_pos_rad: np.ndarray
    motor_vel_rad_s: np.ndarray


@dataclass
class Truth:
    """Simulation ground truth: gap B (T), coil current (A), clutch torques T_c (eq. 5, N*m,
    in each clutch's frame), joint torques tau the clutches apply (N*m: what the torque
    controllers try to produce) and the noise-free load-cell torque (N*m: K*d in blocked mode,
    the spring force of the held output; tau in free mode)."""
    field_t: np.ndarray
    coil_current_a: np.ndarray
    clutch_torque_nm: np.ndarray
    joint_torque_nm: np.ndarray
    load_cell_torque_nm: np.ndarray | None = None


class _PlantBase:
    """Shared state handling of ArmPlant and BenchPlant (one numba kernel, model/kernel.py)."""

    _modes = ('blocked', 'free')

    def _setup(self, clutches, hall, load_cell, cjoint, cdir, spring, q0, mech, n, seed, mode,
               dt_s, substeps, motor_speed, held_inertia, zeta):
        from .kernel import plant_step  # compiled on first use
        self._kernel = plant_step
        self._held_inertia = held_inertia     # q (nj,) -> (nj,nj) inertia of the held outputs
        self._zeta = float(zeta)
        self._k_t = float(load_cell.stiffness_nm_rad)
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f'n must be an integer >= 1, got {n!r}')
        self.n = int(n)
        self.nc = len(clutches)
        self.nj = len(q0)
        self.dt_s = float(dt_s)
        self.substeps = int(substeps)
        self.motor_speed_rad_s = float(motor_speed)
        self._cpar = np.ascontiguousarray(np.stack([pack_clutch(c) for c in clutches]))
        tabs = [c.fluid_true.table() for c in clutches]
        self._b_grid = np.ascontiguousarray(tabs[0][0])
        self._tau_tab = np.ascontiguousarray(np.stack([t[1] for t in tabs]))
        self._dtau_tab = np.ascontiguousarray(np.stack([t[2] for t in tabs]))
        self._cjoint = np.ascontiguousarray(cjoint, dtype=np.int64)
        self._cdir = np.ascontiguousarray(cdir, dtype=np.float64)
        self._spring = np.ascontiguousarray(spring, dtype=np.float64)
        self._mech = mech
        self._q0 = np.asarray(q0, dtype=float)
        self.rng = np.random.default_rng(seed)
        self.hall = HallSensors(hall, [c.hall_offset_t for c in clutches])
        self.load_cells = LoadCells(load_cell)
        shp = (self.n, self.nc)
        self._cur = np.zeros(shp)
        self._hx = np.zeros(shp)
        self._he = np.zeros(shp)
        self._mirr = np.zeros(shp)
        self._b = np.zeros(shp)
        self._torque = np.zeros(shp)
        self._q = np.tile(self._q0, (self.n, 1))
        self._qd = np.zeros((self.n, self.nj))
        self._mpos = np.zeros(self.n)
        self._tauj = np.zeros((self.n, self.nj))
        self._lct = np.zeros((self.n, self.nj))
        self._dq = np.zeros((self.n, self.nj))
        self._dqd = np.zeros((self.n, self.nj))
        self._qhold = self._q.copy()
        self._kt = np.full(self.nj, self._k_t)
        self._ad = np.zeros((self.n, 2 * self.nj, 2 * self.nj))
        self._bd = np.zeros((self.n, 2 * self.nj, self.nj))
        self.mounts = [None] * self.n
        self._cmd = np.zeros(shp)
        self.t = 0.0
        self.steps = 0
        self.mode = None
        # outputs of the initial state (zero field: viscous torque only)
        self._evaluate()
        self.set_mode(mode)
        self._sample()

    def _evaluate(self):
        """Outputs (torques, load cells) of the current state, nothing moves (dt = 0)."""
        self._kernel(self._cmd, self._cur, self._hx, self._he, self._mirr, self._b, self._torque,
                     self._q, self._qd, self._mpos, self._tauj, self._cpar, self._b_grid,
                     self._tau_tab, self._dtau_tab, self._cjoint, self._cdir, self._spring,
                     self._mech, self.motor_speed_rad_s, 0.0, 1, self.mode == 'free',
                     self._dq, self._dqd, self._qhold, self._ad, self._bd, self._kt, self._lct)

    def set_motor_speed(self, rad_s: float) -> None:
        """The clutches' input (motor) speed from the next step on, rad/s (velocity control:
        the motor follows at once)."""
        if not np.isfinite(rad_s):
            raise ValueError(f'motor speed: must be finite, got {rad_s}')
        self.motor_speed_rad_s = float(rad_s)

    def set_mode(self, mode: str):
        """'blocked': hold the joints where they are, on their load cells (model/mount.py), at
        rest in static equilibrium with the present torques (d = K^-1 tau, d' = 0);
        'free': let them move."""
        if mode not in self._modes:
            raise ValueError(f'mode must be one of {self._modes}, got {mode!r}')
        if mode == 'blocked':
            from .mount import BlockedMount
            self._qhold[:] = self._q
            self._qd[:] = 0.0
            self._dqd[:] = 0.0
            h = self.dt_s / self.substeps
            cache = {}
            for p in range(self.n):
                key = tuple(np.round(self._qhold[p], 12))
                if key not in cache:
                    cache[key] = BlockedMount(self._held_inertia(self._qhold[p]), self._k_t,
                                              self._zeta, h)
                mnt = cache[key]
                self.mounts[p] = mnt
                self._ad[p] = mnt.ad
                self._bd[p] = mnt.bd
            self.mode = mode
            self._evaluate()
            self._dq[:] = self._tauj / self._k_t
        self.mode = mode
        self._evaluate()

    def _commands(self, current_cmd_a) -> np.ndarray:
        cmd = np.asarray(current_cmd_a, dtype=float)
        if cmd.shape == (self.nc,) or cmd.shape == (1, self.nc):
            cmd = np.broadcast_to(cmd.reshape(1, self.nc), (self.n, self.nc))
        elif cmd.shape != (self.n, self.nc):
            raise ValueError(f'current_cmd_a must have shape ({self.n}, {self.nc}), '
                             f'got {cmd.shape}')
        if not np.all(np.isfinite(cmd)):
            raise ValueError('current_cmd_a contains NaN or inf')
        self._cmd[:] = cmd
        return self._cmd

    def step(self, current_cmd_a):
        """Advance one sample period dt_s with the coil current commands (A), held (ZOH)."""
        cmd = self._commands(current_cmd_a)
        self._kernel(cmd, self._cur, self._hx, self._he, self._mirr, self._b, self._torque,
                     self._q, self._qd, self._mpos, self._tauj, self._cpar, self._b_grid,
                     self._tau_tab, self._dtau_tab, self._cjoint, self._cdir, self._spring,
                     self._mech, self.motor_speed_rad_s, self.dt_s, self.substeps,
                     self.mode == 'free', self._dq, self._dqd, self._qhold, self._ad, self._bd,
                     self._kt, self._lct)
        self.steps += 1
        self.t = self.steps * self.dt_s
        self._sample()

    def _sample(self):
        self._hall_reading = self.hall.read(self._b, self.rng)
        self._lc_reading = self.load_cells.read(self._lct, self.rng)

    def measure(self) -> Measurement:
        """Sensor readings of the current sample (noise drawn once per step)."""
        return Measurement(field_t=self._hall_reading.copy(),
                           load_cell_nm=self._lc_reading.copy(),
                           joint_pos_rad=self._q.copy(), joint_vel_rad_s=self._qd.copy(),
                           motor_pos_rad=self._mpos.copy(),
                           motor_vel_rad_s=np.full(self.n, self.motor_speed_rad_s))

    def truth(self) -> Truth:
        return Truth(field_t=self._b.copy(), coil_current_a=self._cur.copy(),
                     clutch_torque_nm=self._torque.copy(), joint_torque_nm=self._tauj.copy(),
                     load_cell_torque_nm=self._lct.copy())

    def mode_frequencies_hz(self, lane: int = 0) -> np.ndarray:
        """Natural frequencies (Hz) of the outputs held on the load cells (blocked mode)."""
        if self.mode != 'blocked':
            raise ValueError('mode_frequencies_hz: only in blocked mode')
        return self.mounts[lane].frequencies_hz

    def hall_noise_std_t(self) -> np.ndarray:
        """(nc,) std of each Hall reading (noise + quantisation), T: MagneticField covariance."""
        return self.hall.noise_std()

    def load_cell_noise_std_nm(self) -> float:
        return self.load_cells.noise_std()


class ArmPlant(_PlantBase):
    """The simulated 2-DOF arm, n independent copies stepped together.

    ``ArmPlant(params.arm, n=1, seed=0, mode='blocked'|'free')``; ``step(current_cmd_a (n,3))``
    advances ``dt_s``; ``measure()``, ``truth()``; ``t`` in s.
    """

    def __init__(self, params, n: int = 1, seed=0, mode: str = 'blocked'):
        self.params = params
        if len(params.clutches) != len(CLUTCHES):
            raise ValueError(f'ArmParams must have {len(CLUTCHES)} clutches')
        self._setup(params.clutches, params.hall, params.load_cell, CLUTCH_JOINT, CLUTCH_DIR,
                    [0.0, params.spring_torque_nm], params.initial_joint_pos_rad,
                    pack_mech(params), n, seed, mode, params.dt_s, params.substeps,
                    params.motor_speed_rad_s, self._held, params.blocked_damping_ratio)

    def _held(self, q):
        from .mount import arm_held_inertia
        return arm_held_inertia(self._mech, q[1])

    def kinetic_energy_j(self) -> np.ndarray:
        """(n,) kinetic energy of the links, J."""
        return kinetic_energy_j(self.params, self._q, self._qd)
