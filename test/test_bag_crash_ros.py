"""bag_recorder killed with SIGKILL mid-run: `mr_arm bag repair` makes the bag whole, rosbags
reads it, and it holds every message up to the lost chunk (gap-free per topic, ending at most one
chunk duration before the kill). SIGTERM closes the bag whole without repair.

DDS isolation: own ROS_DOMAIN_ID, localhost discovery; every process started is ended by pid.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from mr_actuator_ros.bag.reader import BagReader
from mr_actuator_ros.experiments.processes import executable
from bagutil import TS
from rosutil import isolated_env
from mr_actuator_ros.bag.repair import is_complete_mcap
from mr_actuator_ros.tools import bag as bag_tool

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / 'benchmarks' / 'bench_recorder.py'
CHUNK_S = 0.5


ros_env = isolated_env
pytestmark = pytest.mark.ros


@pytest.fixture
def procs():
    started: list[subprocess.Popen] = []
    yield started
    for p in started:
        if p.poll() is None:
            p.kill()
            p.wait(10)


def start(procs, bag: Path, env: dict, ticks: int, compression: str = 'none'):
    rec = subprocess.Popen(
        [str(executable('bag_recorder')), '--ros-args',
         '-p', f'output:={bag}', '-p', f'chunk_duration_s:={CHUNK_S}',
         '-p', f'compression:={compression}'],
        env=env, cwd=bag.parent, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    procs.append(rec)
    pub = subprocess.Popen([sys.executable, str(BENCH), '--publish', 'all', '--ticks',
                            str(ticks)], env=env, stdout=subprocess.PIPE, text=True)
    procs.append(pub)
    t_end = time.monotonic() + 30
    while time.monotonic() < t_end:        # the live metadata.yaml shows data is on disk
        meta = bag / 'metadata.yaml'
        if meta.exists() and yaml.safe_load(meta.read_text())[
                'rosbag2_bagfile_information']['message_count'] > 1000:
            break
        time.sleep(0.1)
    else:
        pytest.fail('recorder wrote nothing')
    return rec, pub


def _live_end_ns(bag: Path) -> int:
    """The last log time, ns, of the live metadata.yaml (rewritten at each chunk's close)."""
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return info['starting_time']['nanoseconds_since_epoch'] + info['duration']['nanoseconds']


def tick_index(topic: str, msg) -> int:
    if topic.endswith('/current_command'):
        return round((msg.data - 0.5) * 1000)
    if topic.endswith('/field'):
        return round((msg.magnetic_field.x - 0.1) * 1000)
    if topic == '/joint_states':
        return round(msg.position[0] * 1000)
    return -1


def test_sigkill_repair_keeps_everything_to_the_lost_chunk(tmp_path, procs, capsys):
    env = ros_env(7)
    bag = tmp_path / 'killed'
    rec, pub = start(procs, bag, env, ticks=20000, compression='zstd')
    time.sleep(2.3)
    # killed once its closed chunks reach to within a chunk of now (a loaded host's writer
    # backlog is the host's, not the recorder's loss)
    t_end = time.monotonic() + 30.0
    while time.monotonic() < t_end and _live_end_ns(bag) < time.time_ns() - (CHUNK_S + 0.1) * 1e9:
        time.sleep(0.02)
    kill_ns = time.time_ns()
    os.kill(rec.pid, signal.SIGKILL)
    rec.wait(10)
    assert bag_tool.main(['repair', str(bag)]) == 1       # just written: still recording?
    assert 'still being recorded' in capsys.readouterr().err
    pub.kill()
    pub.wait(10)
    mcap = bag / 'killed_0.mcap'
    assert not is_complete_mcap(mcap)
    live = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    live_end_ns = _live_end_ns(bag)

    assert bag_tool.main(['info', str(bag)]) == 0
    assert 'CUT FILES' in capsys.readouterr().out
    assert bag_tool.main(['repair', '--force', str(bag)]) == 0
    assert 'repaired' in capsys.readouterr().out
    assert is_complete_mcap(mcap)

    r = BagReader(bag)
    counts = {n: t.message_count for n, t in r.topics.items()}
    assert sum(counts.values()) >= live['message_count'] > 1000
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']} == counts
    assert info['custom_data']['recorder'] == 'mr_actuator_ros bag_recorder'
    ticks: dict[str, list[int]] = {}
    last_log = 0
    with AnyReader([bag], default_typestore=TS) as ar:
        assert {c.topic: c.msgcount for c in ar.connections} == counts
        for conn, t, raw in ar.messages():
            msg = ar.deserialize(raw, conn.msgtype)
            k = tick_index(conn.topic, msg)
            if k >= 0:
                ticks.setdefault(conn.topic, []).append(k)
            last_log = max(last_log, t)
    assert len(ticks) == 7
    for topic, ks in ticks.items():                 # gap-free up to the cut, per topic
        assert ks == list(range(ks[0], ks[0] + len(ks))), topic
    assert last_log >= live_end_ns                  # every closed chunk kept
    assert kill_ns - last_log < (CHUNK_S + 0.4) * 1e9   # at most ~one chunk lost


def test_sigterm_closes_bag_whole(tmp_path, procs):
    env = ros_env(11)
    bag = tmp_path / 'termed'
    rec, pub = start(procs, bag, env, ticks=20000)
    time.sleep(0.5)
    rec.send_signal(signal.SIGTERM)
    log, _ = rec.communicate(timeout=30)
    pub.kill()
    pub.wait(10)
    assert rec.returncode == 0, log
    assert is_complete_mcap(bag / 'termed_0.mcap')
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    with AnyReader([bag], default_typestore=TS) as ar:
        assert ar.message_count == info['message_count'] > 1000
    import json
    assert json.loads(info['custom_data']['recorder_received']) == {
        t['topic_metadata']['name']: t['message_count'] for t in info['topics_with_message_count']}
