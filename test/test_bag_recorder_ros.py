"""bag_recorder as a ROS process: records 11 topics at 1 kHz (the per-clutch set the nodes
published before issue 20: more than the combined messages) from two publisher processes (one
started later: new topics are picked up), stops cleanly on SIGINT, and its bag holds exactly what
it received and what was published; every message decodes in rosbags and mcap_ros2. An output
path that exists is refused.

The publishers are the tests' own (test/topic_publisher.py). DDS isolation: own ROS_DOMAIN_ID,
localhost discovery; every process is started by a ProcessSet (rosutil's ``ros`` fixture) and
ended by its pid.
"""
from __future__ import annotations

import json
import signal

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from mr_actuator_ros.bag.reader import BagReader
from mr_actuator_ros.experiments.processes import wait_until
from bagutil import TS
from rosutil import latest_status, recorder_received
from topic_publisher import is_warmup, read_counts

pytestmark = pytest.mark.ros
# generous bounds on waits for conditions (a loaded host is slow to start and match processes);
# none of them is a figure a check judges
START_S, RUN_S = 120.0, 120.0


def log_of(procs, key: str) -> str:
    return (procs.log_dir / f'{key}.log').read_text(errors='replace')


def start_recorder(procs, bag, key: str = 'bag_recorder', **params):
    return procs.start('bag_recorder', key=key,
                       params={'output': str(bag), 'chunk_duration_s': 0.5, **params})


def start_publisher(procs, role: str, *args: str, ticks: int = 0):
    """test/topic_publisher.py as ``role`` (key: the role); ``ticks`` 0: until stopped."""
    return procs.start('topic_publisher', role, '--ticks', str(ticks), *args, key=role,
                       python_module='topic_publisher')


def said(procs, key: str, word: str) -> bool:
    """The publisher has printed ``word`` (``matched``: every topic's reader acknowledged its
    warm-up; ``publishing``: its ticks have begun); it must not have ended before."""
    assert procs.alive(key) or word in log_of(procs, key), log_of(procs, key)
    return word in log_of(procs, key)


def published(procs, key: str) -> dict:
    """A finished publisher's report: ticks per topic, warm-ups per topic, all acknowledged."""
    counts = read_counts(procs.log_dir / f'{key}.log')
    assert counts is not None, log_of(procs, key)
    return counts


def recorder_status(probe, bag):
    return latest_status(probe.msgs['/diagnostics'], f'bag_recorder: {bag}')


def test_record_sigint_counts_and_decoding(tmp_path, ros):
    procs, probe = ros
    probe.collect(DiagnosticArray, '/diagnostics')
    bag = tmp_path / 'rec'
    start_recorder(procs, bag)
    # sim ticks from when ctrl's publishers exist until it is stopped after ctrl's last tick:
    # the recorder takes the 11 topics at once, however long ctrl's process takes to start
    start_publisher(procs, 'sim', '--after', '/mr_arm/clutch/joint2/current_command')
    assert wait_until(lambda: said(procs, 'sim', 'matched'), START_S), log_of(procs, 'sim')
    # ctrl appears once the recorder records sim's topics: its topics are new ones, picked up.
    # 2000 ticks (2 s), twice the publishers' 1000-sample (1 s) histories: shorter, the
    # writers could resend a whole run the recorder fell behind in receiving, and the run would
    # not show it keeping up with the stream
    ctrl = start_publisher(procs, 'ctrl', ticks=2000)
    assert ctrl.wait(START_S + RUN_S) == 0, log_of(procs, 'ctrl')
    assert procs.stop('sim', signal.SIGINT, timeout_s=RUN_S) == 0, log_of(procs, 'sim')
    pubs = [published(procs, k) for k in ('sim', 'ctrl')]
    assert all(p['acked'] for p in pubs), 'every tick acknowledged by the recorder'
    ticks = {n: c for p in pubs for n, c in p['ticks'].items()}
    warmups = {n: c for p in pubs for n, c in p['warmups'].items()}

    # its own /diagnostics (1 Hz): the recorder has received two before it is stopped
    assert probe.spin_until(
        lambda: recorder_received(probe.msgs['/diagnostics'], '/diagnostics') >= 2, RUN_S)
    rc = procs.stop('bag_recorder', signal.SIGINT, timeout_s=RUN_S)
    log = log_of(procs, 'bag_recorder')
    assert rc == 0, log
    assert 'bag closed' in log

    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    received = json.loads(info['custom_data']['recorder_received'])
    dropped = json.loads(info['custom_data']['recorder_dropped'])
    in_meta = {t['topic_metadata']['name']: t['message_count']
               for t in info['topics_with_message_count']}
    r = BagReader(bag)
    in_bag = {n: t.message_count for n, t in r.topics.items()}
    assert in_bag == in_meta == received                   # recorder-reported == bag
    assert sum(dropped.values()) == 0
    assert set(in_bag) == set(ticks) | {'/diagnostics'}     # its own /diagnostics too
    assert in_bag['/diagnostics'] >= 2
    for t in info['topics_with_message_count']:
        md = t['topic_metadata']
        assert md['offered_qos_profiles'][0]['reliability'] == 'reliable'
        assert md['type_description_hash'] == TS.hash_rihs01(md['type'])

    # rosbags: every topic, type, count; every message decodes
    n = 0
    ticks_in_bag = dict.fromkeys(in_bag, 0)
    with AnyReader([bag], default_typestore=TS) as ar:
        assert {c.topic: c.msgcount for c in ar.connections} == in_bag
        for conn, _t, raw in ar.messages():
            msg = ar.deserialize(raw, conn.msgtype)
            ticks_in_bag[conn.topic] += not is_warmup(msg)
            n += 1
    assert n == sum(in_bag.values())
    for name, k in ticks.items():                          # nothing published was lost
        assert ticks_in_bag[name] == k, name
        # and nothing else is there: the warm-up (sent before the match was sure) or not
        assert ticks_in_bag[name] <= in_bag[name] <= ticks_in_bag[name] + warmups[name], name
    lat = []
    for m in r.messages(topics=['/joint_states']):
        assert 0 <= m.log_time_ns - m.publish_time_ns < 1e9   # source timestamp before receipt
        lat.append(m.log_time_ns - m.publish_time_ns)
        assert m.sequence > 0
    assert max(lat) > 0
    # mcap_ros2's decoder on the same file(s)
    n = 0
    for f in r.files:
        with open(f, 'rb') as fh:
            for _ in make_reader(fh, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
                n += 1
    assert n == sum(in_bag.values())
    # the state stamps inside the messages are the publisher's (JointState header): each
    # sample's own step time, strictly increasing, never after its publish time (1 ms of clock
    # granularity); how soon after is latency, a benchmark's figure (bench_recorder.py)
    d, stamps = [], []
    for m in r.messages(topics=['/joint_states']):
        js = r.decode(m)
        stamps.append(js.header.stamp.sec * 10**9 + js.header.stamp.nanosec)
        d.append(m.publish_time_ns - stamps[-1])
    assert min(d) >= -1e6, min(d)
    assert all(b > a for a, b in zip(stamps, stamps[1:])), 'one stamp per sample, in order'

    # an existing output path is refused and left as it is
    before = sorted((p.name, p.stat().st_size) for p in bag.iterdir())
    again = start_recorder(procs, bag, key='again')
    assert again.wait(START_S) == 2, log_of(procs, 'again')
    assert 'refusing to overwrite' in log_of(procs, 'again')
    assert sorted((p.name, p.stat().st_size) for p in bag.iterdir()) == before


def test_cannot_keep_up_is_reported(tmp_path, ros):
    """A recorder made too slow (DDS history of 2, taking every 50 ms) loses messages before it
    can take them: it says so in warnings, in /diagnostics and in the bag's custom_data."""
    procs, probe = ros
    probe.collect(DiagnosticArray, '/diagnostics')
    bag = tmp_path / 'slow'
    start_recorder(procs, bag, qos_depth=2, poll_period_s=0.05,
                   topics=['/mr_arm/clutch', '/diagnostics'])
    # ctrl publishes until the recorder has said it lost messages, in its log and in a WARN on
    # /diagnostics (the status it records): as long as the property needs, on any host
    start_publisher(procs, 'ctrl')
    assert wait_until(lambda: said(procs, 'ctrl', 'publishing'), START_S), log_of(procs, 'ctrl')

    def warned() -> bool:
        log = log_of(procs, 'bag_recorder')
        return ('cannot keep up' in log and 'lost before the recorder took them' in log
                and any(s.level == DiagnosticStatus.WARN and s.name == f'bag_recorder: {bag}'
                        for arr in probe.msgs['/diagnostics'] for s in arr.status))
    assert probe.spin_until(warned, RUN_S), log_of(procs, 'bag_recorder')
    assert procs.stop('ctrl', signal.SIGINT, timeout_s=RUN_S) == 0, log_of(procs, 'ctrl')
    pub = published(procs, 'ctrl')
    rc = procs.stop('bag_recorder', signal.SIGINT, timeout_s=RUN_S)
    log = log_of(procs, 'bag_recorder')
    assert rc == 0, log
    assert 'cannot keep up' in log and 'lost before the recorder took them' in log
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    lost = json.loads(info['custom_data']['recorder_lost_upstream'])
    received = json.loads(info['custom_data']['recorder_received'])
    r = BagReader(bag)
    in_bag = {n: t.message_count for n, t in r.topics.items()}
    assert in_bag == received                     # what it received, it wrote
    assert sum(lost.values()) > 0
    for name, n in pub['ticks'].items():          # every message published: ticks and warm-up
        assert in_bag[name] + lost[name] <= n + pub['warmups'][name]
    levels = [st.level for m in r.messages(['/diagnostics'])
              for st in r.decode(m, 'rosbags').status]
    assert 1 in levels                            # DiagnosticStatus.WARN recorded
