"""Bad bytes on the wire: any process on the domain can publish any payload on the topics the
nodes subscribe to. Truncated, header-only, empty, oversized, random and big-endian payloads and
valid but unusual messages (empty arrays, missing or extra names) are sent over DDS from a raw
publisher, in both timings: every node keeps running, refuses and counts what it cannot use (on
/diagnostics, per topic), its loop keeps stepping, and `mr_arm analyze` of the recorded bag
skips and counts what no decoder reads instead of dying."""
import math
import random
import struct

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy._rclpy_pybind11 import RCLError
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from rosutil import latest_status, needs_install, status_values
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros import interface
from mr_actuator_ros.experiments.composition import COMPOSITIONS, arm_keys, start_arm

pytestmark = [pytest.mark.ros, needs_install]


def _be_float64(v: float) -> bytes:
    return b'\x00\x00\x00\x00' + struct.pack('>d', v)


def _payloads(valid: bytes, rng: random.Random) -> list[bytes]:
    out = [b'', b'\x00\x01\x00\x00', valid[:len(valid) // 2], valid[:13], valid[:-1],
           valid + bytes(rng.getrandbits(8) for _ in range(2000)),
           b'\x00\x01\x00\x00' + b'\xff' * 64]
    out += [bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 200))) for _ in range(20)]
    return out


def _unusual_joint_states(names: list[str]) -> list[bytes]:
    """Valid JointState messages a topic's reader cannot use as they are."""
    return [serialize_message(JointState()),                                   # all empty
            serialize_message(JointState(name=names)),                        # names, no values
            serialize_message(JointState(name=['nobody'], effort=[1.0])),     # unknown name
            serialize_message(JointState(name=names[:1], effort=[1.0, 2.0])),  # lengths differ
            serialize_message(JointState(name=names[:1] * 2, effort=[0.0, 0.0]))]  # twice


def _sent(probe, topics: dict, rounds: int = 3):
    """Publish every payload of every topic ``rounds`` times (raw bytes, rclpy's publish; the
    few it refuses to send, such as an empty payload, are not counted): {topic: sent}."""
    # transient-local and reliable: matches every reader (/clock and stamped setpoints want it)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pubs = {t: probe.node.create_publisher(typ, t, qos) for t, (typ, _) in topics.items()}
    assert probe.spin_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs.values()),
                            20.0), {t: p.get_subscription_count() for t, p in pubs.items()}
    sent = dict.fromkeys(topics, 0)
    for _ in range(rounds):
        for t, (_, payloads) in topics.items():
            for raw in payloads:
                try:
                    pubs[t].publish(raw)
                except RCLError:
                    continue
                sent[t] += 1
                probe.spin_for(0.002)    # paces the sends: 2 ms apart, the nodes keep taking them
    return sent


def _topics(rng, lockstep: bool) -> dict:
    js = serialize_message(JointState(name=list(interface.SENSOR_NAMES),
                                      position=[0.0] * len(interface.SENSOR_NAMES)))
    cmd = serialize_message(JointState(name=['joint1_pos'], effort=[0.0]))
    sp = serialize_message(JointState(name=['joint2'], effort=[0.0]))
    f64 = serialize_message(Float64(data=0.0))
    sensors_bad = _payloads(js, rng) + _unusual_joint_states(list(interface.SENSOR_NAMES))
    topics = {
        '/mr_arm/sensors': (JointState, sensors_bad),
        '/mr_arm/current_command': (JointState, _payloads(cmd, rng) +
                                    _unusual_joint_states(['joint1_pos', 'joint2'])),
        '/mr_arm/clutch/joint2/current_command': (Float64, _payloads(f64, rng)),
        '/mr_arm/torque_setpoint': (JointState, _payloads(sp, rng) +
                                    _unusual_joint_states(['joint1', 'joint2'])),
        '/mr_arm/joint2/torque_setpoint': (Float64, _payloads(f64, rng) + [_be_float64(0.0)]),
        '/mr_arm/joint_command': (JointState, _payloads(sp, rng) +
                                  _unusual_joint_states(['joint1', 'joint2'])),
    }
    if lockstep:
        clk = serialize_message(Clock())
        topics['/clock'] = (Clock, _payloads(clk, rng))
    return topics


def _refused(diags, name) -> dict:
    st = latest_status(diags, name)
    v = status_values(st) if st is not None else {}
    return {k.split(' ', 1)[1]: int(x) for k, x in v.items() if k.startswith('refused_messages ')}


@pytest.mark.parametrize('composition', COMPOSITIONS)
@pytest.mark.parametrize('timing', ['realtime', 'lockstep'])
def test_bad_bytes_are_refused_and_counted_and_the_loop_runs_on(ros, tmp_path, timing,
                                                                composition):
    procs, probe = ros
    lockstep = timing == 'lockstep'
    diags = probe.collect(DiagnosticArray, '/diagnostics', 200)
    sim_params = {'timing': timing, 'wait_for_subscribers': 2}
    if lockstep:
        sim_params['wait_for_clock_subscribers'] = 3
    ctl_params = {'supervisor': False}
    if composition == 'separate':
        procs.start('torque_controller', params={'use_sim_time': lockstep, **ctl_params})
    procs.start('bag_recorder', params={'use_sim_time': lockstep, 'output': str(tmp_path / 'bag')})
    procs.start('torque_reference', params={'use_sim_time': lockstep, 'amplitude_nm': 2.0,
                                            'wait_for_subscribers': 2})
    clock_sent = 0
    if lockstep:
        # /clock is depth 10, keep-last: once arm_sim runs, a starved reader keeps its newest
        # clocks and drops the probe's few payloads. Sent before arm_sim starts, they are the
        # only /clock traffic; the reference reports them once the clock runs.
        def reference_reads_clock():
            return any(i.node_name == 'torque_reference'
                       for i in probe.node.get_subscriptions_info_by_topic('/clock'))
        assert probe.spin_until(reference_reads_clock, 30.0), 'torque_reference: no /clock reader'
        clocks = {'/clock': _topics(random.Random(2), True)['/clock']}
        clock_sent = _sent(probe, clocks)['/clock']
    if composition == 'separate':
        procs.start('arm_sim', params=sim_params)
    else:           # the controller's clock follows arm_sim's timing
        start_arm(procs, composition, sim_params, ctl_params)
    arm = arm_keys(procs)

    def steps():
        st = latest_status(diags, 'arm_sim: plant')
        return int(status_values(st)['steps']) if st is not None else -1

    def samples():
        st = latest_status(diags, 'torque_controller: loop joint1_pos')
        return int(status_values(st)['control_samples']) if st is not None else -1
    assert probe.spin_until(lambda: steps() > 500 and samples() > 500, 60.0), 'did not start'
    sent = _sent(probe, _topics(random.Random(1), lockstep))
    s0, c0 = steps(), samples()
    ctl_topics = ('/mr_arm/sensors', '/mr_arm/torque_setpoint', '/mr_arm/joint2/torque_setpoint',
                  '/mr_arm/joint_command')
    sim_topics = ('/mr_arm/current_command', '/mr_arm/clutch/joint2/current_command')
    if composition == 'composed':
        # arm_composed's StepLink: the pair hands samples and commands by a call, so neither
        # node reads the other's topic, and the bad payloads on those two reach nobody of it
        linked = {'/mr_arm/sensors': 'torque_controller', '/mr_arm/current_command': 'arm_sim'}
        for topic, node in linked.items():
            readers = {i.node_name for i in probe.node.get_subscriptions_info_by_topic(topic)}
            assert node not in readers and 'bag_recorder' in readers, (topic, readers)
        ctl_topics = tuple(t for t in ctl_topics if t not in linked)
        sim_topics = tuple(t for t in sim_topics if t not in linked)

    def all_counted():
        ctl = _refused(diags, 'torque_controller: loop joint1_pos')
        sim = _refused(diags, 'arm_sim: plant')
        return (all(ctl.get(t, 0) > 0 for t in ctl_topics)
                and all(sim.get(t, 0) > 0 for t in sim_topics))
    # the nodes report what they refused; one that died on a payload never would
    counted = probe.spin_until(all_counted, 60.0)
    for name in arm + ['torque_reference', 'bag_recorder']:
        assert procs.alive(name), (name, (procs.log_dir / f'{name}.log').read_text()[-3000:])
    # lockstep steps as fast as the loaded host answers: the loop runs on, at whatever rate
    assert probe.spin_until(lambda: steps() > s0 + 500 and samples() > c0 + 500, 60.0), \
        ('the loop steps on', s0, steps(), c0, samples())
    ctl = _refused(diags, 'torque_controller: loop joint1_pos')
    sim = _refused(diags, 'arm_sim: plant')
    assert counted, (ctl, sim)
    # every topic refused some of what was sent, and never more than was sent
    for topic in ctl_topics:
        assert 0 < ctl.get(topic, 0) <= sent[topic], (topic, ctl)
    for topic in sim_topics:
        assert 0 < sim.get(topic, 0) <= sent[topic], (topic, sim)
    if lockstep:
        sent['/clock'] += clock_sent
        assert probe.spin_until(
            lambda: _refused(diags, 'torque_reference: joint1').get('/clock', 0), 30.0)
        ref = _refused(diags, 'torque_reference: joint1')
        assert 0 < ref.get('/clock', 0) <= sent['/clock'], ref
    log = (procs.log_dir / f'{arm[0]}.log').read_text()
    assert 'message refused' in log and 'Traceback' not in log
    for name in arm[::-1] + ['torque_reference']:
        assert procs.stop(name) == 0, name
    assert procs.stop('bag_recorder') == 0

    # the bag holds the bad payloads too: the analysis skips and counts them, and flags the run
    from mr_actuator_ros.analysis.bag_analysis import analyze_bag
    result = analyze_bag(tmp_path / 'bag')
    flags = result.flags()
    assert flags['undecodable_messages'], flags
    assert sum(flags['undecodable_messages'].values()) <= sum(sent.values())
    assert not flags['run_ok'] and any('undecodable' in p for p in flags['problems'])
    assert math.isfinite(result.to_json()['joints']['joint1']['rmse_nm'])
    from mr_actuator_ros.tools import analyze, replay
    assert analyze.main([str(tmp_path / 'bag'), '--out', str(tmp_path / 'analysis')]) == 0
    assert replay.main([str(tmp_path / 'bag'), '--json', str(tmp_path / 'replay.json')]) == 0
