"""The installed arm_sim and torque_controller as separate processes over DDS in realtime mode
(wall clocks), one behaviour per test: a joint-1 sinusoid published by the test moves the joint;
/diagnostics reports each loop OK and accounts for every control sample; killing the simulator
makes the controller report ERROR and command 0 A within its field timeout. Realtime results
depend on the host's timing, so these assert contract and safety properties only; tracking
accuracy is judged in lockstep (test_lockstep_ros.py)."""
import math
import signal
import time
import pytest

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosutil import (clutch_currents, clutch_states, joint_sample, latest_status,
                     needs_install, status_values)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros.analysis.metrics import TRACKING_BAND_HZ, band_rms
from mr_actuator_ros.model import CLUTCHES

pytestmark = [pytest.mark.ros, needs_install]

AMPLITUDE_NM = 6.0          # as scenario 2dof_sine_1hz
FREQ_HZ = 1.0
SETTLE_S = 4.0              # as the scenario's settle window
MEASURE_S = 4.0
FIELD_TIMEOUT_S = 0.1        # torque_controller.yaml's default


def _drain(probe, collections, quiet_s=0.2, timeout_s=5.0):
    """Spin until no collection has grown for ``quiet_s`` (the probe has taken its backlog)."""
    end = time.monotonic() + timeout_s
    sizes, still = None, time.monotonic()
    while time.monotonic() < end:
        now = [len(v) for v in collections.values()]
        if now != sizes:
            sizes, still = now, time.monotonic()
        elif time.monotonic() - still > quiet_s:
            return
        probe.spin_for(0.02)


def _values(st) -> dict:
    """A DiagnosticStatus's numeric key/values."""
    assert st is not None, 'no controller diagnostics yet'
    out = {}
    for kv in st.values:
        try:
            out[kv.key] = float(kv.value)
        except ValueError:          # mode, scheduling, deployment, timing, calibration, ...
            pass
    return out


def _start(procs, probe):
    """arm_sim and torque_controller, connected:
    (joint_states, diagnostics, setpoint publisher)."""
    # lossy: a probe behind a loaded host takes the newest samples, never a backlog of seconds
    js = probe.collect(JointState, '/mr_arm/sensors', 200, raw=True, lossy=True)
    diags = probe.collect(DiagnosticArray, '/diagnostics', 50)
    sp_pub = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    procs.start('arm_sim', params={'seed': 1})
    # supervisor off: on wall clocks a starved host can ring the loop and trip it (its own tests:
    # test_supervisor*.py); here the timing diagnostics and the fail-safe are under test
    procs.start('torque_controller', params={'mode': 'adaptive',
                                             'field_timeout_s': FIELD_TIMEOUT_S,
                                             'supervisor': False})
    assert probe.spin_until(lambda: len(js) > 100 and sp_pub.get_subscription_count() > 0, 30.0), \
        'sim and controller not connected'
    return js, diags, sp_pub


def _stream(procs, probe) -> float:
    """The sinusoid at 1 kHz from the test's own publisher process (setpoint_streamer.py:
    absolute times, SCHED_FIFO like torque_reference); its t0 on the system clock, the one arm_sim
    stamps its samples with."""
    procs.start('setpoint_streamer', str(AMPLITUDE_NM), str(FREQ_HZ),
                python_module='setpoint_streamer')
    log = procs.log_dir / 'setpoint_streamer.log'
    assert probe.spin_until(lambda: log.exists() and 't0 ' in log.read_text(), 20.0), 'streamer'
    return float(log.read_text().split('t0 ', 1)[1].split()[0])


def test_a_sinusoid_setpoint_swings_the_joint(ros):
    procs, probe = ros
    js, _, _ = _start(procs, probe)
    t0 = _stream(procs, probe)
    n_js0 = len(js)
    probe.spin_for(SETTLE_S + MEASURE_S)
    # a probe slowed by the host catches up first: samples up to the window's end taken
    end = t0 + SETTLE_S + MEASURE_S
    assert probe.spin_until(lambda: joint_sample(js[-1])[0] >= end, 30.0), 'samples stop'
    parsed = [joint_sample(raw) for raw in js[n_js0:]]
    t_js = np.array([p[0] for p in parsed])
    eff = np.array([p[4][0] for p in parsed])
    keep = t_js > t0 + SETTLE_S
    desired = AMPLITUDE_NM * np.sin(2 * math.pi * FREQ_HZ * (t_js[keep] - t0))
    rmse = float(np.sqrt(np.mean((eff[keep] - desired) ** 2)))
    low, high = band_rms(t_js[keep], eff[keep] - desired, TRACKING_BAND_HZ)
    # enough of the window to see the swing (how many samples arrive is the host's: a loaded
    # machine makes arm_sim give up steps and the probe fall behind)
    assert keep.sum() > 100 and np.ptp(t_js[keep]) > 0.75 * MEASURE_S, (keep.sum(),
                                                                         np.ptp(t_js[keep]))
    print(f"realtime over-ROS RMSE {rmse:.3f} N*m: below / above {TRACKING_BAND_HZ:g} Hz "
          f"{low:.3f} / {high:.3f} (host-dependent: reported, not judged)")
    # the loop is closed and drives the joint with the setpoint: the load cell's component at
    # the setpoint's frequency (least squares on sin and cos) has its amplitude within a factor
    # 1.5 and lags it by less than 45 deg; a loop ringing at another frequency has none
    w = 2 * math.pi * FREQ_HZ * (t_js[keep] - t0)
    basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
    (s_c, c_c, _), *_ = np.linalg.lstsq(basis, eff[keep], rcond=None)
    amp, lag_deg = math.hypot(s_c, c_c), -math.degrees(math.atan2(c_c, s_c))
    print(f'load cell at {FREQ_HZ:g} Hz: {amp:.3f} N*m, lag {lag_deg:.1f} deg')
    assert AMPLITUDE_NM / 1.5 < amp < 1.5 * AMPLITUDE_NM and abs(lag_deg) < 45.0, (amp, lag_deg)
    assert procs.stop('setpoint_streamer') == 0


def _report_stamp_s(diags, name) -> float:
    """The header stamp, s, of the newest DiagnosticArray holding status ``name``."""
    arr = next(a for a in reversed(diags) if any(st.name == name for st in a.status))
    return arr.header.stamp.sec + 1e-9 * arr.header.stamp.nanosec


def test_diagnostics_report_each_loop_and_account_for_every_sample(ros):
    procs, probe = ros
    _, diags, _ = _start(procs, probe)
    _stream(procs, probe)
    probe.spin_for(1.5)
    at_start = {c: _values(latest_status(diags, f'torque_controller: loop {c}')) for c in CLUTCHES}
    stamp_start = {c: _report_stamp_s(diags, f'torque_controller: loop {c}') for c in CLUTCHES}
    probe.spin_for(MEASURE_S)
    assert procs.stop('setpoint_streamer') == 0
    probe.spin_for(1.2)
    for c in CLUTCHES:
        st = latest_status(diags, f'torque_controller: loop {c}')
        # the window the two reports span, by their own stamps (realtime: the system clock)
        span_s = _report_stamp_s(diags, f'torque_controller: loop {c}') - stamp_start[c]
        # OK, or WARN for saturation: a starved host (gaps in the realtime loop) can saturate
        # the coils, which the diagnostics then report (host-dependent: printed, not judged)
        assert st is not None and (st.level == DiagnosticStatus.OK or (
            st.level == DiagnosticStatus.WARN and st.message == 'current saturated')), st
        if st.level != DiagnosticStatus.OK:
            print(f'{c}: {st.message}')
        values = status_values(st)
        # thread_priority 0 (config default): time-shared, and the diagnostics say so
        assert values.pop('scheduling') == 'SCHED_OTHER (thread_priority 0)', st
        assert values.pop('timing') == 'realtime' and values.pop('deployment') == 'ros', st
        assert values.pop('calibration') == 'none (datasheet curve)', st
        assert values.pop('supervisor') == 'off' and values.pop('supervisor_tripped') == 'False'
        assert values.pop('calibrate') == 'idle' and values.pop('outputs') == 'arm_sim', st
        assert values.pop('arm_sim_mode') in ('blocked', 'unknown'), st
        values = {k: float(v) for k, v in values.items() if k != 'mode'}
        # every period of the window is a control sample, taken or (max_catch_up_steps 1, the
        # default: a late callback gives up what it missed) given up and counted. The host
        # decides the split (in CI, two cores saturated, 60 % given up), so it is reported, not
        # judged.
        v0 = at_start[c]
        periods = values['control_samples'] - v0['control_samples']
        given_up = values['dropped_samples'] - v0['dropped_samples']
        assert 0.99 * 1000 * MEASURE_S < periods < 1.01 * 1000 * span_s + 5, (values, v0, span_s)
        # the loop runs (some periods taken); none taken late at max_catch_up_steps 1
        assert 0 <= given_up < periods, (values, v0)
        assert values['caught_up_samples'] == 0, values
        print(f'{c}: {periods:.0f} periods, {given_up:.0f} given up (host-dependent)')


def test_killing_the_simulator_takes_every_clutch_to_0_a(ros):
    procs, probe = ros
    _, diags, sp_pub = _start(procs, probe)
    for _ in range(10):
        sp_pub.publish(Float64(data=AMPLITUDE_NM))
        probe.spin_for(0.05)
    # Kill the simulator: the controller must go to ERROR and command 0 A within the timeout.
    # Judged on the controller's own stamps (controller_state, stamped when computed) and on
    # the command stream once the probe has taken everything: a probe that is behind on a busy
    # machine must not decide when a command was sent.
    cmds = probe.collect(JointState, '/mr_arm/current_command', 300, raw=True, lossy=True)
    states = probe.collect(JointState, '/mr_arm/controller_state', 1000, raw=True)
    assert probe.spin_until(lambda: len(cmds) > 20, 5.0)
    killed_wall = time.time()
    procs.stop('arm_sim', sig=signal.SIGKILL)
    n_cmd = len(cmds)
    # the controller keeps publishing at its rate; a probe slowed by the host gets there later
    assert probe.spin_until(lambda: len(cmds) - n_cmd > 300, 20.0), len(cmds) - n_cmd
    _drain(probe, {'commands': cmds})
    parsed = [clutch_states(raw) for raw in states]
    late = [p for p in parsed if p[0] > killed_wall + FIELD_TIMEOUT_S + 0.01]
    assert len(late) >= 20, len(late)
    for c in CLUTCHES:
        v_cmd = np.array([clutch_currents(raw)[c] for raw in cmds[n_cmd:]])
        assert len(v_cmd) > 300, (c, len(v_cmd), 'controller keeps publishing at 1 kHz')
        assert np.all(v_cmd[-100:] == 0.0), (c, v_cmd[-100:][:5])
        assert all(p[1][c]['current_command'] == 0.0 for p in late), \
            (c, [p[1][c]['current_command'] for p in late][:5])
    assert probe.spin_until(lambda: all(
        (s := latest_status(diags[-1:], f'torque_controller: loop {c}')) is not None
        and s.level == DiagnosticStatus.ERROR for c in CLUTCHES), 10.0)
    assert procs.stop('torque_controller') == 0
