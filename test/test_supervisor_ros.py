"""The supervisor and the controller's services over ROS, as a user meets them: `ros2 param set
/torque_controller kp_a_per_nm` too high (within its declared range) rings the lockstep loop; the
controller trips, reports ERROR with the reason on /diagnostics, holds every clutch at 0 A until
the load cell is back under the capacity, and resumes on ~/rearm. ~/reset_adaptation takes the
adapted parameters back to their priors."""
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosutil import joint_sample, latest_status, needs_install, status_values
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger


pytestmark = [pytest.mark.ros, needs_install]
LOOP = 'torque_controller: loop joint1_pos'


def _hold_3nm_in_lockstep(procs, probe, mode: str, stream: list, n_first: int) -> None:
    """The controller in ``mode`` and a lockstep arm_sim at real time; once ``stream`` holds
    ``n_first`` messages, joint 1's setpoint at 3 N*m."""
    procs.start('torque_controller', params={'use_sim_time': True, 'mode': mode})
    procs.start('arm_sim', params={'timing': 'lockstep', 'real_time_factor': 1.0})
    sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    assert probe.spin_until(lambda: sp.get_subscription_count() >= 1
                            and len(stream) > n_first, 30.0)
    for _ in range(5):
        sp.publish(Float64(data=3.0))
        probe.spin_for(0.05)


def test_too_high_a_gain_trips_reports_and_rearms(ros):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200)
    js = probe.collect(JointState, '/mr_arm/sensors', 100000, raw=True)
    _hold_3nm_in_lockstep(procs, probe, 'pid', js, 500)
    client = AsyncParameterClient(probe.node, 'torque_controller')
    assert client.wait_for_services(timeout_sec=10.0)
    kp = client.get_parameters(['kp_a_per_nm'])
    assert probe.spin_until(kp.done, 10.0)
    kp0 = kp.result().values[0].double_value
    probe.spin_for(1.5)
    st = latest_status(diags, LOOP)
    assert st.level == DiagnosticStatus.OK, st
    assert status_values(st)['supervisor_tripped'] == 'False', st

    fut = client.set_parameters([Parameter('kp_a_per_nm', value=1.0)])
    assert probe.spin_until(fut.done, 10.0) and fut.result().results[0].successful

    def tripped():
        s = latest_status(diags[-1:], LOOP)
        return s is not None and s.level == DiagnosticStatus.ERROR
    assert probe.spin_until(tripped, 60.0), latest_status(diags, LOOP)
    st = latest_status(diags, LOOP)
    v = status_values(st)
    assert 'supervisor tripped' in st.message and ('load cell' in st.message or
                                                    'oscillation' in st.message), st.message
    assert v['supervisor_trips'] == '1'
    t_trip = float(v['supervisor_tripped_at_s'])
    # 0.4 s of simulated time after the trip (samples by their stamps, not wall time)
    assert probe.spin_until(lambda: joint_sample(js[-1])[0] > t_trip + 0.4, 60.0)
    # every clutch at 0 A from the trip on, and the load cell back under the capacity in 0.2 s
    rows = [joint_sample(m) for m in js]
    stamps = np.array([r[0] for r in rows])
    eff = np.array([r[4][:2] for r in rows])
    after = stamps > t_trip
    assert after.sum() > 300, 'samples after the trip'
    capacity = 15.31
    ringing = np.abs(eff[~after][-100:, 0]).max()
    assert ringing > 3 * 3.0, ringing                  # it was ringing: 3x the setpoint
    over = stamps[after][np.abs(eff[after, 0]) > capacity]
    assert over.size == 0 or over.max() - t_trip < 0.2, over.max() - t_trip
    # arm_sim's reports (1 Hz) from after the trip on: every clutch at 0 A
    n_trip = len(diags)
    clutches = ('joint1_pos', 'joint1_neg', 'joint2')
    assert probe.spin_until(
        lambda: all(latest_status(diags[n_trip:], f'arm_sim: clutch {c}') is not None
                    for c in clutches), 30.0)
    for c in clutches:
        s = status_values(latest_status(diags[n_trip:], f'arm_sim: clutch {c}'))
        assert float(s['command_a']) == 0.0, (c, s)
    # a mode switch is refused while tripped (the reason says what to do)
    fut = client.set_parameters([Parameter('mode', value='adaptive')])
    assert probe.spin_until(fut.done, 10.0)
    r = fut.result().results[0]
    assert not r.successful and '~/rearm' in r.reason, r.reason

    # the gain back, re-armed: OK and tracking again
    fut = client.set_parameters([Parameter('kp_a_per_nm', value=kp0)])
    assert probe.spin_until(fut.done, 10.0) and fut.result().results[0].successful
    rearm = probe.node.create_client(Trigger, '/torque_controller/rearm')
    assert rearm.wait_for_service(timeout_sec=10.0)
    resp = rearm.call_async(Trigger.Request())
    assert probe.spin_until(resp.done, 10.0) and resp.result().success
    assert 're-armed (was: joint1' in resp.result().message, resp.result().message
    n = len(js)
    assert probe.spin_until(lambda: len(js) > n + 2000, 60.0)
    lc = np.array([joint_sample(m)[4][0] for m in js[-500:]])
    assert abs(np.mean(lc) - 3.0) < 0.5, np.mean(lc)            # holding the 3 N*m setpoint

    def ok_again():
        st = latest_status(diags, LOOP)
        return st.level == DiagnosticStatus.OK and status_values(st)['supervisor_trips'] == '1'
    assert probe.spin_until(ok_again, 30.0), latest_status(diags, LOOP)


def test_reset_adaptation_takes_the_parameters_back_to_their_priors(ros):
    """Adaptive loops in lockstep holding 3 N*m: the hysteresis coefficient alpha_m moves away
    from its prior in controller.yaml; after ~/reset_adaptation a controller_state (at most 10
    samples of adaptation after the reset) is back near the prior, against how far it moved."""
    from mr_actuator_ros.control import load_controller_params
    from mr_actuator_ros.interface import state_names
    procs, probe = ros
    states = probe.collect(JointState, '/mr_arm/controller_state', 100000, raw=True)
    _hold_3nm_in_lockstep(procs, probe, 'adaptive', states, 20)
    assert probe.spin_until(lambda: len(states) > 300, 30.0)      # 3 s of simulated time
    ad = load_controller_params(plant='arm').adaptive
    n_alpha = len(ad.alpha0)
    names = state_names(n_alpha)
    # the highest coefficient alpha_m: adapted slowly (alpha_0 re-adapts within a few samples)
    col, prior = names.index(f'joint1_pos/alpha_{n_alpha - 1}'), ad.alpha0[-1]

    def off(raw):
        """|alpha_m - prior| / prior of a controller_state."""
        m = deserialize_message(raw, JointState)
        assert list(m.name) == names
        return abs(m.position[col] - prior) / abs(prior)

    moved = off(states[-1])
    assert moved > 0.01, moved                            # the loop adapted
    reset = probe.node.create_client(Trigger, '/torque_controller/reset_adaptation')
    assert reset.wait_for_service(timeout_sec=10.0)
    n = len(states)
    resp = reset.call_async(Trigger.Request())
    assert probe.spin_until(resp.done, 10.0) and resp.result().success
    assert 'reset to their priors' in resp.result().message, resp.result().message
    assert probe.spin_until(lambda: len(states) > n + 20, 20.0)
    # the rows from just before the call on: the first one back near the prior
    dist = [off(r) for r in states[n - 1:]]
    k = next((i for i in range(1, len(dist)) if dist[i] < 0.2 * moved), None)
    assert k is not None, (moved, dist[:20])
    assert dist[k] < 0.2 * moved < dist[0], (dist[0], dist[k], moved)
