"""The plant's state handling shared by the arm and the bench (one numba kernel, model/kernel.py):
the sensors' Measurement, the simulation's Truth, and PlantBase (stepping, modes, sensing)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .clutch import P_AMP_BW, pack_clutch
from .kernel import (PlantState, PlantTables, all_finite, amplifier_substep, plant_advance,
                     plant_step)
from .mount import BlockedMount
from .sensors import HallSensors, LoadCells, _per_lane, sense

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
    """Shared state handling of ArmPlant and BenchPlant (one numba kernel, model/kernel.py).

    Lane groups: the lanes may be several plants, each group of lanes with its own clutches
    (fluid, amplifier, Hall offset), Hall and load-cell noise, load-cell stiffness, held-mode
    damping, motor speed and noise generator, so that one kernel call steps different plants
    (e.g. a Monte Carlo study's draws). A group's lanes read the numbers a plant of that group
    alone would: the same kernel arithmetic, and its own generator drawn in the same order.
    """

    _modes = ('blocked', 'free')

    @staticmethod
    def _groups(params, n, seed) -> list:
        """[(params, lanes, seed)] from one params (n lanes, one seed) or a sequence of them (n
        lanes each, one seed each)."""
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f'n must be an integer >= 1, got {n!r}')
        many_seeds = isinstance(seed, (list, tuple, np.ndarray))
        if not isinstance(params, (list, tuple)):
            if many_seeds:
                raise ValueError(f'seed: one plant takes one seed, got {seed!r} (lane groups: '
                                 'a sequence of params, one seed each)')
            return [(params, int(n), seed)]
        if not params:
            raise ValueError('params: an empty sequence of lane groups')
        seeds = [int(s) for s in seed] if many_seeds else None
        if seeds is None or len(seeds) != len(params):
            raise ValueError(f'seed: one per lane group ({len(params)}), got {seed!r}')
        return [(p, int(n), s) for p, s in zip(params, seeds)]

    @staticmethod
    def _shared(groups, what: str, get):
        """The value ``get(params)`` that every lane group must share (ValueError if not)."""
        v0 = get(groups[0][0])
        for k, (p, _, _) in enumerate(groups[1:], 1):
            if not np.array_equal(np.asarray(get(p)), np.asarray(v0)):
                raise ValueError(f'lane group {k}: {what} differs from group 0 (the lane '
                                 f'groups of one plant share it)')
        return v0

    def _setup(self, groups, clutches_of, cjoint, cdir, spring, q0, mech, mode, held_inertia):
        """``groups`` [(params, lanes, seed)]; ``clutches_of(params)`` its clutches; the rest
        shared by every group (ArmPlant / BenchPlant)."""
        self._kernel = plant_step
        self._held_inertia = held_inertia     # q (nj,) -> (nj,nj) inertia of the held outputs
        sizes = [g[1] for g in groups]
        self.n = int(sum(sizes))
        edges = np.cumsum([0, *sizes])
        self.lane_groups = [slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]
        self.group_params = [g[0] for g in groups]
        clutch_sets = [list(clutches_of(g[0])) for g in groups]
        self.nc = len(clutch_sets[0])
        self.nj = len(q0)
        self.dt_s = float(self._shared(groups, 'dt_s', lambda p: p.dt_s))
        self.substeps = int(self._shared(groups, 'substeps', lambda p: p.substeps))
        hq = self._shared(groups, 'hall.quantum_t', lambda p: p.hall.quantum_t)
        lq = self._shared(groups, 'load_cell.quantum_nm', lambda p: p.load_cell.quantum_nm)
        # one parameter row per (group, clutch); lane p's clutch c reads row crow[p, c]
        self._cpar = np.ascontiguousarray(np.stack([pack_clutch(c) for cs in clutch_sets
                                                    for c in cs]))
        tabs = [c.fluid_true.table() for cs in clutch_sets for c in cs]
        self._b_grid = np.ascontiguousarray(tabs[0][0])
        for t in tabs[1:]:
            if not np.array_equal(t[0], self._b_grid):
                raise ValueError('lane groups: the true fluids are tabulated on different grids')
        self._tau_tab = np.ascontiguousarray(np.stack([t[1] for t in tabs]))
        self._dtau_tab = np.ascontiguousarray(np.stack([t[2] for t in tabs]))
        self._crow = np.concatenate([np.tile(np.arange(self.nc, dtype=np.int64) + g * self.nc,
                                             (size, 1)) for g, size in enumerate(sizes)])
        self._cjoint = np.ascontiguousarray(cjoint, dtype=np.int64)
        self._cdir = np.ascontiguousarray(cdir, dtype=np.float64)
        self._spring = np.ascontiguousarray(spring, dtype=np.float64)
        self._mech = mech
        self._q0 = np.asarray(q0, dtype=float)

        def lanes(values):                  # a value per group -> (n, ...) per lane
            return np.concatenate([np.tile(np.asarray(v, float), (size, 1))
                                   for v, size in zip(values, sizes)])
        self._rngs = [np.random.default_rng(g[2]) for g in groups]
        self.rng = self._rngs[0]
        self.hall = HallSensors(lanes([[g[0].hall.noise_std_t] for g in groups]), hq,
                                lanes([[c.hall_offset_t for c in cs] for cs in clutch_sets]))
        self.load_cells = LoadCells(lanes([[g[0].load_cell.noise_std_nm] for g in groups]), lq)
        self._k_t = np.array([float(g[0].load_cell.stiffness_nm_rad) for g in groups])
        self._zeta = np.array([float(g[0].blocked_damping_ratio) for g in groups])
        self._group_of = np.repeat(np.arange(len(groups)), sizes)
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
        self._kt = np.ascontiguousarray(np.repeat(self._k_t, sizes)[:, None]
                                        * np.ones((1, self.nj)))
        self._wm = np.ascontiguousarray(np.repeat(
            [float(g[0].motor_speed_rad_s) for g in groups], sizes))
        self._ad = np.zeros((self.n, 2 * self.nj, 2 * self.nj))
        self._bd = np.zeros((self.n, 2 * self.nj, self.nj))
        self.mounts = [None] * self.n
        self._cmd = np.zeros(shp)
        # one sample's standard normal deviates, Hall's then the load cells' (the order one
        # generator draws them in: a single draw fills both), and the readings
        self._z = np.empty(self.n * (self.nc + self.nj))
        self._zh = self._z[:self.n * self.nc].reshape(shp)
        self._zl = self._z[self.n * self.nc:].reshape(self.n, self.nj)
        self._hall_reading = np.empty(shp)
        self._lc_reading = np.empty((self.n, self.nj))
        self._sensing = (np.ascontiguousarray(np.broadcast_to(self.hall.offset_t, shp)),
                         _per_lane(self.hall.noise_std_t, self.n), self.hall.quantum_t,
                         self._zh, self._hall_reading,
                         _per_lane(self.load_cells.noise_std_nm, self.n),
                         self.load_cells.quantum_nm, self._zl, self._lc_reading)
        # the kernel's two argument groups hold the arrays above (same objects, never rebound),
        # as plain tuples: numba types those in C, a NamedTuple in Python (~2 us more per call)
        self._state = tuple(PlantState(
            self._cur, self._hx, self._he, self._mirr, self._b, self._torque, self._q, self._qd,
            self._mpos, self._tauj, self._dq, self._dqd, self._lct))
        self._tables = tuple(PlantTables(
            self._cpar, self._b_grid, self._tau_tab, self._dtau_tab, self._crow, self._cjoint,
            self._cdir, self._spring, np.ascontiguousarray(mech, dtype=np.float64),
            self._qhold, self._ad, self._bd, self._kt, self._wm,
            *amplifier_substep(self._cpar[:, P_AMP_BW], self.dt_s / self.substeps)))
        self.t = 0.0
        self.steps = 0
        self.mode = None
        # outputs of the initial state (zero field: viscous torque only)
        self._evaluate()
        self.set_mode(mode)
        self._sample()

    @property
    def motor_speed_rad_s(self) -> float:
        """The clutches' input (motor) speed, rad/s; ValueError if the lane groups' differ
        (``measure().motor_vel_rad_s`` has each lane's)."""
        if np.any(self._wm != self._wm[0]):
            raise ValueError('motor_speed_rad_s: the lane groups turn at different speeds; '
                             'measure().motor_vel_rad_s has each lane\'s')
        return float(self._wm[0])

    def _evaluate(self):
        """Outputs (torques, load cells) of the current state, nothing moves (dt = 0)."""
        self._kernel(self._cmd, self._state, self._tables, 0.0, 1, self.mode == 'free')

    def set_motor_speed(self, rad_s: float) -> None:
        """The clutches' input (motor) speed from the next step on, rad/s (velocity control:
        the motor follows at once); ValueError on a plant of several lane groups, whose
        speeds are theirs."""
        if not np.isfinite(rad_s):
            raise ValueError(f'motor speed: must be finite, got {rad_s}')
        if len(self.lane_groups) > 1:
            raise ValueError('set_motor_speed: a plant of lane groups keeps each group\'s '
                             'own speed')
        self._wm[:] = float(rad_s)

    def set_mode(self, mode: str):
        """'blocked': hold the joints where they are, on their load cells (model/mount.py), at
        rest in static equilibrium with the present torques (d = K^-1 tau, d' = 0);
        'free': let them move."""
        if mode not in self._modes:
            raise ValueError(f'mode must be one of {self._modes}, got {mode!r}')
        self._free = mode == 'free'       # the kernel's flag
        if mode == 'blocked':
            self._qhold[:] = self._q
            self._qd[:] = 0.0
            self._dqd[:] = 0.0
            h = self.dt_s / self.substeps
            cache = {}
            for p in range(self.n):
                g = int(self._group_of[p])
                key = (g, *np.round(self._qhold[p], 12))
                if key not in cache:
                    cache[key] = BlockedMount(self._held_inertia(self._qhold[p]), self._k_t[g],
                                              self._zeta[g], h)
                mnt = cache[key]
                self.mounts[p] = mnt
                self._ad[p] = mnt.ad
                self._bd[p] = mnt.bd
            self.mode = mode
            self._evaluate()
            self._dq[:] = self._tauj / self._kt
        self.mode = mode
        self._evaluate()

    def _commands(self, current_cmd_a) -> np.ndarray:
        """The (n,nc) float64 commands of ``current_cmd_a`` ((n,nc), or (nc,) / (1,nc) for
        every lane), checked finite; an (n,nc) float64 array is taken as it is (the kernel
        copies it into the held command)."""
        cmd = current_cmd_a
        if not (type(cmd) is np.ndarray and cmd.shape == self._cmd.shape
                and cmd.dtype == np.float64):
            cmd = np.asarray(current_cmd_a, dtype=float)
            if cmd.shape == (self.nc,) or cmd.shape == (1, self.nc):
                cmd = np.broadcast_to(cmd.reshape(1, self.nc), (self.n, self.nc))
            elif cmd.shape != (self.n, self.nc):
                raise ValueError(f'current_cmd_a must have shape ({self.n}, {self.nc}), '
                                 f'got {cmd.shape}')
            cmd = np.ascontiguousarray(cmd)
        if not all_finite(cmd):
            raise ValueError('current_cmd_a contains NaN or inf')
        return cmd

    def step(self, current_cmd_a):
        """Advance one sample period dt_s with the coil current commands (A), held (ZOH)."""
        cmd = self._commands(current_cmd_a)
        self._draw()
        plant_advance(cmd, self._cmd, self._state, self._tables, self.dt_s, self.substeps,
                      self._free, self._sensing)
        self.steps += 1
        self.t = self.steps * self.dt_s

    def _draw(self):
        """This sample's standard normal deviates: per lane group, from its own generator, the
        Hall deviates, then the load cells'."""
        if len(self._rngs) == 1:
            self.rng.standard_normal(out=self._z)
        else:
            for sl, rng in zip(self.lane_groups, self._rngs):
                self._zh[sl] = rng.standard_normal((sl.stop - sl.start, self.nc))
                self._zl[sl] = rng.standard_normal((sl.stop - sl.start, self.nj))

    def _sample(self):
        """The sensors' readings of the current state, with fresh deviates."""
        self._draw()
        sense(self._b, self._lct, self._sensing)

    def measure(self) -> Measurement:
        """Sensor readings of the current sample (noise drawn once per step)."""
        return Measurement(field_t=self._hall_reading.copy(),
                           load_cell_nm=self._lc_reading.copy(),
                           joint_pos_rad=self._q.copy(), joint_vel_rad_s=self._qd.copy(),
                           motor_pos_rad=self._mpos.copy(),
                           motor_vel_rad_s=self._wm.copy())

    def reading(self, lane: int = 0) -> tuple:
        """One lane's sensor readings as Python floats, as :meth:`measure` has them (no arrays
        made: a node publishing every sample): (joint angles [rad], joint rates [rad/s], motor
        angle rad, motor rate rad/s, load cells [N*m], Hall fields [T])."""
        return (self._q[lane].tolist(), self._qd[lane].tolist(), float(self._mpos[lane]),
                float(self._wm[lane]), self._lc_reading[lane].tolist(),
                self._hall_reading[lane].tolist())

    def true_torques(self, lane: int = 0) -> list:
        """One lane's true joint torques then clutch torques, N*m, as :meth:`truth` has them
        (Python floats)."""
        return self._tauj[lane].tolist() + self._torque[lane].tolist()

    def truth(self) -> Truth:
        return Truth(field_t=self._b.copy(), coil_current_a=self._cur.copy(),
                     clutch_torque_nm=self._torque.copy(), joint_torque_nm=self._tauj.copy(),
                     load_cell_torque_nm=self._lct.copy())

    def mode_frequencies_hz(self, lane: int = 0) -> np.ndarray:
        """Natural frequencies (Hz) of the outputs held on the load cells (blocked mode)."""
        if self.mode != 'blocked':
            raise ValueError('mode_frequencies_hz: only in blocked mode')
        return self.mounts[lane].frequencies_hz

    def hall_noise_std_t(self, lane: int = 0) -> np.ndarray:
        """(nc,) std of each Hall reading of ``lane`` (noise + quantisation), T: MagneticField
        covariance."""
        return self.hall.noise_std(lane)

    def load_cell_noise_std_nm(self, lane: int = 0) -> float:
        """Std of ``lane``'s load-cell readings (noise + quantisation), N*m."""
        return self.load_cells.noise_std(lane)
