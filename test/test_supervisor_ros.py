"""The supervisor and the controller's services over ROS, as a user meets them: `ros2 param set
/torque_controller kp_a_per_nm` too high (within its declared range) rings the lockstep loop; the
controller trips, reports ERROR with the reason on /diagnostics, holds every clutch at 0 A until
the load cell is back under the capacity, and resumes on ~/rearm. ~/reset_adaptation takes the
adapted parameters back to their priors.

The tests share one torque_controller and one lockstep arm_sim (the module's), joint 1's setpoint
held at 3 N*m. The reset's test takes the adaptive loop the set starts with, adapted from the
plant's start (it has its own set where a test before it switched the mode); the trip's test
switches to pid (`ros2 param set /torque_controller mode`: a switch starts a fresh loop at its
priors, runtime/controller.py) at the default gain, re-armed."""
import contextlib
import time
import types

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosutil import (TEST_PYTHONPATH, RosProbe, clutch_states, joint_sample, latest_status,
                     needs_install, status_values)
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr
from mr_actuator_ros.experiments.processes import ProcessSet, pick_domain_id

pytestmark = [pytest.mark.ros, needs_install]
LOOP = 'torque_controller: loop joint1_pos'
SETPOINT_NM = 3.0


def _stamp_s(raw: bytes) -> float:
    return cdr.stamp_ns(raw) * 1e-9


def _call(probe, client, request=None):
    """A service call's answer (rclpy's client, as `ros2 service call`)."""
    fut = client.call_async(request or Trigger.Request())
    assert probe.spin_until(fut.done, 10.0)
    return fut.result()


def _set(probe, params: AsyncParameterClient, **values):
    """`ros2 param set` of each of ``values``, in order: the results."""
    fut = params.set_parameters([Parameter(k, value=v) for k, v in values.items()])
    assert probe.spin_until(fut.done, 10.0)
    return fut.result().results


def _hold(arm, value_nm: float):
    """Joint 1's setpoint at ``value_nm`` (`ros2 topic pub`), published until the controller_state
    shows it held (a message sent before the controller's reader has matched is lost)."""
    def held():
        arm.sp.publish(Float64(data=value_nm))
        if not arm.states:
            return False
        m = deserialize_message(arm.states[-1], JointState)
        return m.position[list(m.name).index('joints/joint1/torque_desired')] == value_nm
    assert arm.probe.spin_until(held, 60.0), f'the controller does not hold {value_nm} N*m'


@contextlib.contextmanager
def _arm_set(log_dir, avoid_domain: int | None = None):
    """torque_controller (adaptive) and a lockstep arm_sim at real time on a domain of their own,
    joint 1's setpoint held at 3 N*m, and a probe collecting /diagnostics and the
    controller_state; every process ended and the probe's context shut down afterwards."""
    domain = pick_domain_id()
    while domain == avoid_domain:
        domain = pick_domain_id()
    procs = ProcessSet(domain_id=domain, log_dir=log_dir)
    procs.env['PYTHONPATH'] = TEST_PYTHONPATH
    probe = RosProbe(procs)
    try:
        diags = probe.collect(DiagnosticArray, '/diagnostics', 200)
        states = probe.collect(JointState, '/mr_arm/controller_state', 100000, raw=True)
        procs.start('torque_controller', params={'use_sim_time': True, 'mode': 'adaptive'})
        # at real time at most: the setpoint and the service calls come on the wall clock
        procs.start('arm_sim', params={'timing': 'lockstep', 'real_time_factor': 1.0})
        params = AsyncParameterClient(probe.node, 'torque_controller')
        assert params.wait_for_services(timeout_sec=30.0)
        fut = params.get_parameters(['kp_a_per_nm'])
        assert probe.spin_until(fut.done, 10.0)
        kp0 = fut.result().values[0].double_value
        rearm = probe.node.create_client(Trigger, '/torque_controller/rearm')
        reset = probe.node.create_client(Trigger, '/torque_controller/reset_adaptation')
        assert rearm.wait_for_service(timeout_sec=10.0)
        assert reset.wait_for_service(timeout_sec=10.0)
        sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
        a = types.SimpleNamespace(procs=procs, probe=probe, diags=diags, states=states,
                                  params=params, kp0=kp0, rearm=rearm, reset=reset, sp=sp,
                                  from_start=True)
        _hold(a, SETPOINT_NM)
        yield a
    finally:
        procs.close()
        probe.close()


@pytest.fixture(scope='module')
def arm(tmp_path_factory):
    """The module's set (_arm_set), shared by its tests."""
    with _arm_set(tmp_path_factory.mktemp('supervisor') / 'logs') as a:
        yield a


@pytest.fixture
def adapted(arm, tmp_path):
    """A set whose adaptive loop has run from the plant's start: the plant's first magnetization
    is what adapts alpha_m measurably (3 % here; a loop switched to mid-run on a magnetized plant
    moves it 0.3 %). The module's while no test has switched its mode (the file's order), else
    one of this test's own."""
    if arm.from_start:
        yield arm
    else:
        with _arm_set(tmp_path / 'logs', avoid_domain=arm.procs.domain_id) as a:
            yield a


def _from(arm, mode: str):
    """The module's loop in ``mode`` at the default gain, re-armed (whatever a test before
    left)."""
    probe = arm.probe
    arm.from_start = False
    assert all(r.successful for r in _set(probe, arm.params, kp_a_per_nm=arm.kp0))
    assert _call(probe, arm.rearm).success
    assert all(r.successful for r in _set(probe, arm.params, mode=mode))


def _loop_reports(diags) -> list:
    """(stamp s, simulated time; status) of the loop's reports in ``diags``, as received."""
    return [(arr.header.stamp.sec + 1e-9 * arr.header.stamp.nanosec, st)
            for arr in diags for st in arr.status if st.name == LOOP]


@pytest.fixture
def sensors(arm):
    """mr_arm/sensors, collected for one test (the probe pays for every 1 kHz sample)."""
    js = arm.probe.collect(JointState, '/mr_arm/sensors', 100000, raw=True)
    yield js
    arm.probe.uncollect('/mr_arm/sensors')


def test_reset_adaptation_takes_the_parameters_back_to_their_priors(adapted):
    """Adaptive loops in lockstep holding 3 N*m: the hysteresis coefficient alpha_m moves away
    from its prior in controller.yaml; after ~/reset_adaptation a controller_state (at most 10
    samples of adaptation after the reset) is back near the prior, against how far it moved."""
    from mr_actuator_ros.control import load_controller_params
    from mr_actuator_ros.interface import state_names
    probe, states = adapted.probe, adapted.states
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
    # the loop adapts from the plant's start: alpha_m is 2-3 % off within its first 10 samples
    # and at its plateau (3 %) from 0.4 s on here; judged from a state 0.5 s on, the 3 N*m held
    assert probe.spin_until(lambda: _stamp_s(states[-1]) > 0.5, 60.0)
    moved = off(states[-1])
    assert moved > 0.01, moved                            # the loop adapted
    n = len(states)
    resp = _call(probe, adapted.reset)
    assert resp.success
    assert 'reset to their priors' in resp.message, resp.message
    # the rows from just before the call on: the first one back near the prior (waited for: a
    # probe behind a loaded host receives the rows of before the reset first)
    dist = []

    def back():
        dist.extend(off(r) for r in states[n - 1 + len(dist):])
        return any(d < 0.2 * moved for d in dist[1:])
    assert probe.spin_until(back, 30.0), (moved, dist[:20], len(dist))
    k = next((i for i in range(1, len(dist)) if dist[i] < 0.2 * moved), None)
    assert dist[k] < 0.2 * moved < dist[0], (dist[0], dist[k], moved)


def test_too_high_a_gain_trips_reports_and_rearms(arm, sensors):
    probe, diags, client, js = arm.probe, arm.diags, arm.params, sensors
    _from(arm, 'pid')
    assert probe.spin_until(lambda: len(js) > 0, 30.0)

    def pid_reports():
        return [(t, st) for t, st in _loop_reports(diags) if status_values(st)['mode'] == 'pid']
    # the default gain holding 3 N*m: a report from 0.5 s of simulated time after the first one
    # in pid mode (stamps, not the probe's clock: a probe behind a loaded host receives them
    # late); unstable gains trip in 10-90 ms (docs/measurements.md "Supervisor")
    assert probe.spin_until(lambda: pid_reports(), 30.0)
    t_pid = pid_reports()[0][0]
    assert probe.spin_until(lambda: pid_reports()[-1][0] >= t_pid + 0.5, 60.0)
    for _, st in pid_reports():
        assert st.level == DiagnosticStatus.OK, st
        assert status_values(st)['supervisor_tripped'] == 'False', st

    assert _set(probe, client, kp_a_per_nm=1.0)[0].successful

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
    assert probe.spin_until(lambda: _stamp_s(js[-1]) > t_trip + 0.4, 60.0)
    # every clutch at 0 A from the trip on, and the load cell back under the capacity in 0.2 s
    rows = [joint_sample(m) for m in js]
    stamps = np.array([r[0] for r in rows])
    eff = np.array([r[4][:2] for r in rows])
    after = stamps > t_trip
    assert after.sum() > 300, 'samples after the trip'
    capacity = 15.31
    ringing = np.abs(eff[~after][-100:, 0]).max()
    assert ringing > 3 * SETPOINT_NM, ringing          # it was ringing: 3x the setpoint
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
    r = _set(probe, client, mode='adaptive')[0]
    assert not r.successful and '~/rearm' in r.reason, r.reason

    # the gain back, re-armed: OK and tracking again
    assert _set(probe, client, kp_a_per_nm=arm.kp0)[0].successful
    resp = _call(probe, arm.rearm)
    assert resp.success
    assert 're-armed (was: joint1' in resp.message, resp.message
    # holding the 3 N*m setpoint again (the mean of half a second) within 2 s of simulated
    # time: waited for until then, by the samples' stamps, from the first controller_state with
    # current on a clutch again (the re-arm on the simulated clock, however late the probe)
    scan = {'i': 0, 't': None}

    def rearmed():
        for raw in arm.states[scan['i']:]:
            scan['i'] += 1
            t, row = clutch_states(raw)
            if t > t_trip + 0.4 and any(row[c]['current_command'] != 0.0 for c in clutches):
                scan['t'] = t
                return True
        return False
    assert probe.spin_until(rearmed, 60.0), 'no current after the re-arm'
    t_rearm = scan['t']
    seen, due = [np.nan], [0.0]

    def holding_or_2_s():
        if time.monotonic() < due[0]:       # 500 samples to parse: 10 times a second
            return False
        due[0] = time.monotonic() + 0.1
        if len(js) < 500:
            return False
        last = js[-500:]
        if _stamp_s(last[0]) <= t_rearm:
            return False
        seen[0] = float(np.mean([joint_sample(m)[4][0] for m in last]))
        return abs(seen[0] - SETPOINT_NM) < 0.5 or _stamp_s(last[-1]) > t_rearm + 2.0
    n = len(js)
    assert probe.spin_until(lambda: len(js) > n + 100 and holding_or_2_s(), 60.0)
    assert abs(seen[0] - SETPOINT_NM) < 0.5, seen[0]

    def ok_again():
        st = latest_status(diags, LOOP)
        return st.level == DiagnosticStatus.OK and status_values(st)['supervisor_trips'] == '1'
    assert probe.spin_until(ok_again, 30.0), latest_status(diags, LOOP)
