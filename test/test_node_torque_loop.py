"""The installed arm_sim and torque_controller as separate processes over DDS in realtime mode
(wall clocks), one behaviour per test, on one set of processes the module's tests share: a
joint-1 sinusoid published by the test reaches the loops; /diagnostics reports each loop OK and
accounts for every control sample; killing the simulator makes the controller report ERROR and
command 0 A within its field timeout. Realtime results depend on the host's timing, so these
assert contract and safety properties only; tracking accuracy is judged in lockstep
(test_lockstep_ros.py)."""
import math
import signal
import time
import pytest

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosutil import (TEST_PYTHONPATH, RosProbe, clutch_currents, clutch_states, joint_sample,
                     latest_status, needs_install, status_values)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros import cdr
from mr_actuator_ros.analysis.metrics import TRACKING_BAND_HZ, band_rms
from mr_actuator_ros.experiments.processes import ProcessSet
from mr_actuator_ros.model import CLUTCHES, load_plant_params

pytestmark = [pytest.mark.ros, needs_install]

AMPLITUDE_NM = 6.0          # as scenario 2dof_sine_1hz
FREQ_HZ = 1.0
# the sinusoid's window judged for its path to the loops: from 0.5 s into the stream, two
# periods (the desired torque's swing through both peaks, whichever states a host lets through;
# longer while a starved loop has not swung through both)
WINDOW_S = (0.5, 2.5)
# the accounting's window: >= 4 s between two reports, so that its 1 % bound allows the tick of
# a loaded host a 40 ms lag at either report
MEASURE_S = 4.0
FIELD_TIMEOUT_S = 0.1        # torque_controller.yaml's default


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


class _Loop:
    """arm_sim, torque_controller and the test's sinusoid (:meth:`stream`), and the probe's
    collections of them."""

    def __init__(self, procs: ProcessSet, probe: RosProbe):
        self.procs, self.probe = procs, probe
        # lossy: a probe behind a loaded host takes the newest samples, never a backlog of
        # seconds
        self.js = probe.collect(JointState, '/mr_arm/sensors', 200, raw=True, lossy=True)
        self.diags = probe.collect(DiagnosticArray, '/diagnostics', 50)
        # the controller's own stamps (stamped when computed), 100 Hz, every one kept
        self.states = probe.collect(JointState, '/mr_arm/controller_state', 1000, raw=True)
        self.sp_pub = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
        self.t0 = None
        procs.start('arm_sim', params={'seed': 1})
        # supervisor off: on wall clocks a starved host can ring the loop and trip it (its own
        # tests: test_supervisor*.py); here the timing diagnostics and the fail-safe are under
        # test
        procs.start('torque_controller', params={'mode': 'adaptive',
                                                 'field_timeout_s': FIELD_TIMEOUT_S,
                                                 'supervisor': False})
        # the sinusoid at 1 kHz from the test's own publisher process (setpoint_streamer.py:
        # absolute times, SCHED_FIFO like torque_reference), starting beside the nodes; it
        # streams once the controller's subscription is matched
        procs.start('setpoint_streamer', str(AMPLITUDE_NM), str(FREQ_HZ),
                    python_module='setpoint_streamer')
        assert probe.spin_until(lambda: len(self.js) > 100
                                and self.sp_pub.get_subscription_count() > 0, 30.0), \
            'sim and controller not connected'

    def stream(self) -> float:
        """The sinusoid's t0 on the system clock, the one arm_sim and the controller stamp
        with."""
        if self.t0 is None:
            log = self.procs.log_dir / 'setpoint_streamer.log'
            assert self.probe.spin_until(lambda: log.exists() and 't0 ' in log.read_text(),
                                         20.0), 'streamer'
            self.t0 = float(log.read_text().split('t0 ', 1)[1].split()[0])
        return self.t0


@pytest.fixture(scope='module')
def loop(tmp_path_factory):
    """One arm_sim and torque_controller for the module (each process costs a second of CPU to
    start); the simulator-killing test comes last."""
    procs = ProcessSet(log_dir=tmp_path_factory.mktemp('torque_loop') / 'logs')
    procs.env['PYTHONPATH'] = TEST_PYTHONPATH
    probe = RosProbe(procs)
    try:
        yield _Loop(procs, probe)
    finally:
        procs.close()
        probe.close()


def test_a_sinusoid_setpoint_reaches_the_loops(loop):
    """The sinusoid reaches the loops: joint 1's desired torque takes the streamed values (none
    beyond their range) and swings through both peaks, joint 2 (sent none) stays at 0 N*m, the
    antagonists' desired torques split joint 1's, and every current command is within the
    amplifier's limit. How closely the load cell follows is the host's on wall clocks: reported
    here; judged in lockstep (test_lockstep_ros.py::test_lockstep_equals_offline, the loop's
    RMSE on a 6 N*m sine)."""
    probe, states = loop.probe, loop.states
    t0 = loop.stream()
    start, end = t0 + WINDOW_S[0], t0 + WINDOW_S[1]
    # a probe slowed by the host catches up first: states up to the window's end taken
    assert probe.spin_until(lambda: states and cdr.stamp_ns(states[-1]) * 1e-9 >= end, 30.0), \
        'states stop'
    parsed = []

    def seen_both_peaks() -> bool:
        """The states since ``start``, parsed as they come: the window extends past its two
        periods while a loop starved by the host has not yet swung through both peaks."""
        while len(parsed) < len(states):
            p = clutch_states(states[len(parsed)])
            parsed.append(p)
        d = [p[1]['joints']['joint1/torque_desired'] for p in parsed if p[0] >= start]
        return len(d) >= 20 and max(d) > 0.9 * AMPLITUDE_NM and min(d) < -0.9 * AMPLITUDE_NM
    probe.spin_until(lambda: cdr.stamp_ns(states[-1]) * 1e-9 >= end and seen_both_peaks(), 30.0)
    end = max(end, parsed[-1][0])
    parsed = [p for p in parsed if start <= p[0] <= end]
    # (how many states a loaded host lets the loop compute is its own: enough to judge)
    assert len(parsed) >= 20, len(parsed)
    desired = np.array([p[1]['joints']['joint1/torque_desired'] for p in parsed])
    # (the loops take the newest setpoint extrapolated along the stream's slope: up to 2 ms
    # ahead, from samples up to 5 ms apart, at a period of >= 0.5 ms, control/setpoint_stream.py;
    # on a sine of amplitude A that reaches A * sqrt(1 + k^2), k = 2 pi f * 5 ms * 2 ms / 0.5 ms)
    slope_k = 2 * math.pi * FREQ_HZ * 0.005 * 0.002 / 0.0005
    beyond_nm = AMPLITUDE_NM * (math.sqrt(1 + slope_k ** 2) - 1)
    assert np.all(np.abs(desired) <= AMPLITUDE_NM + beyond_nm), (desired.min(), desired.max())
    assert desired.max() > 0.9 * AMPLITUDE_NM and desired.min() < -0.9 * AMPLITUDE_NM, \
        (desired.min(), desired.max())
    assert all(p[1]['joints']['joint2/torque_desired'] == 0.0 for p in parsed)
    split = np.array([p[1]['joint1_pos']['torque_desired'] - p[1]['joint1_neg']['torque_desired']
                      for p in parsed])
    assert np.max(np.abs(split - desired)) < 1e-9, np.max(np.abs(split - desired))
    limit_a = [c.current_limit_a for c in load_plant_params().arm.clutches]    # CLUTCHES' order
    for k, c in enumerate(CLUTCHES):
        current = np.array([p[1][c]['current_command'] for p in parsed])
        assert np.all((current >= 0.0) & (current <= limit_a[k])), (c, current.min(),
                                                                     current.max())
    # reported, not judged: the load cell against the setpoint over the window
    rows = [joint_sample(raw) for raw in loop.js]
    t_js = np.array([r[0] for r in rows])
    eff = np.array([r[4][0] for r in rows])
    keep = (t_js >= start) & (t_js <= end)
    if keep.sum() > 10:
        sp = AMPLITUDE_NM * np.sin(2 * math.pi * FREQ_HZ * (t_js[keep] - t0))
        rmse = float(np.sqrt(np.mean((eff[keep] - sp) ** 2)))
        low, high = band_rms(t_js[keep], eff[keep] - sp, TRACKING_BAND_HZ)
        w = 2 * math.pi * FREQ_HZ * (t_js[keep] - t0)
        basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
        (s_c, c_c, _), *_ = np.linalg.lstsq(basis, eff[keep], rcond=None)
        print(f'realtime over-ROS RMSE {rmse:.3f} N*m: below / above {TRACKING_BAND_HZ:g} Hz '
              f'{low:.3f} / {high:.3f}; load cell at {FREQ_HZ:g} Hz {math.hypot(s_c, c_c):.3f} '
              f'N*m, lag {-math.degrees(math.atan2(c_c, s_c)):.1f} deg (host-dependent: '
              'reported, not judged)')


def _reports(diags, name) -> list:
    """(header stamp s, status) of every DiagnosticArray holding status ``name``, in order."""
    out = []
    for arr in diags:
        for st in arr.status:
            if st.name == name:
                out.append((arr.header.stamp.sec + 1e-9 * arr.header.stamp.nanosec, st))
    return out


def test_diagnostics_report_each_loop_and_account_for_every_sample(loop):
    probe, diags = loop.probe, loop.diags
    t0 = loop.stream()

    def window(c):
        """Per loop, its first report 0.5 s or more into the stream and its newest, once they
        are MEASURE_S apart, else None."""
        reps = [r for r in _reports(diags, f'torque_controller: loop {c}') if r[0] >= t0 + 0.5]
        return (reps[0], reps[-1]) if reps and reps[-1][0] - reps[0][0] >= MEASURE_S else None
    assert probe.spin_until(lambda: all(window(c) for c in CLUTCHES), MEASURE_S + 30.0), \
        'no two reports of each loop MEASURE_S apart'
    for c in CLUTCHES:
        (stamp_start, st0), (stamp_end, st) = window(c)
        # the window the two reports span, by their own stamps (realtime: the system clock)
        span_s = stamp_end - stamp_start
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
        assert values.pop('composition') == 'separate', st
        values = {k: float(v) for k, v in values.items() if k != 'mode'}
        # every period of the window is a control sample, taken or (max_catch_up_steps 1, the
        # default: a late callback gives up what it missed) given up and counted. The host
        # decides the split (in CI, two cores saturated, 60 % given up), so it is reported, not
        # judged.
        v0 = _values(st0)
        periods = values['control_samples'] - v0['control_samples']
        given_up = values['dropped_samples'] - v0['dropped_samples']
        assert 0.99 * 1000 * MEASURE_S < periods < 1.01 * 1000 * span_s + 5, (values, v0, span_s)
        # the loop runs (some periods taken); none taken late at max_catch_up_steps 1
        assert 0 <= given_up < periods, (values, v0)
        assert values['caught_up_samples'] == 0, values
        print(f'{c}: {periods:.0f} periods in {span_s:.1f} s, {given_up:.0f} given up '
              '(host-dependent)')


def test_killing_the_simulator_takes_every_clutch_to_0_a(loop):
    procs, probe, diags, states, sp_pub = (loop.procs, loop.probe, loop.diags, loop.states,
                                           loop.sp_pub)
    assert procs.stop('setpoint_streamer') == 0
    # Kill the simulator: the controller must go to ERROR and command 0 A within the timeout.
    # Judged on the controller's own stamps (controller_state, stamped when computed; the
    # commands, stamped when sent), never on when a probe that is behind on a busy machine
    # receives them.
    cmds = probe.collect(JointState, '/mr_arm/current_command', 300, raw=True, lossy=True)
    # the loops on a constant setpoint: sent (every 50 ms, a hand's pace) until joint 1's
    # desired torque in the controller's state is it
    n_states = len(states)
    end = time.monotonic() + 30.0
    while not any(clutch_states(raw)[1]['joints']['joint1/torque_desired'] == AMPLITUDE_NM
                  for raw in states[n_states:]):
        assert time.monotonic() < end, 'the setpoint never reached the loop'
        sp_pub.publish(Float64(data=AMPLITUDE_NM))
        probe.spin_for(0.05)
    assert probe.spin_until(lambda: len(cmds) > 20, 5.0)
    killed_wall = time.time()
    procs.stop('arm_sim', sig=signal.SIGKILL)
    n_cmd, n_states = len(cmds), len(states)
    deadline_ns = (killed_wall + FIELD_TIMEOUT_S + 0.01) * 1e9

    def late():
        return [raw for raw in states[n_states:] if cdr.stamp_ns(raw) > deadline_ns]

    # the controller keeps publishing at its rate; a probe slowed by the host gets there later:
    # waited for until 300 commands came after the kill, the newest 100 and 20 states stamped
    # after the timeout
    assert probe.spin_until(lambda: len(cmds) - n_cmd > 300 and len(late()) >= 20
                            and cdr.stamp_ns(cmds[-100]) > deadline_ns, 20.0), \
        (len(cmds) - n_cmd, len(late()))
    assert probe.spin_until(lambda: all(
        (s := latest_status(diags[-1:], f'torque_controller: loop {c}')) is not None
        and s.level == DiagnosticStatus.ERROR for c in CLUTCHES), 10.0)
    # judged once ERROR is reported: every state and command the probe holds by then
    parsed = [clutch_states(raw) for raw in late()]
    assert len(parsed) >= 20, len(parsed)
    for c in CLUTCHES:
        v_cmd = np.array([clutch_currents(raw)[c] for raw in cmds[n_cmd:]])
        assert len(v_cmd) > 300, (c, len(v_cmd), 'controller keeps publishing at 1 kHz')
        assert np.all(v_cmd[-100:] == 0.0), (c, v_cmd[-100:][:5])
        assert all(p[1][c]['current_command'] == 0.0 for p in parsed), \
            (c, [p[1][c]['current_command'] for p in parsed][:5])
    assert procs.stop('torque_controller') == 0
