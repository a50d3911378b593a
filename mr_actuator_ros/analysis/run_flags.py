"""What went wrong in a recorded run, judged from the bag alone: a clutch sat at its current limit,
the supervisor tripped, the recorder dropped or lost messages, the loop gave up control samples
(counted; its overruns too), the recorder lagged, the
lockstep faulted. ``summary.json`` and ``mr_arm analyze`` carry these flags and ``run_ok``."""
from __future__ import annotations

import json

import numpy as np

from ..model import CLUTCHES

AT_LIMIT_S = 0.1        # a clutch at its current limit this long (continuously) is flagged, s
LOOP_DROP_FRAC = 0.01   # control samples the loop gave up (realtime), above this fraction: flagged


def _int(values: dict, key: str) -> int:
    try:
        return int(float(values.get(key, 0)))
    except (TypeError, ValueError):
        return 0


def longest_run_s(at: np.ndarray, t_ns: np.ndarray) -> float:
    """Longest stretch of consecutive True samples, s (first to last sample of the stretch)."""
    if not at.any():
        return 0.0
    idx = np.flatnonzero(np.diff(np.concatenate(([0], at.view(np.int8), [0]))))
    starts, ends = idx[::2], idx[1::2] - 1
    return float(max(t_ns[e] - t_ns[s] for s, e in zip(starts, ends)) * 1e-9)


def run_flags(data, limits_a, window=None) -> dict:
    """Flags of a bag (analysis.bag_loading.BagData); ``limits_a`` the clutches' current
    limits (A, CLUTCHES order); ``window(t_ns) -> bool mask`` restricts the at-limit check to
    the metric window (default: the whole bag)."""
    at_limit = {}
    for k, c in enumerate(CLUTCHES):
        cur = data.currents.get(c)
        if cur is None or cur.t_ns.size == 0:
            continue
        at = np.abs(cur.value) >= 0.999 * limits_a[k]
        if window is not None:
            at &= window(cur.t_ns)
        at_limit[c] = longest_run_s(at, cur.t_ns)
    ctl = data.controller_diagnostics
    trips = max((_int(v, 'supervisor_trips') for v in ctl.values()), default=0)
    ctl_dropped = max((_int(v, 'dropped_samples') for v in ctl.values()), default=0)
    ctl_overruns = max((_int(v, 'overruns') for v in ctl.values()), default=0)
    ctl_samples = max((_int(v, 'control_samples') for v in ctl.values()), default=0)
    drop_frac = ctl_dropped / (ctl_samples + ctl_dropped) if ctl_samples + ctl_dropped else 0.0
    sim = data.sim_diagnostics or {}
    rec_dropped = rec_lost = 0
    for key in ('recorder_dropped', 'recorder_lost_upstream'):
        raw = data.custom_data.get(key)
        try:
            n = sum(json.loads(raw).values()) if raw else 0
        except (ValueError, AttributeError, TypeError):
            n = 0
        if key == 'recorder_dropped':
            rec_dropped = n
        else:
            rec_lost = n
    lag_ok = data.recording_timing()['recorder_lag_ok']
    flags = {
        'clutch_at_limit_s': at_limit,
        'clutch_at_limit': any(v >= AT_LIMIT_S for v in at_limit.values()),
        'supervisor_trips': trips,
        'recorder_dropped': rec_dropped, 'recorder_lost_upstream': rec_lost,
        'controller_dropped_samples': ctl_dropped, 'controller_dropped_fraction': drop_frac,
        'loop_overruns': ctl_overruns + _int(sim, 'overruns'),
        'lockstep_faults': _int(sim, 'lockstep_faults'),
        'recorder_lag_ok': lag_ok,
        'error_reports': dict(data.diagnostics_errors),
        'undecodable_messages': dict(getattr(data, 'undecodable', {}) or {}),
        'refused_inputs': max([_int(v, 'refused_messages') for v in ctl.values()]
                              + [_int(sim, 'refused_messages')], default=0),
        # the sensorless (adaptive) controller on the datasheet curve and raw Hall readings: a
        # setup to report beside the figures, not a fault of the run
        'uncalibrated_sensorless': data.controller == 'adaptive'
                                   and data.calibration['source'] == 'none',
    }
    problems = []
    if flags['clutch_at_limit']:
        worst = max(at_limit, key=at_limit.get)
        problems.append(f'{worst} at its current limit for {at_limit[worst]:.2f} s')
    if trips:
        problems.append(f'supervisor tripped {trips} time(s)')
    if rec_dropped + rec_lost:
        problems.append(f'the recorder dropped {rec_dropped} and lost {rec_lost} messages')
    if drop_frac > LOOP_DROP_FRAC:
        problems.append(f'the loop gave up {100 * drop_frac:.1f} % of its control samples '
                        '(late timer callbacks)')
    if flags['lockstep_faults']:
        problems.append(f"{flags['lockstep_faults']} lockstep faults")
    if lag_ok is False:
        problems.append('the recorder lagged (log times suspect)')
    if flags['undecodable_messages']:
        problems.append('undecodable messages in the bag (skipped): ' + ', '.join(
            f'{t} {n}' for t, n in sorted(flags['undecodable_messages'].items())))
    if flags['refused_inputs']:
        problems.append(f"{flags['refused_inputs']} malformed messages refused by the nodes")
    flags['problems'] = problems
    flags['run_ok'] = not problems
    return flags
