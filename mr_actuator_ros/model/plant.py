"""The plant's state handling shared by the arm and the bench (one numba kernel, model/kernel.py):
the sensors' Measurement, the simulation's Truth, and PlantBase (stepping, modes, sensing)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .clutch import pack_clutch
from .kernel import PlantState, PlantTables, plant_step
from .mount import BlockedMount
from .sensors import HallSensors, LoadCells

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


class PlantBase:
    """Shared state handling of ArmPlant and BenchPlant (one numba kernel, model/kernel.py)."""

    _modes = ('blocked', 'free')

    def _setup(self, clutches, hall, load_cell, cjoint, cdir, spring, q0, mech, n, seed, mode,
               dt_s, substeps, motor_speed, held_inertia, zeta):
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
        # the kernel's two argument groups hold the arrays above (same objects, never rebound),
        # as plain tuples: numba types those in C, a NamedTuple in Python (~2 us more per call)
        self._state = tuple(PlantState(
            self._cur, self._hx, self._he, self._mirr, self._b, self._torque, self._q, self._qd,
            self._mpos, self._tauj, self._dq, self._dqd, self._lct))
        self._tables = tuple(PlantTables(
            self._cpar, self._b_grid, self._tau_tab, self._dtau_tab, self._cjoint, self._cdir,
            self._spring, np.ascontiguousarray(mech, dtype=np.float64), self._qhold, self._ad,
            self._bd, self._kt))
        self.t = 0.0
        self.steps = 0
        self.mode = None
        # outputs of the initial state (zero field: viscous torque only)
        self._evaluate()
        self.set_mode(mode)
        self._sample()

    def _evaluate(self):
        """Outputs (torques, load cells) of the current state, nothing moves (dt = 0)."""
        self._kernel(self._cmd, self._state, self._tables, self.motor_speed_rad_s, 0.0, 1,
                     self.mode == 'free')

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
        self._kernel(cmd, self._state, self._tables, self.motor_speed_rad_s, self.dt_s,
                     self.substeps, self.mode == 'free')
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
