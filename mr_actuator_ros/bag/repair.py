"""Recover a bag whose writer died (SIGKILL, power cut): rebuild MCAP summaries and metadata.yaml.

Pure Python (no rclpy). The writer (:mod:`.writer`) puts whole chunks on disk, so a killed
file is its complete records followed by at most one torn record. :func:`scan_mcap` reads the
records (framed here, parsed with ``mcap.records``) up to the tear, keeping schemas, channels,
metadata and the messages of every complete chunk (a chunk whose CRC fails is skipped);
:func:`repair_mcap` writes them to a new file with ``mcap.writer.Writer`` (summary, indexes,
footer) and renames it over the damaged one; :func:`repair_bag` does that for each cut file and
rewrites metadata.yaml from the files, as ``ros2 bag reindex``
(``rosbag2_cpp/src/rosbag2_cpp/reindexer.cpp``) plus the summary rebuild of ``mcap recover``.
"""
from __future__ import annotations

import io
import os
import re
import struct
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from collections.abc import Iterator

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import MAGIC_SIZE
from mcap.writer import MCAP0_MAGIC

from .qos import load_qos_list
from .writer import (DEFAULT_CHUNK_SIZE_BYTES, McapFileWriter, TopicSpec, make_metadata,
                     write_metadata_file)

LIBRARY = 'mr_actuator_ros.bag.repair'


@dataclass
class ScanReport:
    """What :func:`scan_mcap` found in one file."""
    path: str
    complete: bool = False          # reached DataEnd/Footer (no tear)
    has_footer: bool = False
    chunks: int = 0                 # complete chunks read
    bad_chunks: int = 0             # complete but CRC mismatch or undecodable: skipped
    messages: int = 0
    good_bytes: int = 0             # end offset of the last complete record
    size_bytes: int = 0
    compression: str = ''
    problems: list = field(default_factory=list)


_MESSAGE = struct.Struct('<HIQQ')     # channel_id, sequence, log_time, publish_time
_U64 = struct.Struct('<Q')


def chunk_data(chunk: Chunk) -> bytes:
    """A chunk's records, decompressed, its CRC checked if stored (ValueError otherwise)."""
    if chunk.compression == 'zstd':
        import zstandard
        data = zstandard.ZstdDecompressor().decompress(
            chunk.data, max_output_size=chunk.uncompressed_size)
    elif chunk.compression == 'lz4':
        import lz4.frame
        data = lz4.frame.decompress(chunk.data)
    elif chunk.compression == '':
        data = chunk.data
    else:
        raise ValueError(f'unsupported chunk compression {chunk.compression!r}')
    if chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc:
        raise ValueError('chunk CRC mismatch')
    return data


def chunk_records(data: bytes) -> Iterator[Any]:
    """The Schema, Channel and Message records in a chunk's :func:`chunk_data`. Schemas and
    channels are read with mcap's record classes; messages are unpacked here
    (``mcap.stream_reader.breakup_chunk`` reads each field through a stream object: twice as
    slow over a whole file)."""
    mv, off, end = memoryview(data), 0, len(data)
    msg, op_message = Message, int(Opcode.MESSAGE)
    while off < end:
        op = mv[off]
        (length,) = _U64.unpack_from(mv, off + 1)
        off += 9
        if op == op_message:
            cid, seq, log_t, pub_t = _MESSAGE.unpack_from(mv, off)
            yield msg(channel_id=cid, sequence=seq, log_time=log_t, publish_time=pub_t,
                      data=bytes(mv[off + 22:off + length]))
        elif op == Opcode.SCHEMA or op == Opcode.CHANNEL:
            cls = Schema if op == Opcode.SCHEMA else Channel
            yield cls.read(ReadDataStream(io.BytesIO(mv[off:off + length])))
        off += length


_HEADER = struct.Struct('<BQ')        # opcode, record length
_KEPT = {Opcode.CHUNK: Chunk, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
         Opcode.METADATA: Metadata, Opcode.MESSAGE: Message}


def scan_mcap(path: str | os.PathLike, report: ScanReport | None = None) -> Iterator[Any]:
    """Yield the Schema, Channel, Message and Metadata records of an MCAP file in file order,
    up to a tear anywhere (messages of complete chunks only). Fills ``report``. The records
    are framed here and read with mcap's record classes (``mcap.stream_reader.StreamReader``
    would also parse every message index: half the time of a scan)."""
    path = Path(path)
    rep = report if report is not None else ScanReport(str(path))
    rep.path = str(path)
    rep.size_bytes = size = path.stat().st_size
    with open(path, 'rb') as f:
        if f.read(MAGIC_SIZE) != MCAP0_MAGIC:
            rep.problems.append('no MCAP magic at start')
            return
        rep.good_bytes = MAGIC_SIZE
        while True:
            start = rep.good_bytes
            head = f.read(_HEADER.size)
            if len(head) < _HEADER.size:
                if head:
                    rep.problems.append(f'file ends inside a record header at {start}')
                return
            op, length = _HEADER.unpack(head)
            if start + _HEADER.size + length > size:
                rep.problems.append(f'file ends inside a record (opcode {op:#x}) at {start}')
                return
            if op in (Opcode.DATA_END, Opcode.FOOTER):
                rep.complete = True
                rep.has_footer = is_complete_mcap(path)   # the summary section follows DataEnd
                return
            cls = _KEPT.get(op)
            if cls is None:                 # header, message indexes, attachments: skipped
                f.seek(length, os.SEEK_CUR)
                rep.good_bytes = f.tell()
                continue
            stream = ReadDataStream(io.BytesIO(f.read(length)))
            rec = cls.read(stream, length) if cls is Message else cls.read(stream)
            rep.good_bytes = f.tell()
            if cls is Chunk:
                rep.compression = rep.compression or rec.compression
                try:
                    data = chunk_data(rec)
                except Exception as exc:  # noqa: BLE001 - a bad chunk is skipped, reported
                    rep.bad_chunks += 1
                    rep.problems.append(f'chunk at {start} skipped: {exc}')
                    continue
                rep.chunks += 1
                for r in chunk_records(data):
                    if isinstance(r, Message):
                        rep.messages += 1
                    yield r
            else:
                rep.messages += cls is Message
                yield rec


def is_complete_mcap(path: str | os.PathLike) -> bool:
    """True if the file ends with a footer record and the closing magic."""
    path = Path(path)
    size = path.stat().st_size
    footer = 9 + 20                 # opcode, length, summary_start, summary_offset_start, crc
    if size < 2 * MAGIC_SIZE + footer:
        return False
    with open(path, 'rb') as f:
        f.seek(size - MAGIC_SIZE - footer)
        tail = f.read()
    return tail[-MAGIC_SIZE:] == MCAP0_MAGIC and tail[0] == Opcode.FOOTER and \
        struct.unpack_from('<Q', tail, 1)[0] == 20


@dataclass
class FileRepair:
    path: str
    action: str                     # 'whole' (left alone) | 'repaired' | 'empty'
    report: ScanReport
    messages: int = 0


@dataclass
class RepairReport:
    bag: str
    files: list = field(default_factory=list)
    message_count: int = 0
    metadata_written: bool = False

    def summary(self) -> str:
        lines = [f'{self.bag}: {self.message_count} messages in {len(self.files)} file(s)']
        for fr in self.files:
            r = fr.report
            extra = ''
            if fr.action != 'whole':
                extra = (f' ({r.chunks} whole chunks, {r.bad_chunks} bad chunks skipped, '
                         f'{r.size_bytes - r.good_bytes} trailing bytes dropped)')
            lines.append(f'  {Path(fr.path).name}: {fr.action}, {fr.messages} messages{extra}')
        if self.metadata_written:
            lines.append('  metadata.yaml rewritten')
        return '\n'.join(lines)


def repair_mcap(path: str | os.PathLike, *, backup: bool = False,
                chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES) -> FileRepair:
    """Rewrite a cut MCAP file whole from what :func:`scan_mcap` reads (schema and channel ids
    renumbered as the Writer assigns them; the stale ``rosbag2`` metadata record dropped)."""
    path = Path(path)
    rep = ScanReport(str(path))
    tmp = path.with_name(path.name + '.repair-tmp')
    if os.path.lexists(tmp):
        os.unlink(tmp)   # our own leftover from an interrupted repair
    out: McapFileWriter | None = None
    pending: list[Any] = []          # records before the first chunk decides the compression
    schemas: dict[int, int] = {}     # old id -> new id
    channels: dict[int, int] = {}
    metadata: dict[str, dict] = {}
    n = 0

    def copy(rec: Any) -> int:
        if isinstance(rec, Message):
            cid = channels.get(rec.channel_id)
            if cid is None:
                return 0                 # a message of an unknown channel: unreadable
            out.add_message(cid, rec.log_time, rec.publish_time, rec.data, rec.sequence)
            if out.chunk_bytes >= chunk_size_bytes:
                out.close_chunk()
            return 1
        if isinstance(rec, Schema) and rec.id not in schemas:
            schemas[rec.id] = out.add_schema(rec.name, rec.encoding, rec.data)
        elif isinstance(rec, Channel) and rec.id not in channels:
            channels[rec.id] = out.add_channel(rec.topic, schemas.get(rec.schema_id, 0),
                                               rec.message_encoding, rec.metadata)
        elif isinstance(rec, Metadata) and rec.name != 'rosbag2':
            metadata[rec.name] = rec.metadata
        return 0

    try:
        for rec in scan_mcap(path, rep):
            if out is None:
                pending.append(rec)
                if not (rep.chunks or rep.bad_chunks):
                    continue
                out = McapFileWriter(tmp, compression='zstd' if rep.compression == 'zstd'
                                     else 'none', library=LIBRARY)
                for p in pending:
                    n += copy(p)
            else:
                n += copy(rec)
        if out is None:
            out = McapFileWriter(tmp, compression='none', library=LIBRARY)
            for p in pending:
                n += copy(p)
        out.close(metadata)
    except BaseException:
        if out is not None and not out.closed:
            out.abandon()
        if tmp.exists():
            tmp.unlink()
        raise
    if backup:
        orig = path.with_name(path.name + '.orig')
        if os.path.lexists(orig):
            raise FileExistsError(f'{orig}: exists; refusing to overwrite the backup')
        os.link(path, orig)
    os.replace(tmp, path)
    return FileRepair(str(path), 'repaired' if n else 'empty', rep, n)


_SPLIT_RE = re.compile(r'_(\d+)\.mcap$')


def bag_mcap_files(bag_dir: str | os.PathLike) -> list[Path]:
    """The bag's ``*.mcap`` files in split order (``<name>_<i>.mcap`` by i, others by name)."""
    files = [p for p in Path(bag_dir).iterdir() if p.suffix == '.mcap' and p.is_file()]

    def key(p: Path) -> tuple:
        m = _SPLIT_RE.search(p.name)
        return (0, int(m.group(1)), p.name) if m else (1, 0, p.name)
    return sorted(files, key=key)


def metadata_from_files(bag_dir: str | os.PathLike, old: dict | None = None) -> dict:
    """metadata.yaml (v9) content computed from the MCAP files' summaries (read whole)."""
    bag_dir = Path(bag_dir)
    old_info = (old or {}).get('rosbag2_bagfile_information', {}) if old else {}
    old_qos = {t['topic_metadata']['name']: t['topic_metadata'].get('offered_qos_profiles')
               for t in old_info.get('topics_with_message_count', []) or []}
    topics: dict[str, list] = {}
    files = []
    start_all, end_all = None, None
    for p in bag_mcap_files(bag_dir):
        with open(p, 'rb') as fh:
            summary = make_reader(fh).get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError(f'{p}: no summary/statistics (repair it first)')
        st = summary.statistics
        n = st.message_count
        s, e = (st.message_start_time, st.message_end_time) if n else (0, 0)
        files.append((p.name, s, e - s, n))
        if n:
            start_all = s if start_all is None else min(start_all, s)
            end_all = e if end_all is None else max(end_all, e)
        for cid, ch in summary.channels.items():
            sch = summary.schemas.get(ch.schema_id)
            cnt = st.channel_message_counts.get(cid, 0)
            if ch.topic not in topics:
                qos = load_qos_list(ch.metadata.get('offered_qos_profiles', ''))
                if not qos and old_qos.get(ch.topic):
                    qos = load_qos_list(old_qos[ch.topic])
                spec = TopicSpec(id=len(topics) + 1, name=ch.topic,
                                 type=sch.name if sch else '',
                                 serialization_format=ch.message_encoding,
                                 offered_qos_profiles=qos,
                                 type_hash=ch.metadata.get('topic_type_hash', ''))
                topics[ch.topic] = [spec, 0]
            topics[ch.topic][1] += cnt
    start_all = start_all or 0
    return make_metadata(topics=[(s, n) for s, n in topics.values()], files=files,
                         start_ns=start_all, duration_ns=(end_all or 0) - start_all,
                         custom_data=old_info.get('custom_data') or {},
                         ros_distro=old_info.get('ros_distro') or 'jazzy')


def repair_bag(bag_dir: str | os.PathLike, *, backup: bool = False,
               force: bool = False) -> RepairReport:
    """Repair every cut ``*.mcap`` file of ``bag_dir`` and rewrite its metadata.yaml (only if
    a file was repaired or metadata.yaml is missing or does not match the files). A file
    modified less than 5 s ago may still be recorded: refused unless ``force``."""
    bag_dir = Path(bag_dir)
    if not bag_dir.is_dir():
        raise NotADirectoryError(f'{bag_dir}: not a bag directory')
    files = bag_mcap_files(bag_dir)
    if not files:
        raise FileNotFoundError(f'{bag_dir}: no .mcap files')
    recent = [p.name for p in files
              if not is_complete_mcap(p) and time.time() - p.stat().st_mtime < 5.0]
    if recent and not force:
        raise RuntimeError(f'{bag_dir}: {", ".join(recent)} modified in the last 5 s: is it '
                           'still being recorded? (force=True / --force to repair anyway)')
    result = RepairReport(str(bag_dir))
    for p in files:
        if is_complete_mcap(p):
            rep = ScanReport(str(p), complete=True, has_footer=True, size_bytes=p.stat().st_size)
            with open(p, 'rb') as fh:
                summ = make_reader(fh).get_summary()
            n = summ.statistics.message_count if summ and summ.statistics else 0
            result.files.append(FileRepair(str(p), 'whole', rep, n))
        else:
            result.files.append(repair_mcap(p, backup=backup))
    result.message_count = sum(f.messages for f in result.files)
    old = None
    meta = bag_dir / 'metadata.yaml'
    if meta.exists():
        try:
            old = yaml.safe_load(meta.read_text(encoding='utf-8'))
        except yaml.YAMLError:
            old = None
    new = metadata_from_files(bag_dir, old)
    if any(f.action != 'whole' for f in result.files) or not _same_content(old, new):
        write_metadata_file(bag_dir, new)
        result.metadata_written = True
    return result


def _same_content(old: dict | None, new: dict) -> bool:
    """metadata.yaml ``old`` lists the same files and per-topic counts as ``new``."""
    try:
        o, n = old['rosbag2_bagfile_information'], new['rosbag2_bagfile_information']
        return (o['relative_file_paths'] == n['relative_file_paths']
                and o['message_count'] == n['message_count']
                and {t['topic_metadata']['name']: t['message_count']
                     for t in o['topics_with_message_count']}
                == {t['topic_metadata']['name']: t['message_count']
                    for t in n['topics_with_message_count']})
    except (KeyError, TypeError):
        return False
