"""bag_recorder as a ROS process: records 11 topics at 1 kHz (the per-clutch set the nodes
published before issue 20: more than the combined messages) from two publisher processes (one
started later: new topics are picked up), stops cleanly on SIGINT, and its bag holds exactly what
it received and what was published; every message decodes in rosbags and mcap_ros2. An output
path that exists is refused.

DDS isolation: own ROS_DOMAIN_ID, localhost discovery; every process started is ended by pid.
"""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from mr_actuator_ros.bag.reader import BagReader
from mr_actuator_ros.experiments.processes import executable
from bagutil import TS
from rosutil import isolated_env

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / 'benchmarks' / 'bench_recorder.py'


ros_env = isolated_env
pytestmark = pytest.mark.ros


class Procs:
    """Processes started by a test; all ended by their pid at the end."""

    def __init__(self) -> None:
        self.procs: list[subprocess.Popen] = []

    def start(self, args: list[str], env: dict, **kw) -> subprocess.Popen:
        p = subprocess.Popen(args, env=env, text=True, **kw)
        self.procs.append(p)
        return p

    def end_all(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait(10)


@pytest.fixture
def procs():
    pr = Procs()
    yield pr
    pr.end_all()


def recorder_cmd(bag: Path, *params: str) -> list[str]:
    cmd = [str(executable('bag_recorder')), '--ros-args',
           '-p', f'output:={bag}', '-p', 'chunk_duration_s:=0.5']
    for p in params:
        cmd += ['-p', p]
    return cmd


def publisher_cmd(role: str, ticks: int) -> list[str]:
    # 3 s for the recorder to match each writer it was seen by (a loaded host is slow to)
    return [sys.executable, str(BENCH), '--publish', role, '--ticks', str(ticks), '--settle', '3']


def test_record_sigint_counts_and_decoding(tmp_path, procs):
    env = ros_env(0)
    bag = tmp_path / 'rec'
    rec = procs.start(recorder_cmd(bag), env, cwd=tmp_path, stdout=subprocess.PIPE,
                      stderr=subprocess.STDOUT)
    sim = procs.start(publisher_cmd('sim', 3000), env, stdout=subprocess.PIPE)
    time.sleep(1.5)
    ctrl = procs.start(publisher_cmd('ctrl', 2000), env, stdout=subprocess.PIPE)  # appears later
    published = {}
    for p in (sim, ctrl):
        out, _ = p.communicate(timeout=90)
        assert p.returncode == 0
        published.update(json.loads(out.strip().splitlines()[-1])['counts'])
    rec.send_signal(signal.SIGINT)
    log, _ = rec.communicate(timeout=30)
    assert rec.returncode == 0, log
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
    for name, n in published.items():                      # nothing published was lost
        assert in_bag[name] == n, name
    assert set(in_bag) == set(published) | {'/diagnostics'}   # its own /diagnostics too
    assert in_bag['/diagnostics'] >= 2
    for t in info['topics_with_message_count']:
        md = t['topic_metadata']
        assert md['offered_qos_profiles'][0]['reliability'] == 'reliable'
        assert md['type_description_hash'] == TS.hash_rihs01(md['type'])

    # rosbags: every topic, type, count; every message decodes; publish time = source stamp
    n = 0
    with AnyReader([bag], default_typestore=TS) as ar:
        assert {c.topic: c.msgcount for c in ar.connections} == in_bag
        for conn, _t, raw in ar.messages():
            ar.deserialize(raw, conn.msgtype)
            n += 1
    assert n == sum(in_bag.values())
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
    again = procs.start(recorder_cmd(bag), env, cwd=tmp_path, stdout=subprocess.PIPE,
                        stderr=subprocess.STDOUT)
    out, _ = again.communicate(timeout=30)
    assert again.returncode == 2 and 'refusing to overwrite' in out
    assert sorted((p.name, p.stat().st_size) for p in bag.iterdir()) == before


def test_cannot_keep_up_is_reported(tmp_path, procs):
    """A recorder made too slow (DDS history of 2, taking every 50 ms) loses messages before it
    can take them: it says so in warnings, in /diagnostics and in the bag's custom_data."""
    env = ros_env(5)
    bag = tmp_path / 'slow'
    rec = procs.start(recorder_cmd(bag, 'qos_depth:=2', 'poll_period_s:=0.05',
                                   "topics:=['/mr_arm/clutch', '/diagnostics']"),
                      env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    pub = procs.start(publisher_cmd('ctrl', 2500), env, stdout=subprocess.PIPE)
    out, _ = pub.communicate(timeout=90)
    published = json.loads(out.strip().splitlines()[-1])['counts']
    rec.send_signal(signal.SIGINT)
    log, _ = rec.communicate(timeout=30)
    assert rec.returncode == 0, log
    assert 'cannot keep up' in log and 'lost before the recorder took them' in log
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    lost = json.loads(info['custom_data']['recorder_lost_upstream'])
    received = json.loads(info['custom_data']['recorder_received'])
    r = BagReader(bag)
    in_bag = {n: t.message_count for n, t in r.topics.items()}
    assert in_bag == received                     # what it received, it wrote
    assert sum(lost.values()) > 0
    for name, n in published.items():
        assert in_bag[name] + lost[name] <= n
    levels = [st.level for m in r.messages(['/diagnostics'])
              for st in r.decode(m, 'rosbags').status]
    assert 1 in levels                            # DiagnosticStatus.WARN recorded
