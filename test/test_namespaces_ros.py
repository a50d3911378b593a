"""Two arms side by side in two namespaces (`-r __ns:=/armN`, what a <push_ros_namespace> group
does), both closed-loop in lockstep with their /clock remapped into their namespace: each tracks
its own reference, and no topic of one arm reaches the other or the root namespace. A
bag_recorder in /arm1 with its default topics records /arm1's arm and nothing else."""
import pytest
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from rosutil import joint_sample, needs_install
from sensor_msgs.msg import JointState

from mr_actuator_ros import cdr
from mr_actuator_ros.analysis.bag_loading import load_bag

pytestmark = [pytest.mark.ros, needs_install]
ARMS = {'/arm1': (2.0, 1.0), '/arm2': (5.0, 2.0)}     # amplitude N*m, frequency Hz
# simulated time each arm runs, s: the sines are judged over its last second (a full period of
# the slower one), after half a second of start (each tracks within 6 % of its amplitude from
# the first period on here, against the 25 % the test allows); the recorder's bag then holds
# 1500 steps, over the 1000 it must
RUN_S = 1.5


def _start_arm(procs, ns, amplitude, freq, recorders: int = 0):
    """One arm in ``ns``, as the launch file starts it (``recorders``: a bag_recorder in ``ns``
    that step 0 waits for, started beside it)."""
    remap = ['--ros-args', '-r', f'__ns:={ns}', '-r', f'/clock:={ns}/clock']
    procs.start('torque_controller', *remap, key=f'controller{ns[1:]}',
                params={'use_sim_time': True})
    # as the launch file starts them: the reference begins once the controller, the recorder
    # and arm_sim subscribe, and arm_sim holds step 0 until it has (a stream begun late loses
    # its start) and the recorder takes every sample topic and /clock (it would miss the head)
    procs.start('torque_reference', *remap, key=f'reference{ns[1:]}',
                params={'use_sim_time': True, 'amplitude_nm': amplitude, 'frequency_hz': freq,
                        'wait_for_subscribers': 2 + recorders})
    procs.start('arm_sim', *remap, key=f'sim{ns[1:]}',
                params={'timing': 'lockstep', 'real_time_factor': 1.0,
                        'wait_for_subscribers': 1 + recorders, 'wait_for_recorders': recorders,
                        'wait_for_clock_subscribers': 2 + recorders,
                        'wait_for_setpoint_streams': 1})


def _bag_channels(bag: Path) -> set:
    """The topics of a bag's MCAP files, read by the mcap library."""
    topics = set()
    for f in sorted(bag.glob('*.mcap')):
        with f.open('rb') as fh:
            topics |= {c.topic for c in make_reader(fh).get_summary().channels.values()}
    return topics


def test_two_namespaced_arms_without_crosstalk(ros, tmp_path):
    procs, probe = ros
    js = {ns: probe.collect(JointState, f'{ns}/mr_arm/sensors', 20000, raw=True) for ns in ARMS}
    bag = tmp_path / 'arm1_bag'
    # every process at once (their start-up is the test's dearest part): /arm1's step 0 waits
    # for the recorder
    procs.start('bag_recorder', '--ros-args', '-r', '__ns:=/arm1', '-r', '/clock:=/arm1/clock',
                params={'output': str(bag), 'use_sim_time': True})
    for ns, (amp, f) in ARMS.items():
        _start_arm(procs, ns, amp, f, recorders=int(ns == '/arm1'))
    # RUN_S of each arm's simulated time, by the samples' stamps: a budget, not a rate (eight
    # processes and a busy loop per core ran them at ~35 steps per wall second)
    assert probe.spin_until(lambda: all(v and cdr.stamp_ns(v[-1]) >= RUN_S * 1e9
                                        for v in js.values()), 300.0), \
        {ns: len(v) for ns, v in js.items()}
    node = probe.node
    for ns in ARMS:
        # diagnostics: arm_sim, torque_controller, torque_reference, and /arm1's recorder
        for topic, n in (('joint_states', 1), ('mr_arm/sensors', 1), ('mr_arm/current_command', 1),
                         ('mr_arm/torque_setpoint', 1), ('clock', 1),
                         ('diagnostics', 4 if ns == '/arm1' else 3)):
            assert node.count_publishers(f'{ns}/{topic}') == n, (ns, topic)
    for topic in ('/joint_states', '/mr_arm/sensors', '/mr_arm/current_command', '/clock',
                  '/mr_arm/clutch/joint1_pos/current_command', '/mr_arm/torque_setpoint'):
        assert node.count_publishers(topic) == 0 and node.count_subscribers(topic) == 0, topic
    names = {(n, s) for n, s in node.get_node_names_and_namespaces()}
    for ns in ARMS:
        assert {('arm_sim', ns), ('torque_controller', ns), ('torque_reference', ns)} <= names
    for ns, (amp, f) in ARMS.items():
        rows = [joint_sample(m) for m in js[ns]]
        t = np.array([r[0] for r in rows])
        lc = np.array([r[4][0] for r in rows])
        judged = (t > RUN_S - 1.0) & (t <= RUN_S)
        assert judged.sum() > 900, (ns, judged.sum())
        t, lc = t[judged], lc[judged]
        # each arm's joint 1 follows its own sine (load cell against amp*sin(2*pi*f*t), the last
        # second: a period of /arm1's, two of /arm2's)
        want = amp * np.sin(2 * np.pi * f * (t - 0.0))
        assert np.max(np.abs(lc)) > 0.8 * amp and np.max(np.abs(lc)) < 1.3 * amp, (ns, lc.max())
        assert np.sqrt(np.mean((lc - want) ** 2)) < 0.25 * amp, ns
    # the recorder: /arm1's topics only, and the bag analyses as /arm1's arm
    assert procs.stop('bag_recorder', timeout_s=20.0) == 0
    topics = _bag_channels(bag)
    assert {'/arm1/mr_arm/sensors', '/arm1/joint_states', '/arm1/diagnostics'} <= topics, topics
    assert all(t.startswith('/arm1/') for t in topics), topics
    data = load_bag(bag)
    assert data.namespace == '/arm1', data.namespace
    assert len(data.fields['joint1_pos'].t_ns) > 1000, len(data.fields['joint1_pos'].t_ns)
