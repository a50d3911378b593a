"""ArmTorqueLoop: one control tick of the 2-DOF arm, from joint setpoints to coil currents.

    joint setpoints (n,2) --SetpointPrefilter--> (T_d, dT_d/dt) per joint
                          --JointTorqueAllocator--> desired clutch torques (n,3) and derivatives
                          --3 clutch loops (adaptive eq. 12, or PID on the load cells)--> currents

The torque_controller node and the offline runner both drive this object one sample at a time,
so the ROS experiment and the offline experiment run the same code. A sample is one numba call
(adaptive_loop_kernel / pid_loop_kernel) that runs the blocks' own kernels in turn on their own
buffers: for one arm the cost of a sample is mostly the call's, so it is made once, not per
block. Lanes: clutch k of arm j is lane 3*j + k of the batched controller (CLUTCHES order
joint1_pos, joint1_neg, joint2).
"""
from __future__ import annotations

import itertools

import numpy as np

from ..jit import njit
from .adaptive import AdaptiveController, adaptive_kernel
from .allocator import JointTorqueAllocator, _alloc_kernel, _measured_kernel
from .pid import PidController, PidGains, pid_kernel
from .prefilter import SetpointPrefilter, prefilter_kernel
from .supervisor import Supervisor, _supervise

MODES = ('adaptive', 'pid')


@njit(cache=True)
def _loop_front(x, field, zero, slip, lc, hold, probe0, pf, al, sup, est, tripped, bufs):
    """The law-free part of a sample (adaptive_loop_kernel, pid_loop_kernel): prefilter,
    allocator, |B - zero|, the supervisor, the held lanes. Returns (T_d, dT_d/dt (3n,) the
    law is to take, slip (3n,), any lane held, arms tripped now, arms tripped in all)."""
    b, _, td_h, tdd_h, held = bufs
    n = field.shape[0]
    nl = b.shape[0]
    prefilter_kernel(x, *pf)
    y = pf[9]
    dy = pf[10]
    _alloc_kernel(y[0::2], dy[0::2], y[1::2], dy[1::2], *al)
    td = al[5].reshape(nl)
    tdd = al[6].reshape(nl)
    f = field.reshape(nl)
    for j in range(nl):
        b[j] = abs(f[j] - zero[j])
    if probe0 is not None:
        probe0[:] = b
    new, total = 0, 0
    if sup is not None:
        new, total = _supervise(y.reshape(n, 2), lc, est, *sup)
    # joint-level fail-safe: a stale clutch holds every clutch of its joint at 0 A (the safe
    # state of an antagonistic pair is both clutches off, not one); a tripped arm is held whole
    any_held = False
    for p in range(n):
        h0, h1, h2 = False, False, False
        if hold is not None:
            h0, h1, h2 = hold[p, 0], hold[p, 1], hold[p, 2]
        if total > 0 and tripped[p]:
            h0, h1, h2 = True, True, True
        j1 = h0 or h1
        held[3 * p] = j1
        held[3 * p + 1] = j1
        held[3 * p + 2] = h2
        any_held = any_held or j1 or h2
    if any_held:
        td_h[:] = td
        tdd_h[:] = tdd
        for j in range(nl):
            if held[j]:
                tdd_h[j] = 0.0
        td = td_h
        tdd = tdd_h
    return td, tdd, slip.reshape(nl), any_held, new, total


@njit(cache=True)
def _zero_held(cur, held):
    """0 A on the held lanes of the (3n,) currents ``cur``."""
    for j in range(cur.shape[0]):
        if held[j]:
            cur[j] = 0.0


@njit(cache=True)
def adaptive_loop_kernel(x, field, zero, slip, lc, hold, probe0, pf, al, sup, est, tripped,
                         ad, bufs):
    """One sample of ArmTorqueLoop.step in mode 'adaptive' for n arms in one call: the blocks'
    kernels in turn, each on its own arguments (the blocks' ``kernel_args``, arrays updated in
    place).

    x (2n,) joint setpoints; field, slip (n,3); zero (3n,) Hall zeros; lc (n,2) load cells or
    None (then no supervisor); hold (n,3) bool or None; probe0 (3n,) gets |B| (the adaptive
    probe's first sample) or None; sup the supervisor's arguments or None, est (n,3) its
    estimates, tripped (n,) bool its trips (the arms held whole); ad the law's arguments;
    bufs (|B|, measured torques, T_d and dT_d/dt of held lanes, held) (3n,) each. Returns the
    supervisor's (arms tripped now, arms tripped in all)."""
    td, tdd, w, any_held, new, total = _loop_front(x, field, zero, slip, lc, hold, probe0, pf,
                                                   al, sup, est, tripped, bufs)
    b, held = bufs[0], bufs[4]
    out = ad[5]
    if any_held:        # e_T = 0 on held lanes: eq. 15/16 rates vanish
        for j in range(b.shape[0]):
            if held[j]:
                td[j] = out[1][j]
    adaptive_kernel(b, w, td, tdd, *ad)
    if any_held:
        _zero_held(out[0], held)
    return new, total


@njit(cache=True)
def pid_loop_kernel(x, field, zero, slip, lc, hold, probe0, pf, al, sup, est, tripped, pid,
                    spring, bufs):
    """adaptive_loop_kernel in mode 'pid': ``pid`` the law's arguments, ``spring`` N*m (the
    joint-2 clutch's measured torque is the load cell's plus the spring's)."""
    td, tdd, w, any_held, new, total = _loop_front(x, field, zero, slip, lc, hold, probe0, pf,
                                                   al, sup, est, tripped, bufs)
    meas, held = bufs[1], bufs[4]
    n = field.shape[0]
    _measured_kernel(al[5], lc, pf[9].reshape(n, 2), spring, meas.reshape(n, 3))
    if any_held:        # e = 0 on held lanes: no integration
        for j in range(meas.shape[0]):
            if held[j]:
                meas[j] = td[j]
    pid_kernel(meas, w, td, tdd, *pid)
    if any_held:
        _zero_held(pid[7][0], held)
    return new, total


def _input(a, shape: tuple, what: str, dtype=np.float64) -> np.ndarray:
    """``a`` as a C-contiguous array of ``shape`` (any shape of as many elements is taken)."""
    if type(a) is np.ndarray and a.shape == shape and a.dtype == dtype and a.flags.c_contiguous:
        return a
    a = np.asarray(a, dtype=dtype)
    if a.shape != shape:
        if a.size != shape[0] * shape[1]:
            raise ValueError(f'{what}: expected shape {shape}, got {a.shape}')
        a = a.reshape(shape)
    return a if a.flags.c_contiguous else np.ascontiguousarray(a)


class ArmTorqueLoop:
    """Batched (n arms) torque control of the arm's three clutches.

    ``arm`` is model.ArmParams (geometry p1/p2, the DATASHEET fluid, current limits, spring);
    ``ctrl`` is control.ControllerParams for the arm; ``pid_gains`` a PidGains (mode 'pid');
    ``calibration`` a control.calibration.Calibration of the arm (or a sequence of n, one per
    arm): its per-clutch curves replace the datasheet curve and its Hall zeros are subtracted
    from the field readings.
    """

    def __init__(self, mode: str, arm, ctrl, dt_s: float, n: int = 1,
                 pid_gains: PidGains | None = None, calibration=None):
        if mode not in MODES:
            raise ValueError(f"mode: must be one of {MODES}, got {mode!r}")
        self.mode = mode
        self.n = int(n)
        self.dt_s = float(dt_s)
        clutches = arm.clutches
        lanes = 3 * self.n
        p1 = np.tile([c.p1_m3 for c in clutches], self.n)
        p2 = np.tile([c.p2_nm_s for c in clutches], self.n)
        limit = np.tile([c.current_limit_a for c in clutches], self.n)
        fluid = clutches[0].fluid_datasheet
        self.hall_zero_t = np.zeros(lanes)
        if calibration is not None:
            fluid, zero = per_arm_curves(calibration, [c.name for c in clutches], self.n)
            self.hall_zero_t = zero                            # lane 3*j + k: clutch k
        self.calibration = calibration
        self.spring_torque_nm = float(arm.spring_torque_nm)
        self.prefilter = SetpointPrefilter(ctrl.prefilter, self.dt_s, n=2 * self.n)
        capacity = [c.capacity_datasheet_nm for c in clutches]
        self.allocator = JointTorqueAllocator(ctrl.allocator, self.spring_torque_nm, capacity,
                                              n=self.n)
        if mode == 'adaptive':
            self.controller = AdaptiveController(ctrl.adaptive, p1, p2, fluid, self.dt_s,
                                                 n=lanes, current_limit_a=limit)
        else:
            if pid_gains is None:
                raise ValueError("mode 'pid' needs pid_gains (config/pid_gains.yaml)")
            gains = PidGains(*(np.repeat(np.broadcast_to(np.asarray(g, float), (self.n,)), 3)
                               for g in (pid_gains.kp_a_per_nm, pid_gains.ki_a_per_nm_s,
                                         pid_gains.kd_a_s_per_nm)))
            self.controller = PidController(gains, p1, p2, fluid, self.dt_s, limit, n=lanes,
                                            settings=ctrl.pid)
        # safety limits (controller.yaml arm.supervisor): a tripped arm holds all its clutches
        self.supervisor = Supervisor(ctrl.supervisor, [c.capacity_datasheet_nm for c in clutches],
                                     self.dt_s, self.n) if ctrl.supervisor is not None else None
        # views of the blocks' reused output buffers (updated in place by every step): no
        # copies, no reshapes per sample
        pf, al = self.prefilter, self.allocator
        self.joint_des_nm = pf.y.reshape(self.n, 2)
        self.joint_des_dot_nm_s = pf.dy.reshape(self.n, 2)
        self.clutch_des_nm = al.torque_nm
        self.clipped = al.clipped
        self._current = self.controller.current_a.reshape(self.n, 3)
        self._estimate = self.controller.estimate_nm.reshape(self.n, 3) \
            if mode == 'adaptive' else None
        self._no_trips = np.zeros(self.n, dtype=np.bool_)
        self._bufs = (np.zeros(lanes), np.zeros(lanes), np.zeros(lanes), np.zeros(lanes),
                      np.zeros(lanes, dtype=np.bool_))

    def reset(self):
        """Adapted parameters back to their priors (adaptive), integrators cleared (PID); the
        prefilter restarts from the next setpoint sample; the supervisor re-armed."""
        self.controller.reset()
        self.prefilter.reset()
        if self.supervisor is not None:
            self.supervisor.rearm()

    def rearm(self) -> None:
        """After a supervisor trip: the loops restart from rest (integrators cleared, the
        prefilter from the next setpoint) with the adapted parameters kept."""
        if self.supervisor is not None:
            self.supervisor.rearm()
        if self.mode == 'pid':
            self.controller.reset()
        self.prefilter.reset()

    def set_gains(self, **gains):
        """Change gains at run time: a_per_s, nu, kappa (adaptive) or kp_a_per_nm,
        ki_a_per_nm_s, kd_a_s_per_nm (PID); the controllers refuse a NaN or a negative gain."""
        self.controller.set_gains(**gains)

    @property
    def gains(self) -> dict:
        """The gains the running controller uses, {name: value} (the names of set_gains)."""
        return self.controller.gains

    def step(self, setpoint_nm, field_t, slip_rad_s, load_cell_nm=None, hold=None) -> np.ndarray:
        """One sample. setpoint_nm (n,2) joint torques; field_t, slip_rad_s (n,3); load_cell_nm
        (n,2) (the PID's feedback; the supervisor's input in both modes, skipped if None); hold
        (n,3) bool: lanes whose sensor data is stale — they and the other clutches of their joint
        command 0 A and do not adapt or integrate (their error is taken as zero); an arm the
        supervisor tripped is held whole. Returns the (n,3) current commands, A (a view: copy
        to keep)."""
        n = self.n
        x = _input(setpoint_nm, (n, 2), 'setpoint').reshape(2 * n)
        field = _input(field_t, (n, 3), 'field_t')
        slip = _input(slip_rad_s, (n, 3), 'slip_rad_s')
        lc = None if load_cell_nm is None else _input(load_cell_nm, (n, 2), 'load_cell_nm')
        hold = None if hold is None else _input(hold, (n, 3), 'hold', np.bool_)
        if self.mode == 'pid' and lc is None:
            raise ValueError("mode 'pid' needs the load-cell torques")
        ctl, sup = self.controller, self.supervisor
        if lc is None:
            sup = None
        est = (self._estimate if self.mode == 'adaptive' else sup._nan3) if sup else None
        args = (x, field, self.hall_zero_t, slip, lc, hold, ctl.before_kernel(),
                self.prefilter.kernel_args, self.allocator.kernel_args,
                None if sup is None else sup.kernel_args, est,
                self._no_trips if sup is None else sup.tripped, ctl.kernel_args)
        if self.mode == 'adaptive':
            trips = adaptive_loop_kernel(*args, self._bufs)
        else:
            trips = pid_loop_kernel(*args, self.spring_torque_nm, self._bufs)
        if sup is not None:
            sup.counted(*trips)
        ctl.after_kernel()
        return self._current

    # Logged state, per clutch (n,3)
    @property
    def current_a(self) -> np.ndarray:
        return self._current

    @property
    def saturated(self) -> np.ndarray:
        return self.controller.saturated.reshape(self.n, 3)

    @property
    def estimate_nm(self) -> np.ndarray:
        """Sensorless torque estimate of eq. 6 (adaptive), NaN for the PID."""
        if self.mode == 'adaptive':
            return self._estimate
        return np.full((self.n, 3), np.nan)

    @property
    def parameters(self) -> tuple[np.ndarray, np.ndarray]:
        """(v_hat (n,3), alpha (n,3,m+1)) of the adaptive loops; empty arrays for the PID."""
        if self.mode == 'adaptive':
            c = self.controller
            return c.v_hat.reshape(self.n, 3), c.alpha.reshape(self.n, 3, -1)
        return np.zeros((self.n, 3)), np.zeros((self.n, 3, 0))


def per_arm_curves(calibration, names, n: int):
    """(curves, Hall zeros T) of n arms' clutch lanes (arm j's clutch k at lane len(names)*j +
    k) from one Calibration or a sequence of n; one curve object per distinct calibration, so
    the controllers' tables (control/_curve.py) hold each once."""
    per_arm = list(calibration) if isinstance(calibration, (list, tuple)) else [calibration] * n
    if len(per_arm) != n:
        raise ValueError(f'calibration: one, or one per arm ({n}), got {len(per_arm)}')
    made = {}
    for cal in per_arm:
        if id(cal) not in made:
            cc = cal.for_clutches(names)
            made[id(cal)] = ([c.curve() for c in cc], [c.hall_zero_t for c in cc])
    curves = [c for cal in per_arm for c in made[id(cal)][0]]
    zero = np.array([z for cal in per_arm for z in made[id(cal)][1]], dtype=float)
    return curves, zero


def warm_up(arm, ctrl, dt_s: float, pid_gains: PidGains, steps: int = 120) -> None:
    """Compile every numba kernel a run can reach, in both modes, before a node's first tick: a
    cold first call of a kernel takes seconds (numba's cache is empty after a fresh build), which
    would stall a 1 kHz loop or trip a lockstep timeout. Drives throwaway loops through a rest, a
    step (the prefilter's transition), a sine, saturation and a held (stale) lane."""
    z = np.zeros((1, 3))
    # each combination of the optional arguments is a kernel of its own (lockstep passes no
    # hold; a supervisor switched off passes none), so each is driven
    for mode, supervised, first in itertools.product(MODES, (True, False), (0, 1)):
        loop = ArmTorqueLoop(mode, arm, ctrl, dt_s, n=1, pid_gains=pid_gains)
        if loop.supervisor is not None:
            loop.supervisor.enabled = supervised
        for k in range(steps):
            t = k * dt_s
            sp = 0.0 if k < 10 else (4.0 if k < 60 else 3.0 + 20.0 * np.sin(2e3 * t))
            setpoint = np.array([[sp, 0.5 * sp]])
            field = np.full((1, 3), 0.05 + 0.002 * k)
            hold = None if (k + first) % 2 else z.astype(bool)
            if 90 <= k < 100:
                hold = np.array([[False, True, False]])
            loop.step(setpoint, field, np.full((1, 3), 20.0), setpoint.copy(), hold=hold)
        loop.reset()
