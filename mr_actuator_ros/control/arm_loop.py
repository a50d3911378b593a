"""ArmTorqueLoop: one control tick of the 2-DOF arm, from joint setpoints to coil currents.

    joint setpoints (n,2) --SetpointPrefilter--> (T_d, dT_d/dt) per joint
                          --JointTorqueAllocator--> desired clutch torques (n,3) and derivatives
                          --3 clutch loops (adaptive eq. 12, or PID on the load cells)--> currents

The torque_controller node and the offline runner both drive this object one sample at a time,
so the ROS experiment and the offline experiment run the same code. Lanes: clutch k of arm j is
lane 3*j + k of the batched controller (CLUTCHES order joint1_pos, joint1_neg, joint2).
"""
from __future__ import annotations

import numpy as np

from .adaptive import AdaptiveController
from .allocator import JointTorqueAllocator
from .pid import PidController, PidGains
from .prefilter import SetpointPrefilter
from .supervisor import Supervisor

MODES = ('adaptive', 'pid')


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
        self.joint_des_nm = np.zeros((self.n, 2))
        self.joint_des_dot_nm_s = np.zeros((self.n, 2))
        self.clutch_des_nm = np.zeros((self.n, 3))
        self.clipped = np.zeros((self.n, 3), dtype=bool)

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
        y, dy = self.prefilter.step(np.asarray(setpoint_nm, dtype=np.float64).reshape(-1))
        self.joint_des_nm[:] = y.reshape(self.n, 2)
        self.joint_des_dot_nm_s[:] = dy.reshape(self.n, 2)
        td, tdd, clip = self.allocator.allocate(self.joint_des_nm[:, 0],
                                                self.joint_des_dot_nm_s[:, 0],
                                                self.joint_des_nm[:, 1],
                                                self.joint_des_dot_nm_s[:, 1])
        self.clutch_des_nm[:] = td
        self.clipped[:] = clip
        b = np.abs(np.asarray(field_t, dtype=np.float64).reshape(-1) - self.hall_zero_t)
        w = np.asarray(slip_rad_s, dtype=np.float64).reshape(-1)
        td, tdd = td.reshape(-1), tdd.reshape(-1)
        held = None
        sup = self.supervisor
        if sup is not None and load_cell_nm is not None:
            est = self.controller.estimate_nm.reshape(self.n, 3) if self.mode == 'adaptive' \
                else None
            if sup.update(self.joint_des_nm, load_cell_nm, est).any():
                hold = np.asarray(hold if hold is not None else np.zeros((self.n, 3), bool),
                                  dtype=bool).reshape(self.n, 3) | sup.tripped[:, None]
        if hold is not None and np.any(hold):
            # joint-level fail-safe: a stale clutch holds every clutch of its joint at 0 A (the
            # safe state of an antagonistic pair is both clutches off, not one)
            h = np.asarray(hold, dtype=bool).reshape(self.n, 3)
            j1 = h[:, 0] | h[:, 1]
            held = np.stack([j1, j1, h[:, 2]], axis=1).reshape(-1)
            td, tdd = td.copy(), tdd.copy()
            tdd[held] = 0.0
        if self.mode == 'adaptive':
            if held is not None:    # e_T = 0 on held lanes: eq. 15/16 rates vanish
                td[held] = self.controller.estimate_nm[held]
            i = self.controller.step(b, w, td, tdd)
        else:
            if load_cell_nm is None:
                raise ValueError("mode 'pid' needs the load-cell torques")
            meas = JointTorqueAllocator.clutch_measured_from_joint(
                td.reshape(self.n, 3),
                np.asarray(load_cell_nm, dtype=np.float64).reshape(self.n, 2),
                self.joint_des_nm, self.spring_torque_nm).reshape(-1)
            if held is not None:    # e = 0 on held lanes: no integration
                meas[held] = td[held]
            i = self.controller.step(meas, w, td, tdd)
        if held is not None:
            i[held] = 0.0
        return i.reshape(self.n, 3)

    # Logged state, per clutch (n,3)
    @property
    def current_a(self) -> np.ndarray:
        return self.controller.current_a.reshape(self.n, 3)

    @property
    def saturated(self) -> np.ndarray:
        return self.controller.saturated.reshape(self.n, 3)

    @property
    def estimate_nm(self) -> np.ndarray:
        """Sensorless torque estimate of eq. 6 (adaptive), NaN for the PID."""
        if self.mode == 'adaptive':
            return self.controller.estimate_nm.reshape(self.n, 3)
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
    for mode in MODES:
        loop = ArmTorqueLoop(mode, arm, ctrl, dt_s, n=1, pid_gains=pid_gains)
        for k in range(steps):
            t = k * dt_s
            sp = 0.0 if k < 10 else (4.0 if k < 60 else 3.0 + 20.0 * np.sin(2e3 * t))
            setpoint = np.array([[sp, 0.5 * sp]])
            field = np.full((1, 3), 0.05 + 0.002 * k)
            hold = z.astype(bool)
            if 90 <= k < 100:
                hold = np.array([[False, True, False]])
            loop.step(setpoint, field, np.full((1, 3), 20.0), setpoint.copy(), hold=hold)
        loop.reset()
