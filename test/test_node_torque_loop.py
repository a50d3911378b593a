"""The installed arm_sim and torque_controller as separate processes over DDS: a joint-1 sinusoid
published by the test is tracked, /diagnostics reports each loop OK, and killing the simulator
makes the controller report ERROR and command 0 A within its field timeout."""
import math
import signal
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rosutil import needs_install
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros import cdr
from mr_actuator_ros.model import CLUTCHES

pytestmark = needs_install

AMPLITUDE_NM = 6.0          # as scenario 2dof_sine_1hz
FREQ_HZ = 1.0
SETTLE_S = 4.0              # as the scenario's settle window
MEASURE_S = 4.0
# The offline twin of this loop (`mr_arm experiment --offline --deployment ros`, 2dof_sine_1hz,
# adaptive) gives 0.056 N*m and `make demo` over ROS ~0.07 N*m. Here the setpoint is streamed
# by this test's own thread (measured here 0.058-0.063 N*m in three runs); allow 0.2 N*m, 3x
# that, still far below what an untracked or lagging loop gives (a 10 ms lag alone would be
# 0.27 N*m; no control at all ~4.2 N*m).
RMSE_BOUND_NM = 0.2
FIELD_TIMEOUT_S = 0.02


def _latest_status(diags, name):
    for arr in reversed(diags):
        for st in arr.status:
            if st.name == name:
                return st
    return None


def test_sinusoid_tracking_diagnostics_and_sim_kill(ros):
    procs, probe = ros
    js = probe.collect(JointState, '/joint_states', 1000, raw=True)
    diags = probe.collect(DiagnosticArray, '/diagnostics', 50)
    sp_pub = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    procs.start('arm_sim', params={'seed': 1})
    procs.start('torque_controller', params={'mode': 'adaptive', 'field_timeout_s': FIELD_TIMEOUT_S})
    assert probe.spin_until(lambda: len(js) > 100 and sp_pub.get_subscription_count() > 0, 30.0), \
        'sim and controller not connected'

    # Stream the sinusoid at 1 kHz from the test: a thread of its own on absolute times (the
    # probe's executor, busy with /joint_states, would publish it in bursts), while the
    # executor samples the load cell on /joint_states. Times on the system clock, the one
    # arm_sim stamps its samples with.
    t0 = time.time()
    stop = threading.Event()

    def stream():
        t_next = time.monotonic()
        while not stop.is_set():
            sp_pub.publish(Float64(data=AMPLITUDE_NM * math.sin(2 * math.pi * FREQ_HZ *
                                                                 (time.time() - t0))))
            t_next += 0.001
            wait = t_next - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            else:
                t_next = time.monotonic()       # fell behind: skip, never burst
    streamer = threading.Thread(target=stream, daemon=True)
    streamer.start()
    n_js0 = len(js)
    probe.spin_for(SETTLE_S + MEASURE_S)
    parsed = [cdr.joint_state(raw) for raw in js[n_js0:]]
    t_js = np.array([p[0] for p in parsed])
    eff = np.array([p[4][0] for p in parsed])
    keep = t_js > t0 + SETTLE_S
    desired = AMPLITUDE_NM * np.sin(2 * math.pi * FREQ_HZ * (t_js[keep] - t0))
    rmse = float(np.sqrt(np.mean((eff[keep] - desired) ** 2)))
    assert keep.sum() > 0.5 * MEASURE_S * 1000
    print(f"over-ROS RMSE {rmse:.3f} N*m")
    assert rmse < RMSE_BOUND_NM, rmse
    assert np.ptp(eff[keep]) > 1.6 * AMPLITUDE_NM, 'the joint torque really swings'
    stop.set()
    streamer.join(2.0)

    probe.spin_for(1.2)
    for c in CLUTCHES:
        st = _latest_status(diags, f'torque_controller: loop {c}')
        assert st is not None and st.level == DiagnosticStatus.OK, st
        values = {kv.key: float(kv.value) for kv in st.values if kv.key != 'mode'}
        assert values['rate_hz'] > 900, values

    # Kill the simulator: the controller must go to ERROR and command 0 A within the timeout.
    cmds = {c: probe.collect(Float64, f'/mr_arm/clutch/{c}/current_command', 1000)
            for c in CLUTCHES}
    assert probe.spin_until(lambda: all(len(v) > 20 for v in cmds.values()), 5.0)
    procs.stop('arm_sim', sig=signal.SIGKILL)
    killed = time.monotonic()
    n_cmd = {c: len(v) for c, v in cmds.items()}
    probe.spin_for(0.3)
    for c in CLUTCHES:
        t_cmd = np.array(probe.times[f'/mr_arm/clutch/{c}/current_command'][n_cmd[c]:])
        v_cmd = np.array([m.data for m in cmds[c][n_cmd[c]:]])
        late = t_cmd > killed + FIELD_TIMEOUT_S + 0.01
        assert late.sum() > 100, 'controller keeps publishing'
        assert np.all(v_cmd[late] == 0.0), (c, v_cmd[late][:5])
    assert probe.spin_until(lambda: all(
        (s := _latest_status(diags[-1:], f'torque_controller: loop {c}')) is not None
        and s.level == DiagnosticStatus.ERROR for c in CLUTCHES), 3.0)
    assert procs.stop('torque_controller') == 0
