"""Per-run analysis of a loaded bag: tracking RMSE per joint, estimate error per clutch.

- error = desired - measured (e_T = T_d - T of eq. 7); RMSE = sqrt(mean(error^2)) over the
  window (:mod:`.alignment`), ``t_end`` the last setpoint of the joint (of any joint for the
  clutch metrics).
- sensorless-estimate error (eq. 6's T_hat against the true clutch torque) = estimate - truth;
  reported as RMSE and mean (the estimator's bias), NaN-free samples only (the PID publishes NaN
  estimates: its metrics are ``None``).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..model import CLUTCHES, JOINTS
from ..scenarios import get_scenario
from .alignment import interp, window_mask, zoh
from .bag_loading import JOINT_STATES, AnalysisError, BagData, load_bag, setpoint_topic, truth_name
from .metrics import TRACKING_BAND_HZ, band_rms


def _rms(x: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(x ** 2))) if x.size else None


@dataclass
class JointTracking:
    """Per joint: series for plots (t_s relative to t0) and the metrics over the window."""
    joint: str
    t_s: np.ndarray            # joint_states log times - t0, s
    desired_nm: np.ndarray     # interpolated setpoint (NaN outside the setpoint stream)
    measured_nm: np.ndarray    # load cell
    window: np.ndarray         # bool
    rmse_nm: float | None
    rmse_true_nm: float | None
    n_samples: int
    true_t_s: np.ndarray | None = None
    true_nm: np.ndarray | None = None
    rmse_band_nm: tuple | None = None   # (below, above) TRACKING_BAND_HZ, load cell:
                                        # metrics.band_rms


def joint_tracking(data: BagData, joint: str, settle_s: float) -> JointTracking:
    """Load cell (and ground truth) against the desired torque of ``joint`` (rule:
    :mod:`.alignment`)."""
    if data.joint_states is None:
        raise AnalysisError(f'{data.path}: no {data.namespace}{JOINT_STATES}')
    sp = data.setpoints.get(joint)
    if sp is None:
        raise AnalysisError(f'{data.path}: no {setpoint_topic(joint, data.namespace)}')
    t0 = data.t0_ns
    js = data.joint_states
    lc = js.col(joint, 'effort')
    des, valid = interp(sp.t_ns, sp.value, js.t_ns)
    win = window_mask(js.t_ns, t0, settle_s, int(sp.t_ns[-1])) & valid & np.isfinite(lc)
    err = des[win] - lc[win]
    out = JointTracking(joint, (js.t_ns - t0) * 1e-9, des, lc, win, _rms(err), None,
                        int(win.sum()))
    if win.sum() >= 8:
        out.rmse_band_nm = band_rms(js.t_ns[win] * 1e-9, err, TRACKING_BAND_HZ)
    if data.truth is not None and joint in data.truth.names:
        tt = data.truth.col(joint, 'effort')
        d2, v2 = interp(sp.t_ns, sp.value, data.truth.t_ns)
        w2 = window_mask(data.truth.t_ns, t0, settle_s, int(sp.t_ns[-1])) & v2 & np.isfinite(tt)
        out.rmse_true_nm = _rms(d2[w2] - tt[w2])
        out.true_t_s, out.true_nm = (data.truth.t_ns - t0) * 1e-9, tt
    return out


def estimate_error(data: BagData, clutch: str, settle_s: float, align: str = 'log') -> dict:
    """controller_state torque_estimate (eq. 6) - ground-truth T_c, ZOH of the truth at the
    estimate's log time (``align='log'``, the rule of :mod:`.alignment`) or at its header
    stamp (``align='stamp'``: both nodes stamp with the ROS clock of one machine, immune to the
    recorder's receive-order skew between topics), over the window (log times).
    {estimate_rmse_nm, estimate_mean_error_nm, n_samples} (None where there is no estimate: PID,
    or no ground truth recorded)."""
    out = {'estimate_rmse_nm': None, 'estimate_mean_error_nm': None, 'n_samples': 0}
    st = data.states.get(clutch)
    if st is None or data.truth is None or truth_name(clutch) not in data.truth.names \
            or 'torque_estimate' not in st.names:
        return out
    est = st.col('torque_estimate', 'position')
    if align == 'log':
        tru, valid = zoh(data.truth.t_ns, data.truth.col(truth_name(clutch)), st.t_ns)
    elif align == 'stamp':
        o = np.argsort(data.truth.stamp_ns, kind='stable')
        tru, valid = zoh(data.truth.stamp_ns[o], data.truth.col(truth_name(clutch))[o],
                         st.stamp_ns)
    else:
        raise ValueError(f"align: must be 'log' or 'stamp', got {align!r}")
    t_end = max(int(s.t_ns[-1]) for s in data.setpoints.values())
    win = window_mask(st.t_ns, data.t0_ns, settle_s, t_end) & valid & np.isfinite(est) \
        & np.isfinite(tru)
    e = est[win] - tru[win]
    if e.size:
        out.update(estimate_rmse_nm=_rms(e), estimate_mean_error_nm=float(np.mean(e)),
                   n_samples=int(e.size))
    return out


def adapted_parameters(data: BagData, clutch: str):
    """(t_s relative to t0, v_hat (N,), alpha (N, m+1)) from controller_state, or None."""
    st = data.states.get(clutch)
    if st is None or 'v_hat' not in st.names:
        return None
    alpha_names = sorted((n for n in st.names if n.startswith('alpha_')),
                         key=lambda n: int(n.split('_')[1]))
    alpha = np.stack([st.col(n, 'position') for n in alpha_names], axis=1) if alpha_names \
        else np.zeros((st.t_ns.size, 0))
    return (st.t_ns - data.t0_ns) * 1e-9, st.col('v_hat', 'position'), alpha


def resolve_settle_s(scenario: str | None, settle_s: float | None,
                     scenarios_path=None) -> tuple[float, str]:
    """(settle_s, source): the option if given, else the scenario config's ``settle_s``, else
    (a bag that names no scenario, e.g. a plain bag_recorder run) 0 s: the whole recording."""
    if settle_s is not None:
        if not (math.isfinite(settle_s) and settle_s >= 0):
            raise AnalysisError(f'--settle-s: must be a finite number >= 0, got {settle_s}')
        return float(settle_s), 'option'
    if scenario is None:
        return 0.0, 'none: the bag names no scenario (pass --scenario NAME or --settle-s S)'
    return float(get_scenario(scenario, scenarios_path).settle_s), f'scenarios.yaml:{scenario}'


@dataclass
class BagAnalysis:
    data: BagData
    scenario: str | None
    controller: str | None
    settle_s: float
    settle_source: str
    joints: dict        # joint -> JointTracking
    clutches: dict      # clutch -> estimate_error dict

    def to_json(self) -> dict:
        return {
            'path': self.data.path,
            'namespace': self.data.namespace,
            'calibration': self.data.calibration,
            'scenario': self.scenario,
            'controller': self.controller,
            'duration_s': self.data.duration_s,
            'settle_s': self.settle_s,
            'settle_source': self.settle_source,
            'custom_data': self.data.custom_data,
            'joints': {j: {'rmse_nm': jt.rmse_nm, 'rmse_true_nm': jt.rmse_true_nm,
                           'rmse_below_band_nm': jt.rmse_band_nm[0] if jt.rmse_band_nm else None,
                           'rmse_above_band_nm': jt.rmse_band_nm[1] if jt.rmse_band_nm else None,
                           'band_hz': TRACKING_BAND_HZ,
                           'n_samples': jt.n_samples} for j, jt in self.joints.items()},
            'clutches': {c: dict(v) for c, v in self.clutches.items()},
            'recording': self.data.recording_timing(),
            'time_base': self.data.time_base,
            'flags': self.flags(),
        }

    def flags(self) -> dict:
        """analysis.run_flags over this bag (the at-limit check over the metric window)."""
        from ..model import load_plant_params
        from .run_flags import run_flags
        limits = [c.current_limit_a for c in load_plant_params().arm.clutches]
        t_end = max(int(sp.t_ns[-1]) for sp in self.data.setpoints.values())
        t0 = self.data.t0_ns
        return run_flags(self.data, limits,
                         lambda t: window_mask(t, t0, self.settle_s, t_end))


def analyze_bag(path: str | os.PathLike, settle_s: float | None = None,
                scenario: str | None = None, controller: str | None = None,
                scenarios_path=None, estimate_align: str = 'log',
                namespace: str | None = None) -> BagAnalysis:
    """Load a bag and compute its metrics (module docstring). ``scenario``/``controller`` are
    fallbacks for a bag without custom_data; ``settle_s`` overrides the scenario's; ``namespace``
    the arm's, in a bag of several (bag_loading.pick_namespace)."""
    data = load_bag(path, namespace)
    scen = data.scenario or scenario
    ctrl = data.controller or controller
    s, src = resolve_settle_s(scen, settle_s, scenarios_path)
    joints = {j: joint_tracking(data, j, s) for j in JOINTS if j in data.setpoints}
    if not joints:
        _ = data.t0_ns                      # raises AnalysisError naming the topics looked for
    clutches = {c: estimate_error(data, c, s, estimate_align) for c in CLUTCHES}
    return BagAnalysis(data, scen, ctrl, s, src, joints, clutches)
