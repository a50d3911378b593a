"""Pure bag layer: what BagWriter writes is a rosbag2 (Jazzy) MCAP bag that independent readers
(rosbags, mcap + mcap_ros2) open; our reader reads other writers' bags; repair recovers cut files.
No ROS processes here."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.records import Message
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader

from bagutil import TS

from mr_actuator_ros.bag import msgdefs
from mr_actuator_ros.bag.qos import default_qos, load_qos_list
from mr_actuator_ros.bag.reader import BagReader, bag_info
from mr_actuator_ros.bag.repair import is_complete_mcap, repair_bag, scan_mcap
from mr_actuator_ros.bag.writer import BagWriter

ROOT = Path(__file__).resolve().parents[1]
T0 = 1_700_000_000_000_000_000
TOPICS = {
    '/mr_arm/clutch/joint1_pos/field': 'sensor_msgs/msg/MagneticField',
    '/joint_states': 'sensor_msgs/msg/JointState',
    '/mr_arm/clutch/joint2/current_command': 'std_msgs/msg/Float64',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}


def make_msg(type_name: str, k: int):
    """A message of ``type_name`` carrying the index k (rosbags classes, serialized to CDR)."""
    T = TS.types
    stamp = T['builtin_interfaces/msg/Time'](sec=k // 1000, nanosec=(k % 1000) * 1_000_000)
    hdr = T['std_msgs/msg/Header'](stamp=stamp, frame_id='arm')
    if type_name == 'sensor_msgs/msg/MagneticField':
        return T[type_name](header=hdr, magnetic_field=T['geometry_msgs/msg/Vector3'](
            x=1e-3 * k, y=0.0, z=0.0), magnetic_field_covariance=np.zeros(9))
    if type_name == 'sensor_msgs/msg/JointState':
        return T[type_name](header=hdr, name=['joint1', 'joint2'],
                            position=np.array([1e-3 * k, 0.0]), velocity=np.zeros(2),
                            effort=np.array([0.1, 0.2]))
    if type_name == 'std_msgs/msg/Float64':
        return T[type_name](data=1e-3 * k)
    status = T['diagnostic_msgs/msg/DiagnosticStatus'](
        level=0, name='x', message=f'k={k}', hardware_id='',
        values=[T['diagnostic_msgs/msg/KeyValue'](key='k', value=str(k))])
    return T[type_name](header=hdr, status=[status])


def index_of(type_name: str, msg) -> int:
    if type_name == 'sensor_msgs/msg/MagneticField':
        return round(msg.magnetic_field.x * 1e3)
    if type_name == 'sensor_msgs/msg/JointState':
        return round(msg.position[0] * 1e3)
    if type_name == 'std_msgs/msg/Float64':
        return round(msg.data * 1e3)
    return int(msg.status[0].values[0].value)


def write_bag(path: Path, n: int = 400, **kw) -> dict[str, int]:
    with BagWriter(path, **kw) as w:
        for name, typ in TOPICS.items():
            w.add_topic(name, typ, offered_qos_profiles=[default_qos()])
        for k in range(n):
            for name, typ in TOPICS.items():
                if name == '/diagnostics' and k % 100:
                    continue
                data = bytes(TS.serialize_cdr(make_msg(typ, k), typ))
                w.write(name, T0 + k * 1_000_000, T0 + k * 1_000_000 - 7, data, sequence=k + 1)
        return dict(w.counts)


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_bag_opens_in_rosbags_and_mcap(tmp_path, compression):
    bag = tmp_path / 'run1'
    counts = write_bag(bag, compression=compression)
    assert counts['/joint_states'] == 400 and counts['/diagnostics'] == 4
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml', 'run1_0.mcap']

    # metadata.yaml: rosbag2 version 9 fields, matching the content
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert set(info) == {'version', 'storage_identifier', 'duration', 'starting_time',
                         'message_count', 'topics_with_message_count', 'compression_format',
                         'compression_mode', 'relative_file_paths', 'files', 'custom_data',
                         'ros_distro'}
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['message_count'] == sum(counts.values())
    assert info['starting_time']['nanoseconds_since_epoch'] == T0
    assert info['duration']['nanoseconds'] == 399 * 1_000_000
    assert info['relative_file_paths'] == ['run1_0.mcap']
    assert info['files'][0]['message_count'] == sum(counts.values())
    for t in info['topics_with_message_count']:
        md = t['topic_metadata']
        assert md['type'] == TOPICS[md['name']] and t['message_count'] == counts[md['name']]
        assert md['serialization_format'] == 'cdr'
        assert md['type_description_hash'] == TS.hash_rihs01(md['type'])   # REP-2011 hash
        assert md['offered_qos_profiles'][0]['reliability'] == 'reliable'

    # rosbags: both its rosbag2 reader and AnyReader, every message decodes
    with Rosbag2Reader(bag) as r:
        assert {c.topic: c.msgcount for c in r.connections} == counts
        assert {c.topic: c.msgtype for c in r.connections} == TOPICS
        assert r.message_count == sum(counts.values())
    seen = {n: [] for n in TOPICS}
    with AnyReader([bag], default_typestore=TS) as r:
        for conn, t, raw in r.messages():
            msg = r.deserialize(raw, conn.msgtype)
            seen[conn.topic].append(index_of(conn.msgtype, msg))
            assert t == T0 + seen[conn.topic][-1] * 1_000_000
    assert seen['/joint_states'] == list(range(400))
    assert seen['/diagnostics'] == [0, 100, 200, 300]

    # mcap + mcap_ros2: profile, schema encoding, channel metadata, every message decodes
    with open(bag / 'run1_0.mcap', 'rb') as f:
        rd = make_reader(f, decoder_factories=[DecoderFactory()])
        assert rd.get_header().profile == 'ros2'
        summ = rd.get_summary()
        for sch in summ.schemas.values():
            assert sch.encoding == 'ros2msg'
            assert sch.data.decode() == msgdefs.message_definition(sch.name)
        for ch in summ.channels.values():
            assert ch.message_encoding == 'cdr'
            assert ch.metadata['topic_type_hash'].startswith('RIHS01_')
            assert load_qos_list(ch.metadata['offered_qos_profiles'])[0]['depth'] == 10
        assert summ.statistics.message_count == sum(counts.values())
        n = 0
        for schema, _channel, m, dec in rd.iter_decoded_messages(log_time_order=True):
            assert index_of(schema.name, dec) == (m.log_time - T0) // 1_000_000
            assert m.publish_time == m.log_time - 7
            n += 1
        assert n == sum(counts.values())

    # our reader, both decoders
    r = BagReader(bag)
    assert {n: t.message_count for n, t in r.topics.items()} == counts
    msgs = list(r.messages(topics=['/mr_arm/clutch/joint2/current_command']))
    assert [round(r.decode(m).data * 1e3) for m in msgs] == list(range(400))
    assert [round(r.decode(m, 'rosbags').data * 1e3) for m in msgs] == list(range(400))
    assert bag_info(bag)['metadata_matches_files']


def test_definition_text_has_dependencies():
    text = msgdefs.message_definition('sensor_msgs/msg/JointState')
    sep = '\n' + '=' * 80 + '\n'
    parts = text.split(sep)
    assert [p.splitlines()[0] for p in parts[1:]] == ['MSG: builtin_interfaces/Time',
                                                      'MSG: std_msgs/Header'] or \
        [p.splitlines()[0] for p in parts[1:]] == ['MSG: std_msgs/Header',
                                                   'MSG: builtin_interfaces/Time']
    assert msgdefs.type_hash('sensor_msgs/JointState') == TS.hash_rihs01(
        'sensor_msgs/msg/JointState')
    with pytest.raises(msgdefs.MessageDefinitionError, match='no_such_pkg'):
        msgdefs.message_definition('no_such_pkg/msg/Nope')


def test_split_by_size_and_duration(tmp_path):
    counts = write_bag(tmp_path / 'bysize', n=3000, max_bag_size_bytes=100_000,
                       chunk_size_bytes=20_000)
    files = sorted((tmp_path / 'bysize').glob('*.mcap'))
    assert len(files) >= 3 and all(is_complete_mcap(f) for f in files)
    r = BagReader(tmp_path / 'bysize')
    assert len(r.files) == len(files)
    assert {n: t.message_count for n, t in r.topics.items()} == counts
    ks = [round(r.decode(m).data * 1e3)
          for m in r.messages(['/mr_arm/clutch/joint2/current_command'])]
    assert ks == list(range(3000))
    with AnyReader([tmp_path / 'bysize'], default_typestore=TS) as ar:
        assert sum(c.msgcount for c in ar.connections) == sum(counts.values())
        assert sum(1 for _ in ar.messages()) == sum(counts.values())

    write_bag(tmp_path / 'bydur', n=2500, max_bag_duration_s=1.0)
    info = yaml.safe_load((tmp_path / 'bydur' / 'metadata.yaml').read_text())
    files = info['rosbag2_bagfile_information']['files']
    assert [f['path'] for f in files] == ['bydur_0.mcap', 'bydur_1.mcap', 'bydur_2.mcap']
    assert all(f['duration']['nanoseconds'] < 1_000_000_000 for f in files)


def test_existing_path_refused(tmp_path):
    (tmp_path / 'exists').mkdir()
    with pytest.raises(FileExistsError, match='refusing to overwrite'):
        BagWriter(tmp_path / 'exists')
    (tmp_path / 'file').write_text('keep me')
    with pytest.raises(FileExistsError):
        BagWriter(tmp_path / 'file')
    assert (tmp_path / 'file').read_text() == 'keep me'
    with pytest.raises(ValueError, match='compression'):
        BagWriter(tmp_path / 'new', compression='lz5')


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_reader_reads_rosbags_bags(tmp_path, storage):
    from rosbags.rosbag2 import StoragePlugin, Writer
    bag = tmp_path / f'rb_{storage}'
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    typ = 'sensor_msgs/msg/JointState'
    with Writer(bag, version=9, storage_plugin=plugin) as w:
        conn = w.add_connection('/joint_states', typ, typestore=TS)
        for k in range(250):
            w.write(conn, T0 + k * 1000, bytes(TS.serialize_cdr(make_msg(typ, k), typ)))
    r = BagReader(bag)
    assert r.storage == storage
    assert r.topics['/joint_states'].message_count == 250
    msgs = list(r.messages())
    assert [index_of(typ, r.decode(m, 'rosbags')) for m in msgs] == list(range(250))
    assert [index_of(typ, r.decode(m, 'mcap_ros2')) for m in msgs] == list(range(250))
    assert msgs[3].log_time_ns == T0 + 3000


def test_truncated_file_repaired_at_every_cut(tmp_path):
    """Cutting a closed bag anywhere: repair keeps a gap-free prefix with every whole chunk."""
    bag = tmp_path / 'whole'
    write_bag(bag, n=600, chunk_size_bytes=8_000)
    data = (bag / 'whole_0.mcap').read_bytes()
    with open(bag / 'whole_0.mcap', 'rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    ends = [c.chunk_start_offset + c.chunk_length + c.message_index_length for c in chunks]
    rng = np.random.default_rng(0)
    cuts = sorted(set(rng.integers(200, len(data), 12).tolist()) | {ends[3], ends[3] + 5})
    for i, cut in enumerate(cuts):
        d = tmp_path / f'cut{i}'
        d.mkdir()
        (d / 'cut_0.mcap').write_bytes(data[:cut])
        # before repair our reader already reads up to the cut
        before = sum(1 for _ in BagReader(d).messages())
        rep = repair_bag(d, force=True)
        assert rep.files[0].action in ('repaired', 'empty')
        assert is_complete_mcap(d / 'cut_0.mcap')
        r = BagReader(d)
        ks = [round(r.decode(m).data * 1e3)
              for m in r.messages(['/mr_arm/clutch/joint2/current_command'])]
        assert ks == list(range(len(ks)))          # no holes
        assert r.message_count == before
        whole_end = max([e for e in ends if e <= cut], default=0)
        if whole_end:                              # every message of every whole chunk is kept
            prefix = tmp_path / f'prefix{i}.mcap'
            prefix.write_bytes(data[:whole_end])
            n_whole = sum(1 for rec in scan_mcap(prefix) if isinstance(rec, Message))
            assert r.message_count >= n_whole > 0
        with AnyReader([d], default_typestore=TS) as ar:
            assert sum(1 for c, t, raw in ar.messages() if ar.deserialize(raw, c.msgtype)) == \
                r.message_count


CRASH_WRITER = textwrap.dedent('''
    import sys, time
    sys.path.insert(0, {root!r})
    from mr_actuator_ros.bag.writer import BagWriter, ThreadedBagWriter
    from rosbags.typesys import Stores, get_typestore
    ts = get_typestore(Stores.ROS2_JAZZY)
    F = ts.types['std_msgs/msg/Float64']
    w = ThreadedBagWriter(BagWriter({bag!r}, chunk_duration_s=0.2, compression={comp!r}))
    w.add_topic('/x', 'std_msgs/msg/Float64')
    k = 0
    while True:
        t = time.time_ns()
        w.put('/x', t, t, bytes(ts.serialize_cdr(F(data=float(k)), F.__msgtype__)), k + 1)
        k += 1
        if k % 100 == 0:
            print(k, t, flush=True)      # how many it has put, the last one's log time
            time.sleep(0.01)
''')


@pytest.mark.parametrize('comp', ['none', 'zstd'])
def test_sigkill_writer_then_repair(tmp_path, comp):
    bag = tmp_path / 'killed'
    p = subprocess.Popen([sys.executable, '-c', CRASH_WRITER.format(root=str(ROOT),
                          bag=str(bag), comp=comp)], stdout=subprocess.PIPE, text=True)

    def closed_s() -> float:
        """Log time (s) the closed chunks span, from the live metadata.yaml (rewritten,
        atomically, at each chunk's close); -1 before the first."""
        meta = bag / 'metadata.yaml'
        if not meta.exists():
            return -1.0
        info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
        return info['duration']['nanoseconds'] / 1e9 if info['message_count'] else -1.0
    try:
        # killed once its closed chunks span 3 chunk durations (0.6 s): the repair must keep
        # several whole chunks; counted on the bag, as a loaded host can take seconds to start
        # the child. Reading its lines meanwhile keeps its pipe from filling
        deadline = time.monotonic() + 120.0
        lines = []
        while closed_s() < 3 * 0.2 and time.monotonic() < deadline:
            line = p.stdout.readline()
            assert line, 'the writer child ended before it was killed'
            lines.append(line)
        os.kill(p.pid, signal.SIGKILL)
        p.wait(10)
        lines += p.stdout.read().splitlines()         # what it reported up to the kill
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    # the child's last report: how many messages it had put, the last one's log time
    last = next(f for f in (ln.split() for ln in reversed(lines)) if len(f) == 2)
    assert not is_complete_mcap(bag / 'killed_0.mcap')
    live = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    with pytest.raises(RuntimeError, match="still being recorded"):
        repair_bag(bag)
    rep = repair_bag(bag, force=True)
    r = BagReader(bag)
    ks = [int(r.decode(m).data) for m in r.messages()]
    assert ks == list(range(len(ks)))                 # everything up to the cut, in order
    assert len(ks) >= live['message_count'] > 0       # at least what metadata.yaml promised
    last_log = max(m.log_time_ns for m in r.messages())
    # lost at most one chunk (0.2 s) + slack of what the child had put by its last report:
    # judged on the child's own stamps, not on when this process got to kill it
    assert int(last[1]) - last_log < 0.2e9 + 0.3e9
    assert int(last[0]) - len(ks) < 100 * 30          # and not more than ~0.3 s of messages
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == len(ks) == rep.message_count
    with AnyReader([bag], default_typestore=TS) as ar:
        assert [int(ar.deserialize(raw, c.msgtype).data) for c, t, raw in ar.messages()] == ks


def _mcap_records(bag: Path) -> tuple[list, dict]:
    """Every message of the bag's files as (topic, log, publish, sequence, data), in file order,
    and the summary's per-topic message counts (the mcap library's reader)."""
    rows, counts = [], {}
    for f in sorted(bag.glob('*.mcap')):
        with open(f, 'rb') as fh:
            reader = make_reader(fh)
            summary = reader.get_summary()
            for cid, n in summary.statistics.channel_message_counts.items():
                topic = summary.channels[cid].topic
                counts[topic] = counts.get(topic, 0) + n
            for _schema, ch, m in reader.iter_messages(log_time_order=False):
                rows.append((ch.topic, m.log_time, m.publish_time, m.sequence, bytes(m.data)))
    return rows, counts


@pytest.mark.parametrize('split', [False, True])
def test_batched_writes_equal_single_writes(tmp_path, split):
    """ThreadedBagWriter.put_many (the recorder's batches, several topics per batch) writes the
    bag that one write() per message writes, and counts the same sequence gaps."""
    from mr_actuator_ros.bag.writer import BagRecord, ThreadedBagWriter
    kw = {'chunk_duration_s': 0.05, 'max_bag_size_bytes': 20_000 if split else 0}
    single = write_bag(tmp_path / 'single', n=300, **kw)
    tw = ThreadedBagWriter(BagWriter(tmp_path / 'batched', **kw), wake_period_s=0.005)
    for name, typ in TOPICS.items():
        tw.add_topic(name, typ, offered_qos_profiles=[default_qos()])
    tw.seq_check = {'/joint_states'}
    batch = []
    for k in range(300):
        for name, typ in TOPICS.items():
            if name == '/diagnostics' and k % 100:
                continue
            data = bytes(TS.serialize_cdr(make_msg(typ, k), typ))
            t = T0 + k * 1_000_000
            seq = k + 1 + (5 if name == '/joint_states' and k >= 150 else 0)   # a gap of 5
            batch.append(BagRecord(name, t, t - 7, data, seq))
        if k % 7 == 6:
            assert tw.put_many(batch)
            batch = []
    tw.put_many(batch)
    tw.close(record_counts=False)
    assert tw.lost_upstream['/joint_states'] == 5 and sum(tw.lost_upstream.values()) == 5
    assert tw.received == single and dict(tw.writer.counts) == single
    rows_a, counts_a = _mcap_records(tmp_path / 'single')
    rows_b, counts_b = _mcap_records(tmp_path / 'batched')
    assert counts_a == counts_b == single
    strip = [(r[0], r[1], r[2], r[4]) for r in rows_a]       # sequences differ by the gap only
    assert strip == [(r[0], r[1], r[2], r[4]) for r in rows_b]
    n_files = [len(list((tmp_path / b).glob('*.mcap'))) for b in ('single', 'batched')]
    assert n_files[0] == n_files[1] and (n_files[0] > 1) == split
    meta = yaml.safe_load((tmp_path / 'batched' / 'metadata.yaml').read_text())
    assert meta['rosbag2_bagfile_information']['message_count'] == sum(single.values())
    with AnyReader([tmp_path / 'batched'], default_typestore=TS) as ar:
        got = [(c.topic, index_of(c.msgtype, ar.deserialize(raw, c.msgtype)))
               for c, t, raw in ar.messages()]
    assert sorted(got) == sorted((n, k) for n in TOPICS for k in range(300)
                                 if n != '/diagnostics' or k % 100 == 0)


def test_close_times_out_without_closing_under_a_busy_writer(tmp_path):
    """close(timeout) while the writer thread is still writing: TimeoutError, and the bag is
    not closed under it; once the thread is free, close() closes it whole."""
    import threading

    from mr_actuator_ros.bag.writer import ThreadedBagWriter
    w = BagWriter(tmp_path / 'busy')
    gate = threading.Event()
    write_many = w.write_many

    def slow(items):
        gate.wait(10.0)                      # the disk stalls until the test lets it go
        write_many(items)
    w.write_many = slow
    tw = ThreadedBagWriter(w, wake_period_s=0.001)
    tw.add_topic('/x', 'std_msgs/msg/Float64')
    data = bytes(TS.serialize_cdr(make_msg('std_msgs/msg/Float64', 1), 'std_msgs/msg/Float64'))
    assert tw.put('/x', T0, T0, data)
    deadline = time.monotonic() + 10.0
    while tw.queue_depth and time.monotonic() < deadline:    # the thread has taken it
        time.sleep(0.001)
    with pytest.raises(TimeoutError, match='still writing'):
        tw.close(timeout=0.05)
    assert not w.closed
    gate.set()
    tw.close()
    assert w.closed and w.counts['/x'] == 1
    assert is_complete_mcap(next((tmp_path / 'busy').glob('*.mcap')))
