"""rosbag2 (Jazzy) bag writer: a directory with ``metadata.yaml`` beside ``<name>_<i>.mcap``.

Pure Python (no rclpy), on ``mcap.writer.Writer``. The MCAP content mirrors
``rosbag2_storage_mcap/src/mcap_storage.cpp``: profile ``ros2``; one schema per message type,
encoding ``ros2msg``, the full definition with dependencies (:mod:`.msgdefs`); one channel per
topic, message encoding ``cdr``, metadata ``offered_qos_profiles`` (YAML) and
``topic_type_hash`` (RIHS01); log time = receive time, publish time = the publisher's source
timestamp; a ``rosbag2`` metadata record with the serialized metadata at close. metadata.yaml is
version 9 (``rosbag2_storage/yaml.hpp``); splitting by size or duration as
``rosbag2_cpp/writers/sequential_writer.cpp``.

Crash safety: a chunk is closed when it holds ``chunk_size_bytes`` or has been open
``chunk_duration_s`` (also checked by :meth:`BagWriter.poll`); ``Writer.flush`` then writes it
whole with its message indexes, the file is fsync'ed (``fsync=True``) and metadata.yaml is
replaced atomically, so a killed recorder leaves every closed chunk readable and
:func:`.repair.repair_bag` restores the summary. No existing path is ever overwritten.

:class:`ThreadedBagWriter` puts a writer thread behind a queue so a ROS callback only enqueues.
"""
from __future__ import annotations

import json
import os
import queue
import re
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import yaml
from mcap.writer import CompressionType, Writer

from . import msgdefs
from .qos import dump_qos_list

PROFILE = 'ros2'
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'
METADATA_VERSION = 9
DEFAULT_CHUNK_SIZE_BYTES = 768 * 1024   # mcap C++ DefaultChunkSize, used by rosbag2_storage_mcap
DEFAULT_CHUNK_DURATION_S = 1.0          # chosen here: at most 1 s of data lost on a power cut
LIBRARY = 'mr_actuator_ros.bag.writer'
COMPRESSIONS = {'none': CompressionType.NONE, 'zstd': CompressionType.ZSTD}
_NO_AUTO_CHUNK = 1 << 62                # chunks are closed here, never inside Writer
_MESSAGE_RECORD = 9 + 22                # opcode, length, channel, sequence, log, publish


class BagRecord(NamedTuple):
    """One message to write, in the order every writer call takes it (as the reader's
    BagMessage without the type): CDR bytes, times in ns since the Unix epoch."""
    topic: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    sequence: int = 0


@dataclass
class TopicSpec:
    """A topic of the bag (one MCAP channel)."""
    id: int
    name: str
    type: str
    serialization_format: str = MESSAGE_ENCODING
    offered_qos_profiles: list = field(default_factory=list)
    type_hash: str = ''
    definition: str = ''
    definition_encoding: str = SCHEMA_ENCODING


@dataclass
class FileStats:
    """What one MCAP file holds (for metadata.yaml ``files``)."""
    path: str
    message_count: int = 0
    start_ns: int | None = None
    end_ns: int | None = None

    def add(self, log_time_ns: int, n: int = 1) -> None:
        self.message_count += n
        if self.start_ns is None or log_time_ns < self.start_ns:
            self.start_ns = log_time_ns
        if self.end_ns is None or log_time_ns > self.end_ns:
            self.end_ns = log_time_ns


class McapFileWriter:
    """One MCAP file on ``mcap.writer.Writer`` whose chunks the caller closes
    (:meth:`close_chunk`: written whole, then fsync'ed); used by :class:`BagWriter` and repair."""

    def __init__(self, path: str | os.PathLike, *, compression: str = 'none',
                 fsync: bool = True, library: str = LIBRARY):
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression: {compression!r} is not one of {tuple(COMPRESSIONS)}')
        self.path = Path(path)
        self._f = open(self.path, 'xb')          # 'x': never overwrite an existing file
        self._fsync = fsync
        self._w = Writer(self._f, chunk_size=_NO_AUTO_CHUNK,
                         compression=COMPRESSIONS[compression])
        self._w.start(profile=PROFILE, library=library)
        self._schemas: dict[tuple[str, str, bytes], int] = {}
        self.chunk_bytes = 0                      # uncompressed message bytes in the open chunk
        self.chunk_messages = 0
        self._chunk_opened = 0.0
        self.closed = False

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """The file's schema id for this definition (registered on first use)."""
        key = (name, encoding, data)
        sid = self._schemas.get(key)
        if sid is None:
            sid = self._schemas[key] = self._w.register_schema(name, encoding, data)
        return sid

    def add_channel(self, topic: str, schema_id: int, message_encoding: str,
                    metadata: dict[str, str]) -> int:
        return self._w.register_channel(topic, message_encoding, schema_id, dict(metadata))

    def add_message(self, channel_id: int, log_time_ns: int, publish_time_ns: int,
                    data: bytes, sequence: int = 0) -> None:
        """Append one message to the open chunk."""
        if not self.chunk_messages:
            self._chunk_opened = time.monotonic()
        self._w.add_message(channel_id, log_time_ns, data, publish_time_ns,
                            sequence & 0xFFFFFFFF)
        self.chunk_bytes += _MESSAGE_RECORD + len(data)
        self.chunk_messages += 1

    def add_messages(self, items: list[BagRecord], channel_ids: dict[str, int]) -> None:
        """:meth:`add_message` for each record, ``channel_ids[topic]`` its channel."""
        if not items:
            return
        if not self.chunk_messages:
            self._chunk_opened = time.monotonic()
        add = self._w.add_message
        size = 0
        for topic, t, pub, data, seq in items:
            add(channel_ids[topic], t, data, pub, seq & 0xFFFFFFFF)
            size += len(data)
        self.chunk_bytes += size + _MESSAGE_RECORD * len(items)
        self.chunk_messages += len(items)

    @property
    def chunk_age_s(self) -> float:
        return time.monotonic() - self._chunk_opened if self.chunk_messages else 0.0

    @property
    def size_bytes(self) -> int:
        """Bytes in the file so far, counting the open chunk uncompressed."""
        return self._f.tell() + self.chunk_bytes

    def close_chunk(self) -> None:
        """Write the open chunk (if it has messages) with its message indexes; fsync."""
        self._w.flush()
        if self._fsync:
            os.fsync(self._f.fileno())
        self.chunk_bytes = self.chunk_messages = 0

    def close(self, metadata: dict[str, dict[str, str]] | None = None) -> None:
        """Close the chunk, add the ``metadata`` records, write the summary and footer."""
        if self.closed:
            return
        self._w.flush()
        for name, data in (metadata or {}).items():
            self._w.add_metadata(name, dict(data))
        self._w.finish()
        self._f.flush()
        if self._fsync:
            os.fsync(self._f.fileno())
        self._f.close()
        self.closed = True

    def abandon(self) -> None:
        """Close the OS file without a summary (what a crash leaves)."""
        self._f.close()
        self.closed = True


def bag_file_name(bag_dir: Path, index: int) -> str:
    """rosbag2's split file name: ``<dir basename>_<index>.mcap``."""
    return f'{bag_dir.name}_{index}.mcap'


_TOPIC_RE = re.compile(r'^/[A-Za-z0-9_~{}/]*$')


class BagWriter:
    """Writes a rosbag2 MCAP bag directory.

    ``path`` must not exist (FileExistsError otherwise: nothing is overwritten).
    ``compression``: 'none' or 'zstd' (MCAP chunk compression, as rosbag2's storage config
    ``compression: Zstd``; metadata.yaml then keeps ``compression_format: ''`` as rosbag2 does).
    ``max_bag_size_bytes`` / ``max_bag_duration_s``: split into a new ``<name>_<i>.mcap`` when
    the current file reaches that size (bytes, > 0) or spans that much log time (s, > 0);
    0 = no split. ``chunk_duration_s`` (s, > 0) and ``chunk_size_bytes`` (> 0) bound a chunk.
    """

    def __init__(self, path: str | os.PathLike, *, compression: str = 'none',
                 chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
                 chunk_duration_s: float = DEFAULT_CHUNK_DURATION_S,
                 max_bag_size_bytes: int = 0, max_bag_duration_s: float = 0.0,
                 fsync: bool = True, custom_data: dict[str, str] | None = None,
                 ros_distro: str = 'jazzy', live_metadata: bool = True):
        if compression not in COMPRESSIONS:
            raise ValueError(f'compression: {compression!r} is not one of {tuple(COMPRESSIONS)}')
        for key, val in (('chunk_size_bytes', chunk_size_bytes),
                         ('chunk_duration_s', chunk_duration_s)):
            if not (val > 0):
                raise ValueError(f'{key}: must be > 0, got {val!r}')
        for key, val in (('max_bag_size_bytes', max_bag_size_bytes),
                         ('max_bag_duration_s', max_bag_duration_s)):
            if not (val >= 0):
                raise ValueError(f'{key}: must be >= 0 (0 = no split), got {val!r}')
        self.path = Path(path)
        if os.path.lexists(self.path):
            raise FileExistsError(f'bag output {self.path}: exists; refusing to overwrite it')
        self.path.mkdir(parents=True, exist_ok=False)
        self.compression = compression
        self.chunk_size_bytes = int(chunk_size_bytes)
        self.chunk_duration_s = float(chunk_duration_s)
        self.max_bag_size_bytes = int(max_bag_size_bytes)
        self.max_bag_duration_ns = int(max_bag_duration_s * 1e9)
        self.fsync = fsync
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self.ros_distro = ros_distro
        self.live_metadata = live_metadata
        self.topics: dict[int, TopicSpec] = {}
        self._by_name: dict[str, TopicSpec] = {}
        self._ids: dict[str, int] = {}             # topic name -> id, for write_many
        self.files: list[FileStats] = []
        self.counts: dict[str, int] = {}        # topic name -> messages written
        self._file: McapFileWriter | None = None
        self._stats: FileStats | None = None
        self.closed = False
        self._open_file()

    # -- topics ----------------------------------------------------------------------------
    def add_topic(self, name: str, type_name: str, *, offered_qos_profiles: list | None = None,
                  type_hash: str | None = None, definition: str | None = None,
                  serialization_format: str = MESSAGE_ENCODING) -> int:
        """Register a topic; returns its id (the MCAP channel id). Idempotent per name+type.

        ``definition``/``type_hash`` default to those found by :mod:`.msgdefs`."""
        if not _TOPIC_RE.match(name):
            raise ValueError(f'topic {name!r}: not a fully qualified ROS topic name')
        type_name = msgdefs.normalize_type(type_name)
        old = self._by_name.get(name)
        if old is not None:
            if old.type != type_name:
                raise ValueError(f'topic {name}: already recorded as {old.type}, not {type_name}')
            return old.id
        if definition is None:
            definition = msgdefs.message_definition(type_name)
        if type_hash is None:
            type_hash = msgdefs.type_hash_or_empty(type_name)
        spec = TopicSpec(id=len(self.topics) + 1, name=name, type=type_name,
                         serialization_format=serialization_format,
                         offered_qos_profiles=list(offered_qos_profiles or []),
                         type_hash=type_hash, definition=definition)
        self.topics[spec.id] = spec
        self._by_name[name] = spec
        self.counts[name] = 0
        self._register(spec, self._file)
        return spec.id

    def _register(self, spec: TopicSpec, f: McapFileWriter) -> None:
        sid = f.add_schema(spec.type, spec.definition_encoding, spec.definition.encode())
        cid = f.add_channel(spec.name, sid, spec.serialization_format,
                            {'offered_qos_profiles': dump_qos_list(spec.offered_qos_profiles),
                             'topic_type_hash': spec.type_hash})
        assert cid == spec.id, (cid, spec.id)     # every file registers the topics in id order

    # -- files -----------------------------------------------------------------------------
    def _open_file(self) -> None:
        index = len(self.files)
        name = bag_file_name(self.path, index)
        self._file = McapFileWriter(self.path / name, compression=self.compression,
                                    fsync=self.fsync)
        self._stats = FileStats(path=name)
        self.files.append(self._stats)
        for spec in self.topics.values():
            self._register(spec, self._file)

    def _close_file(self) -> None:
        assert self._file is not None
        self._file.close(metadata={'rosbag2': {
            'serialized_metadata': yaml.safe_dump(self.metadata()['rosbag2_bagfile_information'],
                                                  sort_keys=False)}})

    def split(self) -> None:
        """Close the current file and continue in ``<name>_<i+1>.mcap``."""
        self._close_file()
        self._open_file()
        self.write_metadata()

    # -- messages --------------------------------------------------------------------------
    def write(self, topic: str | int, log_time_ns: int, publish_time_ns: int | None,
              data: bytes, sequence: int = 0) -> None:
        """Write one serialized (CDR) message, the fields in :class:`BagRecord`'s order.
        ``topic``: name or id from :meth:`add_topic`; ``publish_time_ns`` None: the log time."""
        spec = self.topics.get(topic) if isinstance(topic, int) else self._by_name.get(topic)
        if spec is None:
            raise KeyError(f'topic {topic!r}: not added (call add_topic first)')
        f = self._file
        st = self._stats
        if (self.max_bag_size_bytes and f.size_bytes >= self.max_bag_size_bytes
                and st.message_count) or (
                self.max_bag_duration_ns and st.message_count
                and log_time_ns - st.start_ns >= self.max_bag_duration_ns):
            self.split()
            f, st = self._file, self._stats
        f.add_message(spec.id, log_time_ns,
                      log_time_ns if publish_time_ns is None else publish_time_ns, data, sequence)
        st.add(log_time_ns)
        self.counts[spec.name] += 1
        if f.chunk_bytes >= self.chunk_size_bytes or f.chunk_age_s >= self.chunk_duration_s:
            self._chunk_done()

    def write_many(self, items: list[BagRecord]) -> None:
        """Write records (:class:`BagRecord`, or tuples in its order): the bag :meth:`write`
        gives for each, in one loop (the chunk is closed after the batch,
        so a chunk may pass ``chunk_size_bytes`` by one batch)."""
        if self.max_bag_size_bytes or self.max_bag_duration_ns:
            for it in items:                            # a split may fall inside the batch
                self.write(*it)
            return
        if not items:
            return
        ids = self._ids
        for name in {it[0] for it in items}:
            if name not in ids:
                spec = self._by_name.get(name)
                if spec is None:
                    raise KeyError(f'topic {name!r}: not added (call add_topic first)')
                ids[name] = spec.id
        f, st = self._file, self._stats
        times = [it[1] for it in items]
        lo, hi = min(times), max(times)
        f.add_messages(items, ids)
        st.add(lo, len(items))
        st.add(hi, 0)
        counts = self.counts
        for it in items:
            counts[it[0]] += 1
        if f.chunk_bytes >= self.chunk_size_bytes or f.chunk_age_s >= self.chunk_duration_s:
            self._chunk_done()

    def _chunk_done(self) -> None:
        self._file.close_chunk()
        if self.live_metadata:
            self.write_metadata()

    def poll(self) -> bool:
        """Close the open chunk if it is older than ``chunk_duration_s``; True if it did."""
        if self._file is not None and self._file.chunk_messages and \
                self._file.chunk_age_s >= self.chunk_duration_s:
            self._chunk_done()
            return True
        return False

    def flush(self) -> None:
        """Close the open chunk now and rewrite metadata.yaml."""
        self._chunk_done()

    def time_to_chunk_deadline_s(self) -> float:
        if self._file is None or not self._file.chunk_messages:
            return self.chunk_duration_s
        return max(0.0, self.chunk_duration_s - self._file.chunk_age_s)

    # -- metadata --------------------------------------------------------------------------
    def metadata(self) -> dict:
        """The metadata.yaml document (version 9) for what has been written so far."""
        starts = [f.start_ns for f in self.files if f.start_ns is not None]
        ends = [f.end_ns for f in self.files if f.end_ns is not None]
        start = min(starts) if starts else 0
        end = max(ends) if ends else 0
        return make_metadata(
            topics=[(s, self.counts[s.name]) for s in self.topics.values()],
            files=[(f.path, f.start_ns or 0, (f.end_ns or 0) - (f.start_ns or 0),
                    f.message_count) for f in self.files],
            start_ns=start, duration_ns=end - start,
            custom_data=self.custom_data, ros_distro=self.ros_distro)

    def write_metadata(self) -> None:
        write_metadata_file(self.path, self.metadata())

    def close(self) -> None:
        """Finish the current file (summary, footer) and write the final metadata.yaml."""
        if self.closed:
            return
        self._close_file()
        self.write_metadata()
        self.closed = True

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def make_metadata(*, topics: list[tuple[TopicSpec, int]], files: list[tuple[str, int, int, int]],
                  start_ns: int, duration_ns: int, custom_data: dict | None = None,
                  ros_distro: str = 'jazzy', compression_format: str = '',
                  compression_mode: str = '') -> dict:
    """metadata.yaml content, rosbag2 version 9 (``rosbag2_storage/yaml.hpp`` encode order)."""
    return {'rosbag2_bagfile_information': {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': int(duration_ns)},
        'starting_time': {'nanoseconds_since_epoch': int(start_ns)},
        'message_count': int(sum(n for _, n in topics)),
        'topics_with_message_count': [
            {'topic_metadata': {'name': s.name, 'type': s.type,
                                'serialization_format': s.serialization_format,
                                'offered_qos_profiles': list(s.offered_qos_profiles),
                                'type_description_hash': s.type_hash},
             'message_count': int(n)} for s, n in topics],
        'compression_format': compression_format,
        'compression_mode': compression_mode,
        'relative_file_paths': [p for p, *_ in files],
        'files': [{'path': p, 'starting_time': {'nanoseconds_since_epoch': int(s)},
                   'duration': {'nanoseconds': int(d)}, 'message_count': int(n)}
                  for p, s, d, n in files],
        'custom_data': dict(custom_data or {}),
        'ros_distro': ros_distro,
    }}


def write_metadata_file(bag_dir: Path, doc: dict) -> None:
    """Write ``bag_dir/metadata.yaml`` atomically (tmp file + rename)."""
    tmp = Path(bag_dir) / '.metadata.yaml.tmp'
    with open(tmp, 'w', encoding='utf-8') as fh:
        yaml.safe_dump(doc, fh, sort_keys=False, default_flow_style=False)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, Path(bag_dir) / 'metadata.yaml')


# ------------------------------------------------------------------------------------------
class ThreadedBagWriter:
    """A :class:`BagWriter` behind a queue and a writer thread.

    :meth:`add_topic` and :meth:`put` only enqueue (neither touches the disk), so a ROS executor
    thread is never blocked by I/O; the writer thread registers topics and writes messages in
    the order they were enqueued. ``max_queue`` bounds memory: a message arriving when that many
    wait is dropped and counted in ``dropped[topic]``, never silently. ``received[topic]`` counts
    every :meth:`put`. For topics in ``seq_check`` (set it to the topics with one publisher) a
    jump in the publication sequence number counts the skipped messages in
    ``lost_upstream[topic]`` (lost before the recorder took them). An error of the writer thread
    is kept in ``error`` and re-raised by :meth:`close`.
    """

    _STOP = object()

    def __init__(self, writer: BagWriter, *, max_queue: int = 2_000_000,
                 wake_period_s: float = 0.02):
        if max_queue <= 0:
            raise ValueError(f'max_queue: must be > 0, got {max_queue!r}')
        self.writer = writer
        self.max_queue = int(max_queue)
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self.received: dict[str, int] = {}
        self.dropped: dict[str, int] = {}
        self.lost_upstream: dict[str, int] = {}
        self.seq_check: set[str] = set()
        self._last_seq: dict[str, int] = {}
        self.topic_errors: dict[str, str] = {}
        self.max_depth = 0
        self.wake_period_s = float(wake_period_s)
        self._stop_event = threading.Event()
        self._drop_lock = threading.Lock()   # dropped is counted by the taker and the writer
        self._in = 0           # messages enqueued (only put_many adds)
        self._out = 0          # messages handled (only the writer thread adds)
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name='bag_writer', daemon=True)
        self._thread.start()

    def add_topic(self, name: str, type_name: str, **kw: Any) -> None:
        """Queue the registration of a topic (see :meth:`BagWriter.add_topic`)."""
        self.received.setdefault(name, 0)
        self.dropped.setdefault(name, 0)
        self.lost_upstream.setdefault(name, 0)
        self._q.put((None, name, type_name, kw))

    def put(self, topic: str, log_time_ns: int, publish_time_ns: int, data: bytes,
            sequence: int = 0) -> bool:
        """Enqueue one message of an added topic (:class:`BagRecord`'s order); False (counted
        as dropped) if the queue is full or the writer thread has failed."""
        return self.put_many([BagRecord(topic, log_time_ns, publish_time_ns, data, sequence)])

    def put_many(self, items: list[BagRecord]) -> bool:
        """Enqueue records of added topics (:class:`BagRecord`, or tuples in its order) as one
        queue entry (one wake-up of the writer thread); False (all counted as dropped) if the
        queue is full or the writer thread has failed."""
        n = len(items)
        received = self.received
        for it in items:
            received[it[0]] += 1
        depth = self._in - self._out
        if depth + n > self.max_queue or self.error is not None:
            self._count_dropped(items)
            return False
        if depth > self.max_depth:
            self.max_depth = depth
        self._in += n
        self._q.put(items)
        return True

    @property
    def queue_depth(self) -> int:
        """Messages waiting for the writer thread."""
        return self._in - self._out

    @property
    def written(self) -> int:
        return sum(self.writer.counts.values())

    def _handle(self, item: tuple | list) -> None:
        if isinstance(item, tuple):                  # (None, name, type, kw): a registration
            try:
                self.writer.add_topic(item[1], item[2], **item[3])
            except (ValueError, LookupError, OSError) as exc:
                self.topic_errors[item[1]] = repr(exc)
            return
        self._out += len(item)
        if self.topic_errors:
            self._count_dropped([it for it in item if it[0] in self.topic_errors])
            item = [it for it in item if it[0] not in self.topic_errors]
        check, last_seq = self.seq_check, self._last_seq
        for topic, _t, _p, _d, seq in item:
            if seq and topic in check:
                last = last_seq.get(topic)
                if last is not None and seq > last + 1:
                    self.lost_upstream[topic] += seq - last - 1
                last_seq[topic] = seq
        self.writer.write_many(item)

    def _count_dropped(self, items) -> None:
        with self._drop_lock:
            for it in items:
                self.dropped[it[0]] += 1

    def _run(self) -> None:
        q = self._q
        w = self.writer
        try:
            while True:
                try:
                    item = q.get(timeout=max(0.01, w.time_to_chunk_deadline_s()))
                except queue.Empty:
                    w.poll()
                    continue
                if item is self._STOP:
                    break
                self._handle(item)
                stop = False
                for _ in range(5000):
                    try:
                        item = q.get_nowait()
                    except queue.Empty:
                        break
                    if item is self._STOP:
                        stop = True
                        break
                    self._handle(item)
                w.poll()
                if stop:
                    break
                # batch the wake-ups: each one hands the GIL over between the taker and this
                # thread; 20 ms of messages (~220 at 11 kHz) wait in the queue meanwhile
                self._stop_event.wait(self.wake_period_s)
        except BaseException as exc:   # noqa: BLE001 - reported to the owner
            self.error = exc

    def counts_report(self) -> dict[str, str]:
        """Per-topic received/dropped/lost counts as JSON strings (for metadata custom_data)."""
        return {'recorder_received': json.dumps(dict(sorted(self.received.items()))),
                'recorder_dropped': json.dumps(dict(sorted(self.dropped.items()))),
                'recorder_lost_upstream': json.dumps(dict(sorted(self.lost_upstream.items())))}

    def close(self, timeout: float | None = None, *, record_counts: bool = True) -> None:
        """Drain the queue, join the thread, close the bag whole. ``record_counts`` stores
        :meth:`counts_report` in the bag's custom_data (call after the last :meth:`put`).
        TimeoutError if the thread is still writing after ``timeout`` s: the bag is left to it,
        not closed under it (after the process ends, ``mr_arm bag repair`` rebuilds it)."""
        self._q.put(self._STOP)
        self._stop_event.set()
        self._thread.join(timeout)
        if self._thread.is_alive():
            raise TimeoutError(f'bag writer still writing after {timeout} s '
                               f'({self.queue_depth} messages queued): the bag is not closed')
        if record_counts:
            self.writer.custom_data.update(self.counts_report())
        if not self.writer.closed:
            self.writer.close()
        if self.error is not None:
            raise RuntimeError(f'bag writer thread failed: {self.error!r}') from self.error
