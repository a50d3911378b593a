"""arm_composed as a ROS user meets it: arm_sim and torque_controller as two nodes of one process,
each with its name, namespace, parameters (a params file's node sections, node-prefixed ``-p``),
topics, services, action, log level and /diagnostics, through rclpy's parameter, service and
action clients; a parameter both nodes declare given bare is refused with the way to give it; a
killed arm_composed leaves the recorder's bag whole. (Bad bytes in both compositions:
test_bad_bytes_ros.py; lockstep = offline in both: test_lockstep_ros.py.)"""
import json
import signal

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosbags.highlevel import AnyReader
from rosutil import (TEST_PYTHONPATH, RosProbe, latest_status, needs_install, recorder_received,
                     status_values)
from std_srvs.srv import Trigger

from mr_actuator_ros.experiments.processes import ProcessSet
from mr_actuator_ros.parameters import declarations

pytestmark = [pytest.mark.ros, needs_install]
NS = '/arm3'
SIM = 'sim3'                 # arm_sim renamed by a node-prefixed remap
PARAMS = f"""/**/{SIM}:
  ros__parameters:
    joint_states_divider: 5
/**/torque_controller:
  ros__parameters:
    state_publish_divider: 4
"""
LOOP = 'torque_controller: loop joint1_pos'


def _wait(probe, fut, timeout_s=20.0):
    assert probe.spin_until(fut.done, timeout_s), 'no answer'
    return fut.result()


@pytest.fixture(scope='module')
def composed(tmp_path_factory):
    """arm_composed in realtime under NS, arm_sim renamed SIM, with a params file and prefixed
    values; the controller's info logs on, arm_sim's at warn (a log level per node)."""
    tmp = tmp_path_factory.mktemp('composed')
    (tmp / 'params.yaml').write_text(PARAMS)
    procs = ProcessSet(log_dir=tmp / 'logs')
    procs.env['PYTHONPATH'] = TEST_PYTHONPATH
    probe = RosProbe(procs)
    try:
        diags = probe.collect(DiagnosticArray, f'{NS}/diagnostics', 200)
        procs.start('arm_composed', '--ros-args', '-r', f'__ns:={NS}', '-r',
                    f'arm_sim:__node:={SIM}', '--params-file', str(tmp / 'params.yaml'),
                    '--log-level', f'{NS[1:]}.{SIM}:=warn',
                    params={'torque_controller.mode': 'pid', 'arm_sim.seed': 3,
                            'torque_controller.supervisor': False})
        assert probe.spin_until(lambda: latest_status(diags, LOOP) is not None and
                                latest_status(diags, 'arm_sim: plant') is not None, 60.0), \
            (procs.log_dir / 'arm_composed.log').read_text()[-3000:]
        yield procs, probe, diags
    finally:
        procs.close()
        probe.close()


def test_both_nodes_keep_their_names_topics_and_diagnostics(composed):
    procs, probe, diags = composed
    names = set(probe.node.get_node_names_and_namespaces())
    assert {(SIM, NS), ('torque_controller', NS)} <= names, names
    wiring = {f'{NS}/mr_arm/sensors': (SIM, 'torque_controller'),
              f'{NS}/mr_arm/current_command': ('torque_controller', SIM)}
    for topic, (pub, partner) in wiring.items():
        assert pub in {i.node_name for i in probe.node.get_publishers_info_by_topic(topic)}
        # StepLink: the partner takes them by a call in the process, not by a subscription
        readers = {i.node_name for i in probe.node.get_subscriptions_info_by_topic(topic)}
        assert partner not in readers, (topic, readers)
    for name in (LOOP, 'arm_sim: plant'):
        v = status_values(latest_status(diags, name))
        assert v['composition'] == 'composed', (name, v)
    assert status_values(latest_status(diags, 'arm_sim: plant'))['joint_states_divider'] == '5'
    assert int(status_values(latest_status(diags, LOOP))['control_samples']) > 0


def test_each_node_has_its_own_parameters(composed):
    procs, probe, _ = composed
    sim = AsyncParameterClient(probe.node, f'{NS}/{SIM}')
    ctl = AsyncParameterClient(probe.node, f'{NS}/torque_controller')
    assert sim.wait_for_services(timeout_sec=30.0) and ctl.wait_for_services(timeout_sec=30.0)
    for client, stem in ((sim, 'arm_sim'), (ctl, 'torque_controller')):
        listed = set(_wait(probe, client.list_parameters([], 0)).result.names)
        assert set(declarations(stem)) <= listed, set(declarations(stem)) - listed
    got = _wait(probe, sim.get_parameters(['mode', 'seed', 'joint_states_divider',
                                           'use_sim_time'])).values
    assert [v.string_value for v in got[:1]] == ['blocked']          # its own default
    assert (got[1].integer_value, got[2].integer_value, got[3].bool_value) == (3, 5, False)
    got = _wait(probe, ctl.get_parameters(['mode', 'state_publish_divider', 'use_sim_time',
                                           'deployment'])).values
    assert (got[0].string_value, got[1].integer_value, got[2].bool_value,
            got[3].string_value) == ('pid', 4, False, 'ros')
    # a run-time set reaches its node only, checked as for a separate node
    res = _wait(probe, ctl.set_parameters([Parameter('mode', value='free')])).results[0]
    assert not res.successful and 'one of: adaptive, pid' in res.reason, res.reason
    res = _wait(probe, sim.set_parameters([Parameter('joint_states_divider', value=2)])).results
    assert res[0].successful, res[0].reason
    assert _wait(probe, ctl.get_parameters(['mode'])).values[0].string_value == 'pid'


def test_services_action_and_log_levels_per_node(composed):
    procs, probe, _ = composed
    from mr_actuator_interfaces.action import Calibrate
    from rclpy.action import ActionClient
    client = probe.node.create_client(Trigger, f'{NS}/torque_controller/rearm')
    assert client.wait_for_service(timeout_sec=30.0)
    res = _wait(probe, client.call_async(Trigger.Request()))
    assert res.success and 'nothing to re-arm' in res.message, res.message
    action = ActionClient(probe.node, Calibrate, f'{NS}/torque_controller/calibrate')
    assert action.wait_for_server(timeout_sec=30.0)
    action.destroy()
    log = (procs.log_dir / 'arm_composed.log').read_text()
    # the controller logs at info; arm_sim, at warn, does not
    assert f'[{NS[1:]}.torque_controller]: torque_controller: mode=pid' in log, log[-2000:]
    assert 'arm_sim: mode=' not in log, log[-2000:]


def test_a_parameter_both_nodes_declare_given_bare_is_refused_with_the_way(tmp_path):
    with ProcessSet(log_dir=tmp_path / 'logs') as procs:
        procs.env['PYTHONPATH'] = TEST_PYTHONPATH
        p = procs.start('arm_composed', params={'mode': 'pid'})
        assert p.wait(60) == 2
    out = (tmp_path / 'logs' / 'arm_composed.log').read_text()
    assert 'error: arm_sim: parameter mode' in out, out
    assert 'arm_sim.mode:=' in out and 'torque_controller.mode:=' in out, out


def test_a_killed_arm_composed_leaves_the_bag_whole(ros, tmp_path):
    procs, probe = ros
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    bag = tmp_path / 'bag'
    procs.start('bag_recorder', params={'output': str(bag)})
    procs.start('arm_composed', params={'torque_controller.supervisor': False})
    assert probe.spin_until(lambda: recorder_received(diags, '/mr_arm/sensors') > 1000, 60.0)
    procs.send_signal('arm_composed', signal.SIGKILL)
    procs.procs['arm_composed'].wait(10)
    code = procs.stop('bag_recorder')
    log = (procs.log_dir / 'bag_recorder.log').read_text()
    assert 'bag closed' in log, log[-2000:]
    # known defect (docs/measurements.md): after its bag is closed, the recorder can die in
    # rclpy's teardown (SIGSEGV) while the killed process's writers are still in discovery
    assert code in (0, -signal.SIGSEGV), (code, log[-2000:])
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        n = sum(1 for _ in reader.messages(
            connections=[c for c in reader.connections if c.topic == '/mr_arm/sensors']))
    # everything the recorder took is in the bag (a recorder behind a loaded host may drop
    # some from its queue, and says so): nothing of it lost by the kill
    custom = yaml.safe_load((bag / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['custom_data']
    received, dropped = (json.loads(custom[k]) for k in ('recorder_received', 'recorder_dropped'))
    for topic in ('/mr_arm/sensors', '/mr_arm/current_command'):
        assert counts[topic] == received[topic] - dropped.get(topic, 0) > 0, (topic, counts)
    assert counts['/mr_arm/sensors'] == n
    assert received['/mr_arm/sensors'] > 1000, received
