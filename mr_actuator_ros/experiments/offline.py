"""Offline closed loop: plant (model/) + controller (control/) at the scenario's rate, no ROS.

Per sample k (t_k = k*dt), exactly what the ROS controller node does:

1. read the sensors of the current plant state (Hall B, load cells, encoders);
2. the reference sample of the scenario goes through the SAME SetpointPrefilter, sample by sample,
   giving (T_d, dT_d/dt) (a 1 kHz smooth stream passes through, a step is smoothed);
3. arm: JointTorqueAllocator splits joint torques into the three clutch torques (arm: through
   control/arm_loop.ArmTorqueLoop, the object the torque_controller node drives);
4. the controller (AdaptiveController: B + slip only; PidController: load cell) returns the
   current commands; they act on the plant after the scenario's ``delay_samples`` (1: the
   command computed from the sample at t_k is held over [t_(k+1), t_(k+2)), as a digital
   controller and the ROS deployment do), and the plant advances one dt.

The error at t_k is the desired joint torque at t_k against the torque at t_k (the reading the
controller had), like a bag's stamped setpoint and load-cell messages. Deterministic for a seed.
Batched: n independent plants (e.g. n PID gain sets) run in one loop.

``calibrate_first`` (the arm, n = 1): the lab's day in one run, as torque_controller's
``calibrate_at_start`` does it: the calibration procedure on this plant first (its sample 0 read
only, one procedure step per sample, its last sample at 0 A; :func:`calibrate_on`), then the
loops on its result from the next sample, which is the experiment's t = 0.
"""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from ..analysis.metrics import TRACKING_BAND_HZ, band_rms, rmse, settle_mask
from ..analysis.run_flags import AT_LIMIT_S, longest_run_s
from ..control import (AdaptiveController, PidController, PidGains, SetpointPrefilter,
                       load_controller_params, load_pid_gains)
from ..control.arm_loop import ArmTorqueLoop, per_arm_curves
from ..control.calibration_procedure import OP_TORQUE_NM, CalibrationProcedure
from ..model import ArmPlant, BenchPlant, clutch_slip, load_plant_params
from ..model.clutch import CLUTCH_DIR, CLUTCH_JOINT
from ..model.params import replace
from ..scenarios import Scenario, get_scenario, is_impedance
from . import deployment as dep

CONTROLLERS = ('adaptive', 'pid')


@dataclass
class RunResult:
    """Time series of one batched closed-loop run (n plants); arrays are (n, N) unless noted."""
    scenario: Scenario
    controller: str
    t_s: np.ndarray                       # (N,)
    desired_nm: np.ndarray                # (N,) the scenario's reference (joint 1 / bench clutch);
                                          # (n, N) an impedance law's setpoints
    desired_filtered_nm: np.ndarray       # (n, N) after the prefilter (what the controller got)
    measured_nm: np.ndarray               # load-cell joint torque
    true_nm: np.ndarray                   # plant's true joint torque
    current_a: np.ndarray                 # (n, N, nc) current commands
    saturated: np.ndarray                 # (n, N, nc) bool
    clutch_desired_nm: np.ndarray | None = None   # (n, N, nc)
    clutch_true_nm: np.ndarray | None = None      # (n, N, nc)
    estimate_nm: np.ndarray | None = None         # (n, N, nc) adaptive eq. 6 estimate
    v_hat: np.ndarray | None = None               # (n, M, nc) decimated
    alpha: np.ndarray | None = None               # (n, M, nc, m+1) decimated
    t_params_s: np.ndarray | None = None          # (M,)
    wall_s: float = 0.0
    info: dict = field(default_factory=dict)
    joint_position_rad: np.ndarray | None = None  # (n, N, 2) a free arm's joint angles

    def rmse_nm(self) -> np.ndarray:
        return rmse(self.t_s, np.broadcast_to(self.desired_nm, self.measured_nm.shape),
                    self.measured_nm, self.scenario.settle_s)

    def rmse_true_nm(self) -> np.ndarray:
        return rmse(self.t_s, np.broadcast_to(self.desired_nm, self.true_nm.shape),
                    self.true_nm, self.scenario.settle_s)

    def until(self, t_s: float) -> RunResult:
        """The run's first part, the samples before ``t_s`` (what a run that long would have
        logged: the loop is causal and its noise drawn per sample), for its summary; the
        supervisor's trips stay the whole run's (a trip after ``t_s`` counts)."""
        k = int(np.searchsorted(self.t_s, t_s - 1e-9 * self.scenario.dt_s))

        def cut(a, axis):
            if a is None:
                return None
            return a[:k] if axis == 0 or a.ndim == 1 else a[:, :k]
        info = {key: v for key, v in self.info.items()
                if key not in ('max_abs_current_a_all', 'saturated_fraction_all')}
        info['duration_s'] = float(t_s)
        return dataclasses.replace(
            self, t_s=self.t_s[:k], desired_nm=cut(self.desired_nm, 1),
            desired_filtered_nm=cut(self.desired_filtered_nm, 1),
            measured_nm=cut(self.measured_nm, 1), true_nm=cut(self.true_nm, 1),
            current_a=cut(self.current_a, 1), saturated=cut(self.saturated, 1),
            clutch_desired_nm=cut(self.clutch_desired_nm, 1),
            clutch_true_nm=cut(self.clutch_true_nm, 1), estimate_nm=cut(self.estimate_nm, 1),
            joint_position_rad=cut(self.joint_position_rad, 1), info=info)

    def summary(self, lane: int = 0, from_s: float | None = None) -> dict:
        """One lane's result, the JSON object of summary.json (RMSE, its parts, flags), scored
        after the scenario's settle window (``from_s``: from this time on instead)."""
        sc = self.scenario
        if from_s is not None:
            sc = dataclasses.replace(sc, settle_s=float(from_s))
        amp = sc.amplitude_nm
        win = settle_mask(self.t_s, sc.settle_s)
        des = np.broadcast_to(self.desired_nm, self.measured_nm.shape)
        r = float(rmse(self.t_s, des, self.measured_nm, sc.settle_s)[lane])
        rt = float(rmse(self.t_s, des, self.true_nm, sc.settle_s)[lane])
        err = (self.measured_nm[lane] - np.broadcast_to(
            self.desired_nm, self.measured_nm.shape)[lane])[win]
        low, high = band_rms(self.t_s[win], err, TRACKING_BAND_HZ)
        out = {
            'scenario': sc.name, 'controller': self.controller, 'rate_hz': sc.rate_hz,
            'duration_s': float(self.info.get('duration_s', self.t_s[-1] + sc.dt_s)),
            'rmse_nm': r, 'rmse_true_nm': rt,
            'settle_s': sc.settle_s,
            # the RMSE's two parts: rmse^2 = bias^2 + dynamic^2
            'bias_nm': float(np.mean(err)), 'dynamic_rms_nm': float(np.std(err)),
            'rmse_below_band_nm': low, 'rmse_above_band_nm': high, 'band_hz': TRACKING_BAND_HZ,
            'max_abs_current_a': float(self.info['max_abs_current_a_all'][lane]
                                       if 'max_abs_current_a_all' in self.info
                                       else np.max(np.abs(self.current_a[lane]))),
            'saturated_fraction': float(self.info['saturated_fraction_all'][lane]
                                        if 'saturated_fraction_all' in self.info
                                        else np.mean(self.saturated[lane])),
            'amplitude_nm': amp,
            'rmse_fraction_of_amplitude': r / amp if amp > 0 else None,
            'wall_s': self.wall_s,
        }
        # the flags of a bag's analysis (analysis/run_flags.py) that an offline run can have
        limits = self.info.get('current_limits_a')
        at = {}
        if limits is not None:
            t_ns = np.round(self.t_s * 1e9).astype(np.int64)
            for k, c in enumerate(self.info['clutch_names']):
                a = (np.abs(self.current_a[lane, :, k]) >= 0.999 * limits[k]) & win
                at[c] = longest_run_s(a, t_ns)
        tripped = self.info.get('supervisor_tripped_all')
        out['flags'] = {'clutch_at_limit_s': at,
                        'clutch_at_limit': any(v >= AT_LIMIT_S for v in at.values()),
                        'supervisor_trips': int(tripped[lane]) if tripped is not None else 0}
        out['run_ok'] = not (out['flags']['clutch_at_limit'] or out['flags']['supervisor_trips'])
        out.update({k: v for k, v in self.info.items()
                    if k not in ('max_abs_current_a_all', 'saturated_fraction_all', 'duration_s',
                                 'supervisor_tripped_all', 'current_limits_a',
                                 'clutch_names', 'pid_gains_all')})
        if 'pid_gains_all' in self.info:
            out['pid_gains'] = {k: v[lane] for k, v in self.info['pid_gains_all'].items()}
        if 'lane_groups' in self.info:       # this lane's group's seed
            out['seed'] = self.info['seed'][lane // self.info['lanes_per_group']]
        return out


class _CommandDelay:
    """The loop's actuation delay: ``push(command)`` returns the command of d samples ago
    (zeros at the start), so a command computed at t_k acts from t_(k+d) (scenarios.yaml)."""

    def __init__(self, d: int, shape):
        self.buf = [np.zeros(shape) for _ in range(d)]

    def push(self, command):
        if not self.buf:
            return command
        out = self.buf.pop(0)
        self.buf.append(np.array(command, dtype=float).reshape(out.shape))
        return out


class _ArmLanes:
    """The arm's control sample: the very object the torque_controller node drives
    (control/arm_loop.py). ``step(k, m)`` -> (currents, desired joint-1 torque, desired clutch
    torques, saturated, estimates), each (n, ...) as run_closed_loop logs them. A joint whose
    reference is an impedance law (``laws[j]``) gets its setpoint from the sample ``m``, at
    t_k = k * dt; ``setpoint_nm`` (n, N, 2) keeps every setpoint given."""

    def __init__(self, loop: ArmTorqueLoop, ref_in: np.ndarray, ref2: np.ndarray, n: int,
                 laws=(None, None), dt: float | None = None):
        if any(laws) and not dt:
            raise ValueError('_ArmLanes: an impedance law needs the sample period dt')
        self.loop, self.ctl = loop, loop.controller
        self.refs, self.laws, self.dt = (ref_in, ref2), laws, dt
        self.sp = np.empty((n, 2))
        self.setpoint_nm = np.empty((n, len(ref_in), 2)) if any(laws) else None

    def step(self, k: int, m):
        loop = self.loop
        for j, law in enumerate(self.laws):
            if law is None:
                self.sp[:, j] = self.refs[j][k]
            else:
                self.sp[:, j] = law.torque_nm(k * self.dt, m.joint_pos_rad[:, j],
                                              m.joint_vel_rad_s[:, j])
        if self.setpoint_nm is not None:
            self.setpoint_nm[:, k, :] = self.sp
        slip = clutch_slip(m.motor_vel_rad_s, m.joint_vel_rad_s)
        i = loop.step(self.sp, m.field_t, slip, m.load_cell_nm)
        return (i, loop.joint_des_nm[:, 0], loop.clutch_des_nm, loop.saturated,
                loop.estimate_nm)


class _BenchLanes:
    """The bench's control sample: one clutch, whose torque is the joint torque (no
    allocator); the same ``step(k, m)`` as :class:`_ArmLanes`, shaped (n, 1) per clutch."""

    def __init__(self, controller, cp, p1, p2, fluid, dt, ilim, n, pid_gains, zero, ref_in):
        lanes = len(p1)
        if controller == 'adaptive':
            self.ctl = AdaptiveController(cp.adaptive, p1, p2, fluid, dt, n=lanes,
                                          current_limit_a=ilim)
        else:
            gains = PidGains(*(np.broadcast_to(np.asarray(g, float), (n,)).copy()
                               for g in (pid_gains.kp_a_per_nm, pid_gains.ki_a_per_nm_s,
                                         pid_gains.kd_a_s_per_nm)))
            self.ctl = PidController(gains, p1, p2, fluid, dt, ilim, n=lanes, settings=cp.pid)
        self.adaptive = controller == 'adaptive'
        self.pref = SetpointPrefilter(cp.prefilter, dt, n=n)
        self.x_in = np.empty(n)
        self.n, self.zero, self.ref_in = n, zero, ref_in

    def step(self, k: int, m):
        n, ctl = self.n, self.ctl
        self.x_in[:] = self.ref_in[k]
        y, dy = self.pref.step(self.x_in)
        slip = np.ascontiguousarray(m.motor_vel_rad_s, dtype=float).reshape(n)
        if self.adaptive:
            i = ctl.step(np.ascontiguousarray(m.field_t[:, 0] - self.zero), slip, y, dy)
            estimate = ctl.estimate_nm.reshape(n, 1)
        else:
            i = ctl.step(np.ascontiguousarray(m.load_cell_nm[:, 0]), slip, y, dy)
            estimate = None
        return i.reshape(n, 1), y, y.reshape(n, 1), ctl.saturated.reshape(n, 1), estimate


def _tile_clutch(values, n):
    return np.tile(np.asarray(values, dtype=float), n)


def calibrate_on(plant, clutches, **settings):
    """The calibration procedure on ``plant`` (ArmPlant, n = 1) as the torque_controller runs
    it over topics (runtime/calibration.py): its first sample read only, then each sample
    observed before the next command, the sample it ends at answered with 0 A. Returns the
    Calibration; the plant is left at the loops' first sample."""
    proc = CalibrationProcedure(clutches, CLUTCH_JOINT, CLUTCH_DIR, plant.dt_s, 'arm',
                                op_torque_nm=OP_TORQUE_NM['arm'], **settings)
    m, started = plant.measure(), False
    while True:
        if started:
            proc.observe(m.field_t[0], m.load_cell_nm[0])
        started = True
        done = proc.done
        plant.step((np.zeros(len(clutches)) if done else proc.command())[None, :])
        m = plant.measure()
        if done:
            return proc.result(source='calibrate_first (offline lab day)')


class _Log:
    """The per-sample arrays of one run, (n, N) or (n, N, nc), filled by :meth:`record`; the
    adaptive parameters every ``decimation``-th sample when ``params`` is set."""

    def __init__(self, n: int, steps: int, nc: int, adaptive: bool, params: bool,
                 decimation: int, m_deg: int):
        self.des_f, self.meas, self.true = (np.empty((n, steps)) for _ in range(3))
        self.cur, self.cdes, self.ctrue = (np.empty((n, steps, nc)) for _ in range(3))
        self.sat = np.empty((n, steps, nc), dtype=bool)
        self.est = np.empty((n, steps, nc)) if adaptive else None
        self.pos = None                 # joint angles (n, N, 2), rad: set for a free arm
        self.decimation = decimation
        n_par = (steps + decimation - 1) // decimation
        self.vh = np.empty((n, n_par, nc)) if params else None
        self.al = np.empty((n, n_par, nc, m_deg + 1)) if params else None

    def record(self, k: int, m, tr, sample, ctl) -> None:
        """Sample k: the sensors ``m``, the truth ``tr``, the control sample's outputs."""
        i, des, clutch_des, saturated, estimate = sample
        n, nc = i.shape
        self.des_f[:, k] = des
        self.meas[:, k] = m.load_cell_nm[:, 0]
        self.true[:, k] = tr.joint_torque_nm[:, 0]
        self.cdes[:, k, :] = clutch_des
        self.ctrue[:, k, :] = tr.clutch_torque_nm
        self.cur[:, k, :] = i
        self.sat[:, k, :] = saturated
        if self.est is not None:
            self.est[:, k, :] = estimate
        if self.pos is not None:
            self.pos[:, k, :] = m.joint_pos_rad
        if self.vh is not None and k % self.decimation == 0:
            kk = k // self.decimation
            self.vh[:, kk, :] = ctl.v_hat.reshape(n, nc)
            self.al[:, kk, :, :] = ctl.alpha.reshape(n, nc, -1)

    def every(self, e: int) -> None:
        """Keep every e-th sample: the data as logged (the RMSE is computed on these)."""
        if e > 1:
            for name in ('des_f', 'meas', 'true', 'cur', 'sat', 'cdes', 'ctrue', 'est', 'pos'):
                a = getattr(self, name)
                setattr(self, name, None if a is None else a[:, ::e])


def _controller_view(pps, plant: str):
    """What the controllers know of the plant (geometry, limits, data-sheet fluid), which the
    lane groups ``pps`` must share: the drawn values are the plant's, not the controller's."""
    def view(pp):
        cs = pp.arm.clutches if plant == 'arm' else [pp.bench.clutch]
        return [(c.name, c.p1_m3, c.p2_nm_s, c.current_limit_a, c.capacity_datasheet_nm,
                 c.fluid_datasheet.table()[1].tobytes()) for c in cs] + (
            [pp.arm.spring_torque_nm] if plant == 'arm' else [])
    v0 = view(pps[0])
    for k, pp in enumerate(pps[1:], 1):
        if view(pp) != v0:
            raise ValueError(f'plant_params[{k}]: its clutches\' geometry, limits or data-sheet '
                             'fluid differ from [0]; lane groups share the controller')


def _plant_and_clutches(sc, pp, n, seed, calibration, calibrate_first):
    """The scenario's plant (the arm in its ``plant_mode``, blocked on its load cells or free,
    or the bench at the scenario's control rate), its clutches, and the calibration (made here
    with ``calibrate_first``); ``pp`` a PlantParams, or a list of them (lane groups of n lanes,
    ``seed`` a list). ValueError if the plant's rate is not the scenario's."""
    groups = isinstance(pp, list)
    if groups:
        _controller_view(pp, sc.plant)
    pps = pp if groups else [pp]
    if sc.plant == 'arm':
        arms = [p.arm for p in pps]
        plant = ArmPlant(arms if groups else arms[0], n=n, seed=seed, mode=sc.plant_mode)
        clutches = pps[0].arm.clutches
        if calibrate_first is not None:
            if groups:
                raise ValueError('calibrate_first: one arm, not lane groups (calibrate them '
                                 'with experiments.calibrate.calibrate_many)')
            if n != 1 or calibration is not None:
                raise ValueError('calibrate_first: one arm (n = 1), and no calibration given')
            if sc.plant_mode != 'blocked':
                raise ValueError(f'calibrate_first: the calibration needs the outputs blocked; '
                                 f'scenario {sc.name} runs the arm {sc.plant_mode}')
            calibration = calibrate_on(plant, clutches, **calibrate_first)
    else:
        benches = [replace(p.bench, dt_s=sc.dt_s) for p in pps]
        plant = BenchPlant(benches if groups else benches[0], n=n, seed=seed)
        clutches = [pps[0].bench.clutch]
    if abs(1.0 / plant.dt_s - sc.rate_hz) > 1e-6 * sc.rate_hz:
        raise ValueError(f'scenario {sc.name}: rate_hz {sc.rate_hz:g} does not match the '
                         f'{sc.plant} plant (1/dt_s = {1.0 / plant.dt_s:g} Hz)')
    return plant, clutches, calibration


def _control_lanes(sc, controller, pp, cp, clutches, dt, t, n, pid_gains, calibration):
    """The control sample of the arm (_ArmLanes) or the bench (_BenchLanes)."""
    def series(ref, lead_s=0.0):
        return (np.zeros(len(t)) if is_impedance(ref)
                else np.asarray(ref(t + lead_s)[0], dtype=float))
    ref_in = series(sc.reference, sc.reference_lead_s)
    if sc.plant == 'arm':
        loop = ArmTorqueLoop(controller, pp.arm, cp, dt, n=n, pid_gains=pid_gains,
                             calibration=calibration)
        laws = tuple(r if is_impedance(r) else None for r in (sc.reference, sc.joint2_reference))
        return _ArmLanes(loop, ref_in, series(sc.joint2_reference), n, laws, dt)
    fluid = clutches[0].fluid_datasheet
    zero = np.zeros(n * len(clutches))
    if calibration is not None:
        fluid, zero = per_arm_curves(calibration, [c.name for c in clutches], n)
    p1, p2, ilim = (_tile_clutch([getattr(c, a) for c in clutches], n)
                    for a in ('p1_m3', 'p2_nm_s', 'current_limit_a'))
    return _BenchLanes(controller, cp, p1, p2, fluid, dt, ilim, n, pid_gains, zero, ref_in)


def _run_info(sc, controller, cp, clutches, lanes, log, pid_gains, n, seed, steps, dt,
              calibration, calibrate_first) -> dict:
    """RunResult.info: the run's settings and what every command (not only the logged) did."""
    info = {'seed': seed, 'n': n, 'steps': steps, 'log_rate_hz': sc.rate_hz / sc.log_every,
            'duration_s': steps * dt,
            'current_limits_a': [c.current_limit_a for c in clutches],
            'clutch_names': [c.name for c in clutches],
            'calibrate_first': calibrate_first is not None}
    if sc.plant == 'arm' and lanes.loop.supervisor is not None:
        info['supervisor_tripped_all'] = lanes.loop.supervisor.tripped.tolist()
    info['max_abs_current_a_all'] = np.max(np.abs(log.cur), axis=(1, 2)).tolist()
    info['saturated_fraction_all'] = np.mean(log.sat, axis=(1, 2)).tolist()
    if controller == 'pid':
        # each lane's gains (summary(lane) keeps its own)
        info['pid_gains_all'] = {k: np.broadcast_to(np.asarray(getattr(pid_gains, k), float),
                                                    (n,)).tolist()
                                 for k in ('kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm')}
    info['calibrated'] = calibration is not None
    if controller == 'adaptive' and n == 1:
        a = cp.adaptive
        info['adaptive_gains'] = {'a_per_s': a.a_per_s, 'nu': a.nu, 'kappa': a.kappa, 'm': a.m,
                                  'robust': a.robust.enabled}
        info['final_v_hat'] = np.asarray(lanes.ctl.v_hat).tolist()
        info['final_alpha'] = lanes.ctl.alpha.tolist()
    return info


def run_closed_loop(scenario: Scenario | str, controller: str = 'adaptive', *, n: int = 1,
                    seed: int = 0, duration_s: float | None = None,
                    pid_gains: PidGains | None = None,
                    plant_params=None, controller_params=None, record_params: bool = True,
                    param_decimation: int = 10, calibration=None,
                    calibrate_first: dict | None = None) -> RunResult:
    """Run ``n`` copies of the scenario's closed loop; see the module docstring.

    Lane groups: ``plant_params`` a list of G PlantParams (e.g. a study's draws), ``seed`` a
    list of G seeds, ``calibration`` None or a list of G: n lanes per group, G*n in all, lane
    g*n + j of group g. Each lane computes what it would alone (model/plant.py)."""
    sc = get_scenario(scenario) if isinstance(scenario, str) else scenario
    if controller not in CONTROLLERS:
        raise ValueError(f'controller: must be one of {CONTROLLERS}, got {controller!r}')
    groups = isinstance(plant_params, (list, tuple))
    pp = list(plant_params) if groups else (plant_params or load_plant_params())
    cp = controller_params or load_controller_params(plant=sc.plant,
                                                     section=sc.controller_section or None)
    plant, clutches, calibration = _plant_and_clutches(sc, pp, n, seed, calibration,
                                                       calibrate_first)
    per_group = n
    if groups:
        if calibration is not None:
            if not isinstance(calibration, (list, tuple)) or len(calibration) != len(pp):
                raise ValueError(f'calibration: one per lane group ({len(pp)}), got '
                                 f'{type(calibration).__name__}')
            calibration = [c for c in calibration for _ in range(n)]
        pp, n = pp[0], plant.n          # the controllers: one per lane, as the plant's
    elif isinstance(calibration, (list, tuple)):
        raise ValueError('calibration: a list is for lane groups (plant_params a list)')
    dt = plant.dt_s
    dur = sc.duration_s if duration_s is None else float(duration_s)
    if not dur > sc.settle_s:
        raise ValueError(f'duration_s: must exceed the settle window {sc.settle_s:g} s, '
                         f'got {dur:g}')
    steps = int(round(dur / dt))
    for cal in (calibration if isinstance(calibration, (list, tuple)) else [calibration]):
        if cal is not None and cal.plant != sc.plant:
            raise ValueError(f'calibration: of the {cal.plant} plant, scenario '
                             f'{sc.name} runs on the {sc.plant}')
    if controller == 'pid' and pid_gains is None:
        pid_gains = load_pid_gains(sc.name)
    t = np.arange(steps) * dt
    # the controller is fed the reference at its own tick time (scenario lead, 0 offline;
    # the ROS deployment's controller ticks on average half a period after the sample)
    lanes = _control_lanes(sc, controller, pp, cp, clutches, dt, t, n, pid_gains, calibration)
    rec_p = record_params and controller == 'adaptive'
    log = _Log(n, steps, len(clutches), controller == 'adaptive', rec_p, param_decimation,
               cp.adaptive.m)
    if sc.plant == 'arm' and sc.plant_mode == 'free':
        log.pos = np.empty((n, steps, 2))
    pending = _CommandDelay(sc.delay_samples, (n, len(clutches)))
    t0 = time.perf_counter()
    for k in range(steps):
        m = plant.measure()
        sample = lanes.step(k, m)
        log.record(k, m, plant.truth(), sample, lanes.ctl)
        plant.step(pending.push(sample[0]))
    wall = time.perf_counter() - t0
    info = _run_info(sc, controller, cp, clutches, lanes, log, pid_gains, n, seed, steps, dt,
                     calibration, calibrate_first)
    if groups:
        info['lane_groups'] = len(plant.lane_groups)
        info['lanes_per_group'] = per_group
    t_params = t[::param_decimation] if rec_p else None
    e = sc.log_every
    log.every(e)
    ref1 = (lanes.setpoint_nm[:, :, 0] if is_impedance(sc.reference)
            else np.asarray(sc.reference(t)[0], dtype=float))
    if e > 1:
        t, ref1 = t[::e], ref1[..., ::e]
    res = RunResult(sc, controller, t, ref1, log.des_f, log.meas, log.true, log.cur, log.sat,
                    log.cdes, log.ctrue, log.est, log.vh, log.al, t_params, wall, info)
    # the one made here with calibrate_first (lane groups: the list given, one per group)
    res.calibration = calibration[::per_group] if groups and calibration else calibration
    res.joint_position_rad = log.pos
    return res


def run_deployed(scenario: str, controller: str, deployment: str = 'paper', *, seed: int = 0,
                 duration_s=None, pid_gains_path=None, n: int = 1, calibration=None,
                 calibrate_first: dict | None = None, plant_params=None,
                 pid_gains: PidGains | None = None,
                 sigma_per_s: float | None = None) -> RunResult:
    """run_closed_loop in a deployment's loop (experiments/deployment.py: the paper's platform
    or the ROS deployment's twin), with the controllers calibrated if ``calibration``
    (control.calibration.Calibration) is given; ``plant_params`` (default the shipped plant),
    ``pid_gains`` (default pid_gains.yaml's entry); ``sigma_per_s`` (1/s) overrides the adaptive
    law's sigma-modification (controller.yaml robust.sigma_per_s; None: the config's)."""
    sc = dep.scenario_for(get_scenario(scenario), deployment)
    cp = dep.controller_params_for(load_controller_params(
        plant=sc.plant, section=sc.controller_section or None), deployment)
    if sigma_per_s is not None:
        cp = with_sigma(cp, sigma_per_s)
    gains = (pid_gains or load_pid_gains(dep.pid_key(scenario, deployment), pid_gains_path)
             if controller == 'pid' else None)
    res = run_closed_loop(sc, controller, n=n, seed=seed, duration_s=duration_s,
                          pid_gains=gains, controller_params=cp, calibration=calibration,
                          calibrate_first=calibrate_first, plant_params=plant_params)
    res.info['deployment'] = deployment
    return res


def with_sigma(cp, sigma_per_s: float):
    """ControllerParams ``cp`` with the adaptive law's sigma-modification at ``sigma_per_s``
    (1/s, >= 0; 0 = off). It acts in the robust modification of control/adaptive.py, which must
    be enabled (controller.yaml robust.enabled)."""
    sigma = float(sigma_per_s)
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f'sigma_per_s: must be finite and >= 0 (1/s), got {sigma_per_s}')
    r = cp.adaptive.robust
    if sigma > 0 and not r.enabled:
        raise ValueError('sigma_per_s: the robust modification is off (controller.yaml '
                         'robust.enabled: false); the sigma-modification is part of it')
    return replace(cp, adaptive=replace(cp.adaptive, robust=replace(r, sigma_per_s=sigma)))
