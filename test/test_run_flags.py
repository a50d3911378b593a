"""analysis.run_flags: a run's problems judged from its bag, as summary.json and `mr_arm analyze`
report them (run_ok false with the reasons); a clean run is ok."""
import json
from types import SimpleNamespace

import numpy as np

from mr_actuator_ros.analysis.run_flags import AT_LIMIT_S, longest_run_s, run_flags


def _data(at_limit_s=0.0, trips=0, dropped=0, lost=0, given_up=0, lag_ok=True, faults=0,
          controller='adaptive', calibration='file'):
    t = np.arange(2000, dtype=np.int64) * 1_000_000            # 2 s at 1 kHz
    cur = np.full(2000, 1.0)
    cur[500:500 + int(round(at_limit_s * 1000))] = 3.0          # at the 3 A limit
    currents = {c: SimpleNamespace(t_ns=t, value=cur if c == 'joint1_pos' else np.ones(2000))
                for c in ('joint1_pos', 'joint1_neg', 'joint2')}
    ctl = {'torque_controller: loop joint1_pos': {
        'supervisor_trips': str(trips), 'dropped_samples': str(given_up),
        'control_samples': str(2000 - given_up), 'overruns': '0'}}
    return SimpleNamespace(
        currents=currents, controller_diagnostics=ctl,
        sim_diagnostics={'lockstep_faults': str(faults), 'overruns': '0'},
        custom_data={'recorder_dropped': json.dumps({'/joint_states': dropped}),
                     'recorder_lost_upstream': json.dumps({'/joint_states': lost})},
        diagnostics_errors={}, recording_timing=lambda: {'recorder_lag_ok': lag_ok},
        controller=controller, calibration={'source': calibration})


LIMITS = [3.0, 3.0, 3.0]


def test_a_clean_run_is_ok():
    f = run_flags(_data(), LIMITS)
    assert f['run_ok'] and f['problems'] == [] and not f['clutch_at_limit']


def test_each_problem_is_flagged_with_its_reason():
    cases = [
        (dict(at_limit_s=0.25), 'joint1_pos at its current limit for 0.25 s'),
        (dict(trips=1), 'supervisor tripped 1 time'),
        (dict(dropped=3), 'the recorder dropped 3 and lost 0 messages'),
        (dict(lost=2), 'the recorder dropped 0 and lost 2 messages'),
        (dict(given_up=100), 'the loop gave up 5.0 % of its control samples'),
        (dict(faults=1), '1 lockstep faults'),
        (dict(lag_ok=False), 'the recorder lagged'),
    ]
    for kwargs, reason in cases:
        f = run_flags(_data(**kwargs), LIMITS)
        assert not f['run_ok'], kwargs
        assert any(p.startswith(reason) for p in f['problems']), (kwargs, f['problems'])


def test_below_the_thresholds_is_not_a_problem():
    f = run_flags(_data(at_limit_s=AT_LIMIT_S - 0.02, given_up=10), LIMITS)  # 0.5 % given up
    assert f['run_ok'], f['problems']
    # the at-limit check honours the metric window
    f = run_flags(_data(at_limit_s=0.3), LIMITS, window=lambda t: t >= 1_000_000_000)
    assert f['run_ok'] and f['clutch_at_limit_s']['joint1_pos'] == 0.0


def test_longest_run():
    t = np.arange(10, dtype=np.int64) * 1_000_000
    at = np.array([0, 1, 1, 0, 1, 1, 1, 1, 0, 1], dtype=bool)
    assert abs(longest_run_s(at, t) - 0.003) < 1e-12
    assert longest_run_s(np.zeros(10, dtype=bool), t) == 0.0


def test_a_sensorless_run_without_calibration_is_marked_not_failed():
    assert run_flags(_data(calibration='none'), LIMITS)['uncalibrated_sensorless'] is True
    for kw in (dict(), dict(controller='pid', calibration='none'), dict(calibration='unknown')):
        f = run_flags(_data(**kw), LIMITS)
        assert f['uncalibrated_sensorless'] is False and f['run_ok'], kw
    f = run_flags(_data(calibration='none'), LIMITS)
    assert f['run_ok'] and f['problems'] == []


def test_recorder_lag_is_judged_only_where_the_analysis_uses_log_times():
    """A lockstep bag aligns on its header stamps: a recorder logging 40 ms late (a loaded host)
    flags a wall-clock bag's figures, not a simulated-time one's."""
    from mr_actuator_ros.analysis.bag_loading import LOG_LAG_WARN_MS, BagData
    late = np.full(1000, 8.0 * LOG_LAG_WARN_MS, dtype=np.float32)
    for base, ok in (('log', False), ('stamp', None)):
        data = BagData(path='x', custom_data={}, first_ns=0, last_ns=1, log_lag_ms=late,
                       time_base=base)
        timing = data.recording_timing()
        assert timing['recorder_lag_ok'] is ok and timing['log_lag_p99_ms'] == 40.0, base
    prompt = BagData(path='x', custom_data={}, first_ns=0, last_ns=1,
                     log_lag_ms=np.full(10, 1.0, dtype=np.float32))
    assert prompt.recording_timing()['recorder_lag_ok'] is True
