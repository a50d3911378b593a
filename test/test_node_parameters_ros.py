"""The nodes' parameters as a ROS user meets them, through rclpy's parameter client (what
`ros2 param describe/get/set` use): described, range-checked, read-only where start-up only, and
every run-time parameter taking effect on the running node. Then the loop under parameter and
service traffic: every call answered, the mode switched there and back (the loop's timing under
it is benchmarks/bench_param_traffic.py's). The realtime tests share one set of nodes (the `arm`
fixture, started after the tests that need none or other ones)."""
import math
import os
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rosutil import TEST_PYTHONPATH, RosProbe, latest_status, needs_install, status_values
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from mr_actuator_ros import cdr
from mr_actuator_ros.experiments.processes import ProcessSet, log_until
from mr_actuator_ros.parameters import declarations

pytestmark = [pytest.mark.ros, needs_install]
NODES = ('arm_sim', 'torque_controller', 'torque_reference')
LOOP = 'torque_controller: loop joint1_pos'


def _wait(probe, fut, timeout_s=20.0):
    assert probe.spin_until(fut.done, timeout_s), 'no answer'
    return fut.result()


def _set(probe, client, **values):
    res = _wait(probe, client.set_parameters([Parameter(k, value=v) for k, v in values.items()]))
    return [(r.successful, r.reason) for r in res.results]


def _diags(probe, diags, wanted: dict, timeout_s=30.0, since: int | None = None):
    """Wait for each /diagnostics status named in ``wanted`` ({name: {key: want}}) to report
    its values (as text): one wait for several parameters set one after the other. ``since``:
    ``len(diags)`` when the last of them was set (default: now)."""
    def ok():
        for name, kv in wanted.items():
            st = latest_status(diags, name)
            if st is None or any(status_values(st).get(k) != v for k, v in kv.items()):
                return False
        return True
    n = len(diags) if since is None else since
    # a report newer than the set: at least one more after it (1 Hz)
    assert probe.spin_until(lambda: len(diags) >= n + 2 and ok(), timeout_s), \
        (wanted, [latest_status(diags, name) for name in wanted])


def _diag(probe, diags, name, key, want, timeout_s=30.0):
    """Wait for /diagnostics status ``name`` to report ``key`` == ``want`` (as text)."""
    _diags(probe, diags, {name: {key: want}}, timeout_s)


def _window(probe, msgs, n, decode, timeout_s=15.0):
    """The next ``n`` messages of a collection, decoded (a window by count, not by time: a
    probe behind a loaded host takes them later)."""
    del msgs[:]
    assert probe.spin_until(lambda: len(msgs) >= n, timeout_s), (len(msgs), n)
    return np.array([decode(m) for m in msgs[:n]])


def _log_between(path, t0_s: float, t1_s: float) -> str:
    """A process log's lines stamped (``[LEVEL] [epoch]``) after ``t0_s`` and no later than
    ``t1_s``: what the shared nodes logged during one test."""
    import re
    stamp = re.compile(r'\[\w+\] \[(\d+\.\d+)\]')
    out = []
    for line in log_until(path, t1_s).splitlines():
        m = stamp.match(line)
        if m is not None and float(m.group(1)) > t0_s:
            out.append(line)
    return '\n'.join(out)


@pytest.mark.parametrize('sim_time, given, deployment, a_per_s', [
    (False, None, 'ros', 600.0), (True, None, 'paper', 1500.0),
    (False, 'paper', 'paper', 1500.0)])
def test_a_resolved_parameter_shows_the_value_in_use(sim_time, given, deployment, a_per_s):
    """torque_controller's deployment, resolved from the timing unless given, reads back as the one
    the gains' defaults came from (``ros2 param get`` shows what runs)."""
    import rclpy
    from rclpy.node import Node

    from mr_actuator_ros.experiments.processes import pick_domain_id
    from mr_actuator_ros.nodes.common import declare_parameters
    from mr_actuator_ros.runtime.controller import default_gains
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    ctx = rclpy.Context()
    ctx.init(domain_id=pick_domain_id())
    overrides = [Parameter('use_sim_time', value=sim_time)]
    if given is not None:
        overrides.append(Parameter('deployment', value=given))
    node = Node('torque_controller', context=ctx, parameter_overrides=overrides)
    try:
        p = declare_parameters(node, 'torque_controller',
                               defaults=lambda v: default_gains(v, sim_time))
        assert p['deployment'] == node.get_parameter('deployment').value == deployment
        assert p['a_per_s'] == node.get_parameter('a_per_s').value == a_per_s
    finally:
        node.destroy_node()
        ctx.shutdown()


def test_one_parameter_path_checks_on_set_and_applies_post_set():
    """declare_parameters' path, as a node takes ``ros2 param set`` (rclpy's set_parameters
    runs the same callbacks as the service): the declaration's check, then the node's
    ``validate`` (a refusal changes nothing and applies nothing), then ``apply`` with the new
    settings; the settings handed out are read-only and stay as they were."""
    import rclpy
    from rclpy.node import Node

    from mr_actuator_ros.experiments.processes import pick_domain_id
    from mr_actuator_ros.nodes.common import declare_parameters
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    ctx = rclpy.Context()
    ctx.init(domain_id=pick_domain_id())
    node = Node('torque_reference', context=ctx,
                parameter_overrides=[Parameter('amplitude_nm', value=2)])
    checked, applied = [], []

    def validate(p, changes):
        checked.append((p['amplitude_nm'], dict(changes)))
        if changes.get('amplitude_nm') == 13.0:
            raise ValueError('amplitude_nm: 13 N*m refused by the node')

    try:
        p = declare_parameters(node, 'torque_reference', validate=validate,
                               apply=lambda p, changes: applied.append((p, dict(changes))))
        assert p['amplitude_nm'] == p.amplitude_nm == 2.0 and isinstance(p.amplitude_nm, float)
        with pytest.raises(AttributeError):
            p.amplitude_nm = 5.0
        ok = node.set_parameters([Parameter('amplitude_nm', value=4)])[0]
        assert ok.successful and checked == [(4.0, {'amplitude_nm': 4.0})]
        (after, changes), = applied
        assert after['amplitude_nm'] == 4.0 and changes == {'amplitude_nm': 4.0}
        assert p['amplitude_nm'] == 2.0 and after['joint'] == p['joint']
        bad = node.set_parameters([Parameter('amplitude_nm', value=13.0)])[0]
        assert not bad.successful and '13 N*m refused' in bad.reason and len(applied) == 1
        out = node.set_parameters([Parameter('amplitude_nm', value=1e6)])[0]
        assert not out.successful and 'amplitude_nm' in out.reason and len(checked) == 2
        assert node.get_parameter('amplitude_nm').value == 4.0
    finally:
        node.destroy_node()
        ctx.shutdown()


def test_the_shipped_params_file_declares_every_node():
    """config/arm_params.yaml, which arm.launch.xml hands all four nodes: each declares from it
    as it starts (an empty list there, `failed_hall_sensors: []`, reaches rclpy as NOT_SET and
    is the empty list, not a refusal)."""
    import rclpy
    from rclpy.node import Node

    from mr_actuator_ros.experiments.processes import pick_domain_id
    from mr_actuator_ros.nodes.arm_sim import _plant_defaults
    from mr_actuator_ros.nodes.common import declare_parameters
    from mr_actuator_ros.parameters import declarations
    from mr_actuator_ros.runtime.controller import default_gains
    from rosutil import ROOT
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    params_file = os.path.join(ROOT, 'config', 'arm_params.yaml')
    defaults = {'arm_sim': _plant_defaults, 'torque_controller': lambda v: default_gains(v, False),
                'torque_reference': None, 'bag_recorder': None}
    for name, resolve in defaults.items():
        ctx = rclpy.Context()
        ctx.init(args=['--ros-args', '--params-file', params_file], domain_id=pick_domain_id())
        node = Node(name, context=ctx)
        try:
            p = declare_parameters(node, name, defaults=resolve)
            assert set(p) == set(declarations(name)), name
            # (an empty array is declared by its type and stays unset: rclpy has no empty one)
            assert all(node.get_parameter(k).value == v for k, v in p.items() if v != []), name
        finally:
            node.destroy_node()
            ctx.shutdown()
        if name == 'arm_sim':
            assert p['failed_hall_sensors'] == [] and p['motor_speed_rad_s'] > 0
        if name == 'bag_recorder':
            assert p['custom_data'] == []
        if name == 'torque_controller':
            assert p['deployment'] == 'ros' and p['a_per_s'] == 600.0


def test_state_publish_divider_takes_effect(ros):
    """``state_publish_divider`` set at run time: controller_state every 10th control sample,
    then every 4th. In lockstep a control sample is a simulation step and the states are stamped
    with it, so the spacing is exact whatever the host does (in realtime a loaded host gives up
    samples, and the states per second are its own)."""
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200)
    states = probe.collect(JointState, '/mr_arm/controller_state', 5000, raw=True)
    procs.start('torque_controller', params={'use_sim_time': True})
    # paced at real time: the two nodes leave the probe a core (1.4 s of it for the 200 states)
    procs.start('arm_sim', params={'timing': 'lockstep', 'real_time_factor': 1.0,
                                   'wait_for_subscribers': 1, 'wait_for_clock_subscribers': 1})
    tc = AsyncParameterClient(probe.node, 'torque_controller')
    assert tc.wait_for_services(timeout_sec=30.0)

    def spaced(ms, n=100):
        """The newest ``n`` states received, each ``ms`` after the one before (a probe behind
        the host first takes what was in flight)."""
        def ok():
            if len(states) <= n:
                return False
            stamps = np.array([cdr.stamp_ns(m) for m in states[-n - 1:]])
            return bool(np.all(np.diff(stamps) == round(ms * 1e6)))
        return probe.spin_until(ok, 30.0)
    assert spaced(10.0)
    assert _set(probe, tc, state_publish_divider=4) == [(True, '')]
    _diag(probe, diags, LOOP, 'state_publish_divider', '4')
    assert spaced(4.0)


@pytest.fixture(scope='module')
def arm(tmp_path_factory):
    """arm_sim, torque_controller and torque_reference on the shipped defaults (but the
    supervisor), shared by the module's realtime tests: (ProcessSet, probe, parameter clients,
    /diagnostics, the start-up values of the controller's gains, when the start-up ended)."""
    procs = ProcessSet(log_dir=tmp_path_factory.mktemp('parameters') / 'logs')
    procs.env['PYTHONPATH'] = TEST_PYTHONPATH
    probe = RosProbe(procs)
    try:
        diags = probe.collect(DiagnosticArray, '/diagnostics', 200)
        js = probe.collect(JointState, '/joint_states', 100, raw=True, lossy=True)
        procs.start('arm_sim')
        # supervisor off: on wall clocks a loaded host can ring the loop and trip it (that is
        # its job, test_supervisor*.py); here the parameters are under test, not the loop's
        # timing
        procs.start('torque_controller', params={'supervisor': False})
        procs.start('torque_reference', params={'amplitude_nm': 3.0, 'frequency_hz': 1.0})
        clients = {n: AsyncParameterClient(probe.node, n) for n in NODES}
        for c in clients.values():
            assert c.wait_for_services(timeout_sec=30.0)
        assert probe.spin_until(lambda: latest_status(diags, LOOP) is not None and len(js) > 10,
                                30.0)
        probe.uncollect('/joint_states')
        started = time.time()
        # the gains as the node started, before any test sets them
        gains = {v: x.double_value for v, x in zip(('a_per_s', 'kappa'), _wait(
            probe, clients['torque_controller'].get_parameters(['a_per_s', 'kappa'])).values)}
        yield procs, probe, clients, diags, gains, started
    finally:
        procs.close()
        probe.close()


def test_described_ranged_and_read_only_as_declared(arm):
    procs, probe, clients, diags, gains, _ = arm
    for node, client in clients.items():
        decls = declarations(node)
        listed = _wait(probe, client.list_parameters([], 0)).result.names
        assert set(decls) <= set(listed), set(decls) - set(listed)
        descs = _wait(probe, client.describe_parameters(list(decls))).descriptors
        for d, desc in zip(decls.values(), descs):
            assert desc.description.startswith(d.description), (node, d.name)
            assert desc.read_only == d.read_only, (node, d.name)
            assert desc.additional_constraints == d.rule(), (node, d.name)
            if d.type == 'double' and (d.lo is not None or d.hi is not None or d.gt is not None):
                r = desc.floating_point_range[0]
                assert r.to_value == (math.inf if d.hi is None else d.hi), (node, d.name)
        # every start-up parameter refuses a set, even to its own value, with the reason
        current = _wait(probe, client.get_parameters(list(decls))).values
        for d, v in zip(decls.values(), current):
            if d.read_only:
                value = parameter_value_to_python(v)
                [(ok, reason)] = _set(probe, client, **{d.name: value})
                assert not ok and 'read-only' in reason, (node, d.name, reason)
    tc = clients['torque_controller']
    # the deployment in use, and a gain's default its value as the node started (ros:
    # controller.yaml realtime_gains)
    gs = _wait(probe, tc.get_parameters(['deployment'])).values[0].string_value
    assert gs == 'ros', gs
    assert (gains['a_per_s'], gains['kappa']) == (600.0, 100.0)
    [(ok, reason)] = _set(probe, tc, a_per_s=-5.0)
    assert not ok and ('out of range' in reason.lower() or '> 0' in reason), reason
    [(ok, reason)] = _set(probe, tc, field_timeout_s=0.0)
    assert not ok and 'field_timeout_s: must be > 0' in reason, reason
    [(ok, reason)] = _set(probe, tc, mode='PID')
    assert not ok and 'one of: adaptive, pid' in reason, reason
    [(ok, reason)] = _set(probe, tc, kappa=math.nan)
    assert not ok, reason
    [(ok, reason)] = _set(probe, tc, use_sim_time=True)
    assert not ok and 'start-up only' in reason, reason
    # a whole number for a double is taken as that double (ros2 param set a_per_s 700)
    assert _set(probe, tc, a_per_s=700) == [(True, '')]
    v = _wait(probe, tc.get_parameters(['a_per_s'])).values[0]
    assert v.type == ParameterType.PARAMETER_DOUBLE and v.double_value == 700.0


def test_every_run_time_parameter_takes_effect(arm):
    procs, probe, clients, diags, _, _ = arm
    tc, sim, ref = clients['torque_controller'], clients['arm_sim'], clients['torque_reference']
    # torque_controller: read back from the running loop (its /diagnostics report the gains,
    # timeouts and divider the loop objects hold, not the parameters). Set one after the other,
    # each answered, then read back together from a report after the last set.
    gains = (('a_per_s', 650.0), ('nu', 2.0e-8), ('kappa', 80.0), ('field_timeout_s', 0.25),
             ('setpoint_timeout_s', 5.0))
    for key, value in gains:
        assert _set(probe, tc, **{key: value}) == [(True, '')], key
    # controller_state every N ticks: read back from the running node (its effect on the stream
    # is judged in lockstep, where ticks are steps: test_state_publish_divider_takes_effect)
    assert _set(probe, tc, state_publish_divider=4) == [(True, '')]
    # arm_sim's command timeout reads back from its report
    assert _set(probe, sim, command_timeout_s=0.3) == [(True, '')]
    _diags(probe, diags, {LOOP: {'state_publish_divider': '4',
                                 **{k: f'{v:.6g}' for k, v in gains}},
                          'arm_sim: plant': {'command_timeout_s': '0.3'}})
    assert _set(probe, tc, mode='pid') == [(True, '')]
    pid = (('kp_a_per_nm', 1.0e-4), ('ki_a_per_nm_s', 20.0), ('kd_a_s_per_nm', 1.0e-8))
    for key, value in pid:
        assert _set(probe, tc, **{key: value}) == [(True, '')], key
    _diags(probe, diags, {LOOP: {'mode': 'pid', **{k: f'{v:.6g}' for k, v in pid}}})
    assert _set(probe, tc, mode='adaptive') == [(True, '')]
    assert _set(probe, tc, supervisor=True) == [(True, '')]
    # (the adaptive gains were kept)
    _diags(probe, diags, {LOOP: {'mode': 'adaptive', 'a_per_s': '650', 'supervisor': 'on'}})
    assert _set(probe, tc, supervisor=False) == [(True, '')]
    # read back at the end, once a report has come (the checks below meanwhile)
    supervisor_off = len(diags)

    # arm_sim: the motor speed shows in /joint_states, /joint_states every joint_states_divider
    # steps, the truth topic stops
    js = probe.collect(JointState, '/joint_states', 5000, raw=True)
    motor = lambda raw: (lambda s: s[3][s[1].index('motor')])(cdr.joint_state(raw))  # noqa: E731
    # (waits on the stream itself, not a fixed time: a probe behind a loaded host lags)
    assert _set(probe, sim, motor_speed_rad_s=12) == [(True, '')]
    assert probe.spin_until(lambda: len(js) and motor(js[-1]) == 12.0, 10.0)
    # the next 30 samples (0.3 s of them), every one at the new speed
    assert np.allclose(_window(probe, js, 30, motor), 12.0)
    # /joint_states every joint_states_divider steps (by its own stamps)
    assert _set(probe, sim, joint_states_divider=2) == [(True, '')]

    def js_period():
        del js[:]
        assert probe.spin_until(lambda: len(js) > 60, 10.0)
        return float(np.median(np.diff([cdr.joint_state(m)[0] for m in js[-50:]])))
    assert probe.spin_until(lambda: abs(js_period() - 0.002) < 2e-4, 10.0)
    probe.uncollect('/joint_states')
    # best effort, the newest 200: a probe behind a loaded host never catches up with 1.5 kHz
    # taken in full, and the wait below is on the newest
    js = probe.collect(JointState, '/joint_states', 200, raw=True, lossy=True)
    truth = probe.collect(JointState, '/mr_arm/ground_truth/effort', 200, raw=True, lossy=True)
    assert probe.spin_until(lambda: len(truth) > 50, 20.0)
    assert _set(probe, sim, publish_ground_truth=False) == [(True, '')]
    # the truth topic stops: judged by the samples' own stamps (the system clock in realtime),
    # since a probe behind a loaded host still takes samples published before the change; once
    # the probe holds /joint_states (the same node's, the same steps) stamped 0.5 s after the
    # change, a truth sample of those steps would be in too
    off_ns = time.time_ns()
    assert probe.spin_until(lambda: js and cdr.stamp_ns(js[-1]) > off_ns + 500_000_000, 20.0)
    late = [cdr.stamp_ns(m) - off_ns for m in truth if cdr.stamp_ns(m) > off_ns]
    assert not late, f'{len(late)} truth samples stamped after the change'
    probe.uncollect('/mr_arm/ground_truth/effort')
    probe.uncollect('/joint_states')

    # torque_reference: each trajectory parameter changes the setpoint stream
    sp = probe.collect(JointState, '/mr_arm/torque_setpoint', 200, raw=True, lossy=True)

    def setpoint(raw):
        return cdr.joint_state(raw)[4][0]

    def stream(check, n, **values):
        """Set atomically (one callback, one new trajectory, as a params file would), then the
        stream until a window of ``n`` samples of it passes ``check``: the samples are
        unstamped, and a probe behind a loaded host first receives the old trajectory's last
        (lossy) samples."""
        res = _wait(probe, ref.set_parameters_atomically(
            [Parameter(k, value=v) for k, v in values.items()])).result
        assert res.successful, (values, res.reason)
        end = time.monotonic() + 15.0
        while True:
            x = _window(probe, sp, n, setpoint)
            if check(x) or time.monotonic() > end:
                return check(x), values, x[:5], x[-5:]

    # windows of 100 samples (0.1 s at 1 kHz) where a level is judged; of 200 where a swing is:
    # 4 periods of the 20 Hz sinusoid, 2 of the multisine's lowest frequency, 1 of the 5 Hz
    # scenario's
    checks = [
        (lambda x: np.allclose(x, 1.25), 100, dict(type='constant', value_nm=1.25)),
        (lambda x: 1.48 < x.min() < 1.6 and 2.4 < x.max() < 2.52, 200,
         dict(type='sinusoid', amplitude_nm=0.5, offset_nm=2.0, frequency_hz=20.0, phase_rad=1.0)),
        (lambda x: np.allclose(x, -1.5), 100, dict(type='ramp', t0_s=0.0, t1_s=0.001, v0_nm=0.0,
                                                   v1_nm=-1.5)),
        (lambda x: np.allclose(x, 0.5), 100, dict(v0_nm=0.5, t1_s=2.0e5, t0_s=1.0e5)),  # before
        (lambda x: np.allclose(x, 0.75), 100, dict(type='steps', times_s=[0.001],
                                                   levels_nm=[0.0, 0.75])),
        (lambda x: np.all(np.abs(x - 1.0) <= 0.3 + 1e-9) and np.ptp(x) > 0.1, 200,
         dict(type='multisine', amplitude_nm=0.3, offset_nm=1.0, f_min_hz=10.0, f_max_hz=40.0,
              n_freq=3)),
        (lambda x: np.ptp(x) < 1e-12, 100, dict(type='sinusoid', duration_s=0.001)),  # held
        (lambda x: x.max() > 5.0 and x.min() < -5.0, 200,                          # 6 N*m sine
         dict(duration_s=0.0, scenario='2dof_sine_5hz')),
    ]
    for check, n, values in checks:
        result = stream(check, n, **values)
        assert result[0], result[1:]
    # refused, and nothing changed: a field the scenario overrides, a trajectory that is none
    [(ok, reason)] = _set(probe, ref, amplitude_nm=1.0)
    assert not ok and 'no effect while scenario' in reason, reason
    res = _wait(probe, ref.set_parameters_atomically([Parameter('scenario', value=''),
        Parameter('type', value='steps'), Parameter('times_s', value=[1.0, 2.0]),
        Parameter('levels_nm', value=[0.0])])).result
    assert not res.successful and 'levels' in res.reason, res.reason
    x = _window(probe, sp, 200, setpoint)
    assert x.max() > 5.0
    probe.uncollect('/mr_arm/torque_setpoint')
    _diags(probe, diags, {LOOP: {'supervisor': 'off'}}, since=supervisor_off)


def test_parameter_and_service_traffic_does_not_reach_the_loop(arm):
    """100 parameter get/set calls, 100 service calls and a mode switch there and back during a
    run (one client, as a ros2cli session's calls, back to back; each new ros2cli *process*
    adds a DDS participant, whose discovery stalls every node of the machine:
    docs/measurements.md)."""
    procs, probe, clients, diags, _, started = arm
    tc = clients['torque_controller']
    begin = time.time()
    rearm = probe.node.create_client(Trigger, '/torque_controller/rearm')
    assert rearm.wait_for_service(timeout_sec=10.0)
    kappa = _wait(probe, tc.get_parameters(['kappa'])).values[0].double_value
    mode = _wait(probe, tc.get_parameters(['mode'])).values[0].string_value
    assert mode == 'adaptive', mode
    for i in range(100):
        if i == 30:
            assert _set(probe, tc, mode='pid') == [(True, '')]
        if i == 60:
            assert _set(probe, tc, mode='adaptive') == [(True, '')]
        if i % 2:
            vals = _wait(probe, tc.get_parameters(['kappa', 'mode'])).values
            assert vals[0].double_value == kappa
        else:
            assert _set(probe, tc, kappa=kappa) == [(True, '')]
        resp = _wait(probe, rearm.call_async(Trigger.Request()))
        assert resp.success and 'not tripped' in resp.message
    _diag(probe, diags, LOOP, 'mode', 'adaptive')
    end = time.time()
    ctl = _log_between(procs.log_dir / 'torque_controller.log', begin, end)
    sim = _log_between(procs.log_dir / 'arm_sim.log', begin, end)
    assert ctl.count('mode switched to') == 2
    # Stale trips and timeouts on wall clocks are the host's (a loaded machine starves the loop
    # whatever the calls do): reported here, measured against a quiet window by
    # benchmarks/bench_param_traffic.py. What the configuration decides is asserted: a run with
    # the shipped defaults warns of nothing at start-up (scheduling, parameters), nor of them
    # during the calls.
    print(f"stale trips {ctl.count('field data stale')}, arm_sim timeouts "
          f"{sim.count('no current command')} during the calls")
    for name in NODES:
        path = procs.log_dir / f'{name}.log'
        log = log_until(path, started) + '\n' + _log_between(path, begin, end)
        startup = [line for line in log.splitlines()
                   if 'scheduling' in line or 'parameter' in line]
        assert not any('[WARN]' in line or '[ERROR]' in line for line in startup), (name, startup)
