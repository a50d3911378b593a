"""The torque_controller's ~/calibrate action over ROS, driven by rclpy's ActionClient (what
`ros2 action send_goal` uses): in lockstep from step 0 it gives the calibration `mr_arm
calibrate` gives offline with the same seed; it refuses with a reason (outputs not blocked,
loops not idle, a stale sensor, a file that exists, a bad setting); a cancel, or a simulation
that dies, leaves the loops on their previous curve and writes nothing."""
import time

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.action import ActionClient
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message, serialize_message
from rosutil import needs_install, status_values
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros.control.calibration import file_sha256, load_calibration
from mr_actuator_ros.experiments.calibrate import calibrate
from mr_actuator_ros.model import CLUTCHES
from mr_actuator_ros.tools.ros_experiment import await_action_replies

pytestmark = [pytest.mark.ros, needs_install]
Calibrate = pytest.importorskip('mr_actuator_interfaces.action').Calibrate
SHORT = {'ramp_s': 2.0, 'demag_s': 0.5, 'zero_s': 0.1}     # 3 x 2.6 s of control samples
ACTION = '/torque_controller/calibrate'


def _client(probe):
    """An action client whose goals and results are answered (``await_action_replies``: the
    first reply of a new client can be lost)."""
    client = ActionClient(probe.node, Calibrate, ACTION)
    assert probe.spin_until(client.server_is_ready, 60.0), 'no ~/calibrate action server'
    assert await_action_replies(client, Calibrate.Goal, probe.spin_until), \
        'the ~/calibrate action answered no goal in 2 min'
    return client


def _send(probe, client, feedback=None, **goal):
    """(goal handle, result future) of one goal."""
    fut = client.send_goal_async(Calibrate.Goal(**goal), feedback_callback=(
        None if feedback is None else lambda m: feedback.append(m.feedback)))
    assert probe.spin_until(fut.done, 20.0)
    handle = fut.result()
    assert handle.accepted
    return handle, handle.get_result_async()


def _outcome(probe, result, timeout_s: float = 30.0):
    assert probe.spin_until(result.done, timeout_s), 'no result'
    r = result.result()
    return r.status, r.result


def _refused(probe, client, **goal) -> str:
    _, result = _send(probe, client, **goal)
    status, res = _outcome(probe, result)
    assert status == GoalStatus.STATUS_ABORTED and not res.success, res
    assert res.message.startswith('refused: '), res.message
    return res.message


def _start_when_arm_sim_seen(probe, client, feedback=None, **goal):
    """Send the goal until the controller has seen arm_sim's mode (its /diagnostics, 1 Hz),
    every 0.5-5 s for up to 180 s of wall time (a loaded host starts arm_sim slowly)."""
    deadline = time.monotonic() + 180.0
    while time.monotonic() < deadline:
        if feedback is not None:
            feedback.clear()
        handle, result = _send(probe, client, feedback, **goal)
        probe.spin_until(result.done, 5.0)     # a refusal is quick, on a loaded host too
        if not (result.done() and 'no mode from arm_sim' in result.result().result.message):
            return handle, result
        probe.spin_for(0.5)
    raise AssertionError('the controller never saw arm_sim on /diagnostics')


def _param(probe, node: str, name: str):
    client = AsyncParameterClient(probe.node, node)
    assert client.wait_for_services(timeout_sec=20.0)
    fut = client.get_parameters([name])
    assert probe.spin_until(fut.done, 10.0)
    return fut.result().values[0].string_value


def _ctl_values(probe, diags) -> dict:
    """The newest torque_controller loop status's values (raw DiagnosticArray bytes: bad bytes on
    /diagnostics must not stop the probe either)."""
    for raw in reversed(diags):
        try:
            arr = deserialize_message(raw, DiagnosticArray)
        except RuntimeError:
            continue
        for st in arr.status:
            if st.name == 'torque_controller: loop joint1_pos':
                return status_values(st)
    return {}


def test_the_action_in_lockstep_equals_the_offline_calibration(ros, tmp_path):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200, raw=True)
    # the lockstep starts once the probe reads the samples too: the goal is in before step 0
    procs.start('arm_sim', params={'timing': 'lockstep', 'seed': 5, 'wait_for_subscribers': 2})
    procs.start('torque_controller', params={'use_sim_time': True})
    client = _client(probe)
    out = tmp_path / 'calibration.yaml'
    _, result = _start_when_arm_sim_seen(probe, client, output_file=str(out), **SHORT)
    assert not result.done(), result.result().result.message
    probe.collect(JointState, '/mr_arm/sensors', 10, raw=True, lossy=True)
    status, res = _outcome(probe, result, 600.0)
    assert status == GoalStatus.STATUS_SUCCEEDED and res.success, res.message
    assert res.file == str(out) and res.sha256 == file_sha256(out)

    ours, offline = load_calibration(out, 'arm'), calibrate('arm', seed=5, **SHORT)
    for k, name in enumerate(CLUTCHES):
        a, b = ours.clutches[name], offline.clutches[name]
        assert abs(a.hall_zero_t - b.hall_zero_t) <= 1e-12
        np.testing.assert_allclose(a.tau_pa, b.tau_pa, rtol=0, atol=1e-9 * np.max(b.tau_pa))
        assert a.b_fit_max_t == b.b_fit_max_t
        # the result reports the file's figures
        assert res.clutches[k] == name and res.hall_zero_t[k] == a.hall_zero_t
        assert res.fit_residual_nm[k] == a.figures['fit_residual_nm']
        assert res.op_residual_nm[k] == a.figures['op_residual_nm']
        assert 0.0 < res.op_residual_nm[k] < 0.1 and 0.1 < res.op_field_t[k] < 0.5
    assert res.op_torque_nm == 3.0
    # the loops run on it: the parameter and /diagnostics say so
    assert _param(probe, 'torque_controller', 'calibration_file') == str(out)
    assert probe.spin_until(lambda: _ctl_values(probe, diags).get('calibration_sha256')
                            == res.sha256, 10.0), _ctl_values(probe, diags)
    assert 'succeed' in _ctl_values(probe, diags)['calibrate']


def test_feedback_names_each_phase_and_clutch_in_order(ros, tmp_path):
    procs, probe = ros
    procs.start('arm_sim', params={'timing': 'lockstep', 'seed': 1})
    procs.start('torque_controller', params={'use_sim_time': True})
    client = _client(probe)
    feedback = []
    out = tmp_path / 'c.yaml'
    _, result = _start_when_arm_sim_seen(probe, client, feedback, output_file=str(out), **SHORT)
    status, res = _outcome(probe, result, 600.0)
    assert status == GoalStatus.STATUS_SUCCEEDED, res.message
    seen = []
    for f in feedback:
        if not seen or seen[-1] != (f.clutch, f.phase):
            seen.append((f.clutch, f.phase))
    assert seen == [(c, p) for c in CLUTCHES for p in ('demagnetise', 'zero', 'ramp')], seen
    frac = [f.fraction_done for f in feedback]
    assert frac == sorted(frac) and frac[0] < 0.05 and frac[-1] > 0.95
    # elapsed_s is control time: 1 ms per sample
    assert abs(feedback[-1].elapsed_s - frac[-1] * 3 * 2.6) < 0.01


def test_refusals_name_their_reason(ros, tmp_path):
    """A realtime controller with no arm_sim: each reason in turn, and nothing written."""
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200, raw=True)
    procs.start('torque_controller', params={'outputs': 'blocked'})
    client = _client(probe)
    out = tmp_path / 'never.yaml'
    assert 'ramp_s must be > 0' in _refused(probe, client, output_file=str(out), ramp_s=-1.0)
    sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    assert probe.spin_until(lambda: sp.get_subscription_count() >= 1, 20.0)
    sp.publish(Float64(data=1.5))
    probe.spin_for(0.3)
    assert 'not idle' in _refused(probe, client, output_file=str(out))
    sp.publish(Float64(data=0.0))
    probe.spin_for(0.3)
    assert 'field data stale' in _refused(probe, client, output_file=str(out))
    exists = tmp_path / 'exists.yaml'
    exists.write_text('x')
    assert 'exists' in _refused(probe, client, output_file=str(exists))
    params = AsyncParameterClient(probe.node, 'torque_controller')
    assert params.wait_for_services(timeout_sec=20.0)
    for value, reason in (('free', 'not blocked (outputs: free)'),
                          ('arm_sim', 'no mode from arm_sim')):
        fut = params.set_parameters([Parameter('outputs', value=value)])
        assert probe.spin_until(fut.done, 10.0) and fut.result().results[0].successful
        assert reason in _refused(probe, client, output_file=str(out))
    # bad bytes on /diagnostics (arm_sim's mode comes that way): refused, counted, still up
    pub = probe.node.create_publisher(DiagnosticArray, '/diagnostics', 10)
    good = serialize_message(DiagnosticArray())
    for raw in (b'\x00\x01\x00\x00', good[:3], b'\x00\x01\x00\x00' + b'\xff' * 40,
                bytes(range(97))):
        pub.publish(raw)
        probe.spin_for(0.05)
    assert probe.spin_until(lambda: int(_ctl_values(probe, diags).get(
        'refused_messages /diagnostics', 0)) > 0, 10.0), _ctl_values(probe, diags)
    # a free arm_sim: its mode is read, and refused
    procs.start('arm_sim', params={'mode': 'free'})
    for _ in range(60):
        msg = _refused(probe, client, output_file=str(out))
        if 'no mode from arm_sim' not in msg:
            break
        probe.spin_for(0.5)
    assert "arm_sim's outputs are not blocked (mode: free)" in msg, msg
    assert procs.alive('torque_controller') and not out.exists()


def test_cancel_and_a_dead_simulation_keep_the_previous_curve(ros, tmp_path):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200, raw=True)
    before = tmp_path / 'before.yaml'
    calibrate('arm', seed=2, **SHORT).save(before)
    # paced at real time and 3 x 8.6 s long: the cancel lands mid-run however late the probe
    # takes the feedback (a loaded host)
    procs.start('arm_sim', params={'timing': 'lockstep', 'seed': 2, 'real_time_factor': 1.0})
    procs.start('torque_controller', params={'use_sim_time': True, 'calibration_file': str(before),
                                             'sim_watchdog_timeout_s': 1.0})
    client = _client(probe)
    out = tmp_path / 'after.yaml'
    feedback = []
    handle, result = _start_when_arm_sim_seen(probe, client, feedback, output_file=str(out),
                                              **{**SHORT, 'ramp_s': 8.0})
    assert probe.spin_until(lambda: feedback and feedback[-1].fraction_done > 0.05, 120.0)
    cancel = handle.cancel_goal_async()
    assert probe.spin_until(cancel.done, 10.0)
    status, res = _outcome(probe, result)
    assert status == GoalStatus.STATUS_CANCELED and not res.success
    assert 'canceled' in res.message and str(before) in res.message
    assert not out.exists()
    assert _param(probe, 'torque_controller', 'calibration_file') == str(before)
    assert probe.spin_until(lambda: 'canceled' in _ctl_values(probe, diags).get('calibrate', ''),
                            10.0)
    assert _ctl_values(probe, diags)['calibration_sha256'] == file_sha256(before)

    # the cancel hands the procedure's current (up to 3 A) to the loops at once: where it falls
    # (wall time) the release can ring the blocked joint and trip the supervisor, which then
    # refuses a goal until ~/rearm (runtime/calibration.refusal); re-armed, as its message says
    rearm = probe.node.create_client(Trigger, '/torque_controller/rearm')
    assert rearm.wait_for_service(timeout_sec=10.0)
    resp = rearm.call_async(Trigger.Request())
    assert probe.spin_until(resp.done, 10.0) and resp.result().success

    # the simulation dies mid-run: the controller's watchdog aborts it
    feedback.clear()
    _, result = _send(probe, client, feedback, output_file=str(out), **SHORT)
    assert probe.spin_until(lambda: bool(feedback) or result.done(), 120.0)
    assert not result.done(), result.result().result.message
    procs.stop('arm_sim', sig=9)
    status, res = _outcome(probe, result, 30.0)
    assert status == GoalStatus.STATUS_ABORTED and 'simulation stopped answering' in res.message
    assert not out.exists() and procs.alive('torque_controller')
    assert _param(probe, 'torque_controller', 'calibration_file') == str(before)
