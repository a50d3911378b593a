"""Read rosbag2 bags: ours and other writers' (rosbag2 itself, ``rosbags``), MCAP or sqlite3.

Pure Python (no rclpy). A bag is a directory with ``metadata.yaml`` (any version 4..9) and its
storage files, a directory of ``*.mcap`` files without metadata.yaml (a bag whose recorder was
killed), or a single ``.mcap`` / ``.db3`` file. :meth:`BagReader.messages` yields
:class:`BagMessage` ``(topic, type, log_time_ns, publish_time_ns, data, sequence)`` with the CDR
bytes as recorded, in log-time order per file (MCAP files with a summary are read through their
indexes with the ``mcap`` library; a file cut short is read up to its last complete chunk
with :func:`.repair.scan_mcap`, in file order). :meth:`BagReader.decode` turns the bytes into a
message object with ``mcap_ros2``'s decoder (from the schema text in the bag) or with the
``rosbags`` typestore (ROS 2 Jazzy types plus the definitions stored in the bag).

This is the layer ``mr_arm analyze`` / ``replay`` build on: :meth:`BagReader.topics` to find
what was recorded, :meth:`BagReader.messages` with a topic filter, :meth:`BagReader.decode`.
"""
from __future__ import annotations

import os
import sqlite3
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple
from collections.abc import Iterable, Iterator

import yaml

from . import msgdefs
from .qos import load_qos_list
from .repair import ScanReport, bag_mcap_files, is_complete_mcap, scan_mcap

DECODERS = ('mcap_ros2', 'rosbags')


class BagMessage(NamedTuple):
    """One recorded message: CDR bytes as received, times in ns since the Unix epoch."""
    topic: str
    type: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    sequence: int = 0


@dataclass
class TopicInfo:
    name: str
    type: str
    serialization_format: str = 'cdr'
    offered_qos_profiles: list = field(default_factory=list)
    type_hash: str = ''
    message_count: int = 0
    definition: str = ''
    definition_encoding: str = ''


class BagError(ValueError):
    """The path is not a readable bag; the message says why."""


_MESSAGE = struct.Struct('<HIQQ')     # channel_id, sequence, log_time, publish_time
_U64 = struct.Struct('<Q')
OP_MESSAGE = 0x05                     # mcap.opcode.Opcode.MESSAGE


def _chunks_in_file_order(f: Path, want, start_ns, end_ns, types, make=None):
    """The messages of a complete MCAP file, chunk by chunk in file order: the summary's chunk
    indexes and each chunk record read with the ``mcap`` library, the messages inside a chunk
    unpacked here (the library's reader parses each message through Python stream objects:
    several times slower). None where the file has no chunk index or a compression other than
    zstd: the caller uses the library's reader then. ``make``: ``tuple`` for plain tuples
    instead of :class:`BagMessage`."""
    from mcap.data_stream import ReadDataStream
    from mcap.reader import make_reader
    from mcap.records import Chunk
    with open(f, 'rb') as fh:
        summary = make_reader(fh).get_summary()
    if summary is None or not summary.chunk_indexes or \
            any(ci.compression not in ('', 'zstd') for ci in summary.chunk_indexes):
        return None
    channels = {}
    for cid, ch in summary.channels.items():
        if want is None or ch.topic in want:
            schema = summary.schemas.get(ch.schema_id)
            channels[cid] = (ch.topic, schema.name if schema else types.get(ch.topic, ''))
    lo = -1 if start_ns is None else start_ns
    hi = 1 << 64 if end_ns is None else end_ns
    chunks = sorted(summary.chunk_indexes, key=lambda ci: ci.chunk_start_offset)

    build = BagMessage if make is None else (lambda *fields: fields)

    def gen():
        import zstandard
        unzstd = zstandard.ZstdDecompressor()
        with open(f, 'rb') as fh:
            for ci in chunks:
                if ci.message_end_time < lo or ci.message_start_time >= hi:
                    continue
                fh.seek(ci.chunk_start_offset + 9)          # past opcode, record length
                chunk = Chunk.read(ReadDataStream(fh))
                records = memoryview(chunk.data if chunk.compression == '' else
                                     unzstd.decompress(chunk.data,
                                                       max_output_size=chunk.uncompressed_size))
                off, n = 0, len(records)
                while off < n:
                    op = records[off]
                    (length,) = _U64.unpack_from(records, off + 1)
                    off += 9
                    if op == OP_MESSAGE:
                        cid, seq, lt, pt = _MESSAGE.unpack_from(records, off)
                        meta = channels.get(cid)
                        if meta is not None and lo <= lt < hi:
                            yield build(meta[0], meta[1], lt, pt,
                                        bytes(records[off + 22:off + length]), seq)
                    off += length
    return gen()


def _add_channel(topics: dict, schemas: dict, ch: Any, schema: Any, count: int) -> None:
    """Count an MCAP channel's messages into ``topics`` (and its schema into ``schemas``)."""
    typ = schema.name if schema is not None else ''
    if schema is not None and typ not in schemas:
        schemas[typ] = (schema.encoding, schema.data.decode('utf-8', 'replace'))
    t = topics.get(ch.topic)
    if t is None:
        t = topics[ch.topic] = TopicInfo(
            ch.topic, typ, ch.message_encoding,
            load_qos_list(ch.metadata.get('offered_qos_profiles', '')),
            ch.metadata.get('topic_type_hash', ''))
    t.message_count += count


class McapStorage:
    """rosbag2's ``mcap`` storage: complete files through their summary and chunk indexes, a
    file cut short (a killed recorder) by scanning up to its last complete chunk."""

    def read_topics(self, f: Path, topics: dict, schemas: dict) -> bool:
        """Add the file's topics, counts and schemas; False if the file was cut short."""
        from mcap.reader import make_reader
        if is_complete_mcap(f):
            with open(f, 'rb') as fh:
                summ = make_reader(fh).get_summary()
            if summ is not None:
                counts = summ.statistics.channel_message_counts if summ.statistics else {}
                for cid, ch in summ.channels.items():
                    _add_channel(topics, schemas, ch, summ.schemas.get(ch.schema_id),
                                 counts.get(cid, 0))
                return True
        return self._scan_topics(f, topics, schemas)        # cut or summary-less: scan it

    @staticmethod
    def _scan_topics(f: Path, topics: dict, schemas: dict) -> bool:
        from mcap.records import Channel, Message, Schema
        rep = ScanReport(str(f))
        found, channels, counts = {}, {}, {}
        for rec in scan_mcap(f, rep):
            if isinstance(rec, Message):
                counts[rec.channel_id] = counts.get(rec.channel_id, 0) + 1
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Schema):
                found[rec.id] = rec
        for cid, ch in channels.items():
            _add_channel(topics, schemas, ch, found.get(ch.schema_id), counts.get(cid, 0))
        return rep.complete

    def messages(self, f: Path, want: set | None, start_ns: int | None, end_ns: int | None,
                 types: dict, log_time_order: bool, make) -> Iterator:
        if not is_complete_mcap(f):
            return self._scanned_messages(f, want, start_ns, end_ns)
        return self._indexed_messages(f, want, start_ns, end_ns, types, log_time_order, make)

    @staticmethod
    def _indexed_messages(f: Path, want: set | None, start_ns: int | None, end_ns: int | None,
                          types: dict, log_time_order: bool, make) -> Iterator[BagMessage]:
        from mcap.reader import make_reader
        if not log_time_order:
            fast = _chunks_in_file_order(f, want, start_ns, end_ns, types, make)
            if fast is not None:
                yield from fast
                return
        with open(f, 'rb') as fh:
            reader = make_reader(fh)
            for schema, channel, m in reader.iter_messages(
                    topics=None if want is None else list(want), start_time=start_ns,
                    end_time=end_ns, log_time_order=log_time_order):
                yield BagMessage(channel.topic, schema.name if schema else
                                 types.get(channel.topic, ''), m.log_time, m.publish_time,
                                 m.data, m.sequence)

    @staticmethod
    def _scanned_messages(f: Path, want: set | None, start_ns: int | None,
                          end_ns: int | None) -> Iterator[BagMessage]:
        from mcap.records import Channel, Message, Schema
        schemas, channels = {}, {}
        for rec in scan_mcap(f):
            if isinstance(rec, Message):
                ch = channels.get(rec.channel_id)
                if ch is None or (want is not None and ch.topic not in want):
                    continue
                if (start_ns is not None and rec.log_time < start_ns) or \
                        (end_ns is not None and rec.log_time >= end_ns):
                    continue
                sch = schemas.get(ch.schema_id)
                yield BagMessage(ch.topic, sch.name if sch else '', rec.log_time,
                                 rec.publish_time, rec.data, rec.sequence)
            elif isinstance(rec, Channel):
                channels[rec.id] = rec
            elif isinstance(rec, Schema):
                schemas[rec.id] = rec


class SqliteStorage:
    """rosbag2's ``sqlite3`` storage (the tables of its schema versions 1..4)."""

    def read_topics(self, f: Path, topics: dict, schemas: dict) -> bool:
        with sqlite3.connect(f'file:{f}?mode=ro', uri=True) as db:
            cols = {r[1] for r in db.execute('PRAGMA table_info(topics)')}
            q = ('SELECT id, name, type, serialization_format, '
                 + ('offered_qos_profiles' if 'offered_qos_profiles' in cols else "''")
                 + ', ' + ('type_description_hash' if 'type_description_hash' in cols
                           else "''") + ' FROM topics')
            for tid, name, typ, fmt, qos, th in db.execute(q):
                (cnt,) = db.execute('SELECT COUNT(*) FROM messages WHERE topic_id=?',
                                    (tid,)).fetchone()
                t = topics.setdefault(name, TopicInfo(name, msgdefs.normalize_type(typ),
                                                      fmt, load_qos_list(qos), th or ''))
                t.message_count += cnt
            tables = {r[0] for r in db.execute(
                "SELECT name FROM sqlite_master WHERE type='table'")}
            if 'message_definitions' in tables:
                for typ, enc, text in db.execute(
                        'SELECT topic_type, encoding, encoded_message_definition '
                        'FROM message_definitions'):
                    schemas[msgdefs.normalize_type(typ)] = (enc, text)
        return True

    def messages(self, f: Path, want: set | None, start_ns: int | None, end_ns: int | None,
                 types: dict, log_time_order: bool, make) -> Iterator[BagMessage]:
        """In log-time order always (the query sorts); ``types`` and ``make`` unused."""
        with sqlite3.connect(f'file:{f}?mode=ro', uri=True) as db:
            tmap = {tid: (name, msgdefs.normalize_type(typ))
                    for tid, name, typ in db.execute('SELECT id, name, type FROM topics')}
            q = 'SELECT topic_id, timestamp, data FROM messages'
            cond, args = [], []
            if start_ns is not None:
                cond.append('timestamp >= ?')
                args.append(start_ns)
            if end_ns is not None:
                cond.append('timestamp < ?')
                args.append(end_ns)
            if cond:
                q += ' WHERE ' + ' AND '.join(cond)
            q += ' ORDER BY timestamp, id'
            for tid, ts, data in db.execute(q, args):
                name, typ = tmap[tid]
                if want is None or name in want:
                    yield BagMessage(name, typ, ts, ts, bytes(data), 0)


# storage_identifier -> the reader of its files (as rosbags' STORAGE_PLUGINS)
STORAGE_PLUGINS = {'mcap': McapStorage, 'sqlite3': SqliteStorage}


class BagReader:
    """Open a bag for reading (see module docstring). Use as a context manager or directly."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag')
        self.metadata: dict | None = None    # rosbag2_bagfile_information of metadata.yaml
        self.storage = 'mcap'
        if self.path.is_dir():
            meta = self.path / 'metadata.yaml'
            if meta.exists():
                try:
                    doc = yaml.safe_load(meta.read_text(encoding='utf-8'))
                    self.metadata = doc['rosbag2_bagfile_information']
                except (yaml.YAMLError, KeyError, TypeError) as exc:
                    raise BagError(f'{meta}: not a rosbag2 metadata.yaml ({exc})') from exc
                self.storage = self.metadata.get('storage_identifier', 'mcap')
                rel = self.metadata.get('relative_file_paths') or []
                self.files = [self.path / r for r in rel]
                missing = [str(f) for f in self.files if not f.exists()]
                if missing:
                    raise BagError(f'{self.path}: files listed in metadata.yaml are missing: '
                                   + ', '.join(missing))
                if self.metadata.get('compression_mode') not in (None, ''):
                    raise BagError(f'{self.path}: rosbag2 {self.metadata["compression_mode"]} '
                                   'compression is not supported (only MCAP chunk compression)')
            else:
                self.files = bag_mcap_files(self.path)
                if not self.files:
                    self.files = sorted(self.path.glob('*.db3'))
                    self.storage = 'sqlite3'
                if not self.files:
                    raise BagError(f'{self.path}: no metadata.yaml and no .mcap/.db3 files')
        else:
            self.files = [self.path]
            if self.path.suffix == '.db3':
                self.storage = 'sqlite3'
        if self.storage not in STORAGE_PLUGINS:
            raise BagError(f'{self.path}: storage {self.storage!r} not supported '
                           f'({", ".join(STORAGE_PLUGINS)})')
        self._store = STORAGE_PLUGINS[self.storage]()
        self.cut_files: list[Path] = []
        self._topics: dict[str, TopicInfo] | None = None
        self._schemas: dict[str, tuple[str, str]] = {}   # type -> (encoding, text)
        self._decoders: dict[tuple[str, str], Any] = {}
        self._typestore = None

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: Any) -> None:
        pass

    # -- topics ----------------------------------------------------------------------------
    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topic name -> :class:`TopicInfo` (counts from the files, not only metadata.yaml)."""
        if self._topics is None:
            self._topics = self._read_topics()
        return self._topics

    def _read_topics(self) -> dict[str, TopicInfo]:
        topics: dict[str, TopicInfo] = {}
        for f in self.files:
            if not self._store.read_topics(f, topics, self._schemas):
                self.cut_files.append(f)
        for t in topics.values():
            enc, text = self._schemas.get(t.type, ('', ''))
            t.definition, t.definition_encoding = text, enc
        return topics

    @property
    def message_count(self) -> int:
        return sum(t.message_count for t in self.topics.values())

    # -- messages --------------------------------------------------------------------------
    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None,
                 end_ns: int | None = None, log_time_order: bool = True) -> Iterator[BagMessage]:
        """Messages (optionally of ``topics``, with ``start_ns <= log_time < end_ns``), in log
        time order, or with ``log_time_order=False`` in the order they lie in each file (much
        cheaper: mcap's reader then merges no chunks through a heap)."""
        return self._messages(topics, start_ns, end_ns, log_time_order, None)

    def raw_messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple]:
        """All messages as plain tuples ``(topic, type, log_time_ns, publish_time_ns, data,
        sequence)`` (the fields of :class:`BagMessage`), in the order they lie in each file:
        the cheapest way through a whole bag."""
        return self._messages(topics, None, None, False, tuple)

    def _messages(self, topics, start_ns, end_ns, log_time_order: bool, make):
        want = None if topics is None else set(topics)
        types = {n: t.type for n, t in self.topics.items()}
        for f in self.files:
            yield from self._store.messages(f, want, start_ns, end_ns, types, log_time_order,
                                            make)

    # -- decoding --------------------------------------------------------------------------
    def definition(self, type_name: str) -> tuple[str, str]:
        """(encoding, text) of the type's schema in the bag; the local .msg files otherwise."""
        _ = self.topics
        if type_name in self._schemas and self._schemas[type_name][1]:
            return self._schemas[type_name]
        return 'ros2msg', msgdefs.message_definition(type_name)

    def decode(self, msg: BagMessage, decoder: str = 'mcap_ros2') -> Any:
        """Deserialize ``msg.data``: ``decoder`` 'mcap_ros2' (schema text) or 'rosbags'."""
        if decoder == 'mcap_ros2':
            dec = self._decoders.get(('mcap_ros2', msg.type))
            if dec is None:
                from mcap.records import Schema
                from mcap_ros2.decoder import DecoderFactory
                enc, text = self.definition(msg.type)
                if enc != 'ros2msg':
                    raise BagError(f'{msg.type}: schema encoding {enc!r}; mcap_ros2 reads ros2msg')
                dec = DecoderFactory().decoder_for('cdr', Schema(
                    id=0, name=msg.type, encoding=enc, data=text.encode()))
                self._decoders[('mcap_ros2', msg.type)] = dec
            return dec(msg.data)
        if decoder == 'rosbags':
            ts = self._rosbags_store(msg.type)
            return ts.deserialize_cdr(msg.data, msg.type)
        raise ValueError(f'decoder: {decoder!r} is not one of {DECODERS}')

    def _rosbags_store(self, type_name: str) -> Any:
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore
        if self._typestore is None:
            self._typestore = get_typestore(Stores.ROS2_JAZZY)
        ts = self._typestore
        if type_name not in ts.fielddefs:
            enc, text = self.definition(type_name)
            types = {}
            parts = text.split('\n' + msgdefs.DELIMITER + '\n')
            types.update(get_types_from_msg(parts[0], type_name))
            for part in parts[1:]:
                head, _, body = part.partition('\n')
                name = msgdefs.normalize_type(head.removeprefix('MSG: ').strip())
                types.update(get_types_from_msg(body, name))
            ts.register({k: v for k, v in types.items() if k not in ts.fielddefs})
        return ts

    def decoded(self, topics: Iterable[str] | None = None, decoder: str = 'mcap_ros2',
                **kw: Any) -> Iterator[tuple[BagMessage, Any]]:
        """(message, decoded object) pairs."""
        for m in self.messages(topics, **kw):
            yield m, self.decode(m, decoder)


def bag_info(path: str | os.PathLike) -> dict:
    """Summary of a bag: files, duration, per-topic type/count/QoS, whether files are cut."""
    r = BagReader(path)
    topics = r.topics
    info = {
        'path': str(r.path), 'storage': r.storage,
        'files': [str(f.name) for f in r.files],
        'metadata_yaml': r.metadata is not None,
        'version': (r.metadata or {}).get('version'),
        'ros_distro': (r.metadata or {}).get('ros_distro'),
        'message_count': r.message_count,
        'cut_files': [f.name for f in r.files if r.storage == 'mcap' and
                      not is_complete_mcap(f)],
        'topics': {n: {'type': t.type, 'count': t.message_count, 'type_hash': t.type_hash,
                       'qos': t.offered_qos_profiles} for n, t in sorted(topics.items())},
    }
    if r.metadata:
        st = r.metadata.get('starting_time', {}).get('nanoseconds_since_epoch', 0)
        du = r.metadata.get('duration', {}).get('nanoseconds', 0)
        info['start_ns'], info['duration_s'] = st, du * 1e-9
        meta_counts = {t['topic_metadata']['name']: t['message_count']
                       for t in r.metadata.get('topics_with_message_count', []) or []}
        info['metadata_matches_files'] = meta_counts == {n: t.message_count
                                                         for n, t in topics.items()}
    return info
