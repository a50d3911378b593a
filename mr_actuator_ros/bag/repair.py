"""Recover a bag whose writer died (SIGKILL, power cut): rebuild MCAP summaries and metadata.yaml.

Pure Python (no rclpy). An MCAP file cut short has no summary or footer, and may end inside a
record. :func:`scan_mcap` reads such a file record by record from the start: every complete
chunk (CRC checked when the writer stored one) gives its schemas, channels and messages; a
chunk cut short gives the complete messages at its start when they can still be decoded
(uncompressed, or the zstd stream up to the cut); it stops at the cut. :func:`repair_mcap`
writes what was read to a new MCAP file with summary and footer and renames it over the damaged
one (``backup=True`` keeps the original as ``<file>.orig``). :func:`repair_bag` does that for
every ``*.mcap`` of a bag directory whose file is not whole and then rewrites ``metadata.yaml``
(version 9) from the files' contents, keeping ``custom_data``/``ros_distro`` and the QoS
profiles of an existing metadata.yaml. This is what ``ros2 bag reindex`` does for metadata.yaml,
plus the summary rebuild that rosbag2 leaves to ``mcap recover``.
"""
from __future__ import annotations

import io
import os
import re
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Message, Metadata, Schema

from .writer import (DEFAULT_CHUNK_SIZE_BYTES, MCAP_MAGIC, McapFileWriter, TopicSpec,
                     make_metadata, write_metadata_file)
from .qos import load_qos_list

LIBRARY = 'mr_actuator_ros.bag.repair'


@dataclass
class ScanReport:
    """What :func:`scan_mcap` found in one file."""
    path: str
    complete: bool = False          # ended with DataEnd/Footer (no cut)
    has_footer: bool = False
    chunks: int = 0
    bad_chunks: int = 0             # CRC mismatch or undecodable: skipped
    partial_chunk: bool = False     # the file ended inside a chunk
    salvaged: int = 0               # messages taken from the cut chunk
    messages: int = 0
    good_bytes: int = 0             # end offset of the last complete record
    size_bytes: int = 0
    compression: str = ''
    problems: list = field(default_factory=list)


def _read(stream: bytes, cls: Any) -> Any:
    return cls.read(ReadDataStream(io.BytesIO(stream)))


def _inner_records(data: bytes | memoryview, report: ScanReport) -> Iterator[Any]:
    """Schema/Channel/Message records inside a chunk's decompressed data; stops at a cut."""
    mv = memoryview(data)
    n = len(mv)
    pos = 0
    while pos + 9 <= n:
        op, length = struct.unpack_from('<BQ', mv, pos)
        end = pos + 9 + length
        if end > n:
            report.problems.append('chunk data ends inside a record')
            return
        body = mv[pos + 9:end]
        if op == Opcode.MESSAGE:
            cid, seq, log_t, pub_t = struct.unpack_from('<HIQQ', body, 0)
            yield Message(channel_id=cid, sequence=seq, log_time=log_t, publish_time=pub_t,
                          data=bytes(body[22:]))
        elif op == Opcode.SCHEMA:
            yield _read(bytes(body), Schema)
        elif op == Opcode.CHANNEL:
            yield _read(bytes(body), Channel)
        pos = end


def _parse_chunk_head(body: bytes) -> tuple[int, int, int, int, str, int, int]:
    """-> (start, end, uncompressed_size, crc, compression, records_offset, records_len)."""
    start, end, usize, crc, clen = struct.unpack_from('<QQQII', body, 0)
    comp = body[32:32 + clen].decode()
    (rlen,) = struct.unpack_from('<Q', body, 32 + clen)
    return start, end, usize, crc, comp, 32 + clen + 8, rlen


def _decompress(comp: str, payload: bytes, usize: int, partial: bool) -> bytes:
    if comp == '':
        return payload
    if comp == 'zstd':
        import zstandard
        if partial:
            return zstandard.ZstdDecompressor().decompressobj().decompress(payload)
        return zstandard.ZstdDecompressor().decompress(payload, max_output_size=usize)
    if comp == 'lz4':
        import lz4.frame  # optional dependency of mcap
        return lz4.frame.decompress(payload)
    raise ValueError(f'unsupported chunk compression {comp!r}')


def scan_mcap(path: str | os.PathLike, report: ScanReport | None = None) -> Iterator[Any]:
    """Yield the Schema, Channel, Message and Metadata records of an MCAP file in file order,
    tolerating a file cut anywhere. Fills ``report`` (pass one to read it afterwards)."""
    path = Path(path)
    rep = report if report is not None else ScanReport(str(path))
    rep.path = str(path)
    rep.size_bytes = path.stat().st_size
    with open(path, 'rb') as f:
        if f.read(8) != MCAP_MAGIC:
            rep.problems.append('no MCAP magic at start')
            return
        rep.good_bytes = 8
        while True:
            hdr = f.read(9)
            if len(hdr) < 9:
                if hdr:
                    rep.problems.append('file ends inside a record header')
                return
            op, length = struct.unpack('<BQ', hdr)
            body = f.read(length)
            cut = len(body) < length
            if op == Opcode.CHUNK:
                if cut:
                    rep.partial_chunk = True
                    rep.problems.append(f'file ends inside a chunk at offset {rep.good_bytes}')
                try:
                    start, end, usize, crc, comp, roff, rlen = _parse_chunk_head(body)
                    rep.compression = rep.compression or comp
                    data = _decompress(comp, body[roff:roff + rlen], usize, cut)
                    if not cut and crc and zlib.crc32(data) != crc:
                        raise ValueError('chunk CRC mismatch')
                except Exception as exc:  # noqa: BLE001 - a bad chunk is skipped, reported
                    if not cut:
                        rep.bad_chunks += 1
                        rep.problems.append(f'chunk at {rep.good_bytes} skipped: {exc}')
                        rep.good_bytes = f.tell()
                        continue
                    return
                for rec in _inner_records(data, rep):
                    if isinstance(rec, Message):
                        rep.messages += 1
                        if cut:
                            rep.salvaged += 1
                    yield rec
                if cut:
                    return
                rep.chunks += 1
            elif cut:
                rep.problems.append(f'file ends inside a record (opcode {op:#x})')
                return
            elif op == Opcode.SCHEMA:
                yield _read(body, Schema)
            elif op == Opcode.CHANNEL:
                yield _read(body, Channel)
            elif op == Opcode.MESSAGE:
                rec = Message.read(ReadDataStream(io.BytesIO(body)), length)
                rep.messages += 1
                yield rec
            elif op == Opcode.METADATA:
                yield _read(body, Metadata)
            elif op == Opcode.DATA_END:
                rep.complete = True
                rep.good_bytes = f.tell()
                # the summary section follows; the footer is checked by is_complete_mcap
                rep.has_footer = is_complete_mcap(path)
                return
            elif op == Opcode.FOOTER:
                rep.complete = rep.has_footer = True
                return
            rep.good_bytes = f.tell()


def is_complete_mcap(path: str | os.PathLike) -> bool:
    """True if the file ends with a footer record and the closing magic."""
    path = Path(path)
    size = path.stat().st_size
    if size < 8 + 9 + 20 + 8:
        return False
    with open(path, 'rb') as f:
        f.seek(size - 8 - 29)
        tail = f.read()
    return tail[-8:] == MCAP_MAGIC and tail[0] == Opcode.FOOTER and \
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
            if fr.action == 'repaired':
                extra = (f' ({r.chunks} whole chunks, {r.salvaged} messages salvaged from a cut '
                         f'chunk, {r.bad_chunks} bad chunks skipped, '
                         f'{r.size_bytes - r.good_bytes} trailing bytes dropped)')
            lines.append(f'  {Path(fr.path).name}: {fr.action}, {fr.messages} messages{extra}')
        if self.metadata_written:
            lines.append('  metadata.yaml rewritten')
        return '\n'.join(lines)


def repair_mcap(path: str | os.PathLike, *, backup: bool = False,
                chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES) -> FileRepair:
    """Rewrite a damaged MCAP file whole (summary, indexes, footer); see module docstring."""
    path = Path(path)
    rep = ScanReport(str(path))
    tmp = path.with_name(path.name + '.repair-tmp')
    if os.path.lexists(tmp):
        os.unlink(tmp)   # our own leftover from an interrupted repair
    # compression of the first chunk decides the rewrite's compression
    records = scan_mcap(path, rep)
    out: McapFileWriter | None = None
    pending: list[Any] = []
    n = 0
    try:
        for rec in records:
            if out is None:
                pending.append(rec)
                if not isinstance(rec, Message) and len(pending) < 10000:
                    continue
                out = McapFileWriter(tmp, compression='zstd' if rep.compression == 'zstd'
                                     else 'none', fsync=True, library=LIBRARY)
                for p in pending:
                    n += _copy(out, p, chunk_size_bytes)
                pending = []
            else:
                n += _copy(out, rec, chunk_size_bytes)
        if out is None:
            out = McapFileWriter(tmp, compression='none', fsync=True, library=LIBRARY)
            for p in pending:
                n += _copy(out, p, chunk_size_bytes)
        out.close()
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


def _copy(out: McapFileWriter, rec: Any, chunk_size_bytes: int) -> int:
    if isinstance(rec, Schema):
        if rec.id not in out._schemas:
            out.add_schema(rec.id, rec.name, rec.encoding, rec.data)
    elif isinstance(rec, Channel):
        if rec.id not in out._channels:
            out.add_channel(rec.id, rec.schema_id, rec.topic, rec.message_encoding, rec.metadata)
    elif isinstance(rec, Metadata):
        if rec.name != 'rosbag2':   # stale serialized metadata: rewritten by repair_bag
            out.add_metadata(rec.name, rec.metadata)
    elif isinstance(rec, Message):
        out.add_message(rec.channel_id, rec.log_time, rec.publish_time, rec.data, rec.sequence)
        if out.chunk_bytes >= chunk_size_bytes:
            out.close_chunk()
        return 1
    return 0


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
    from mcap.reader import make_reader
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
    import time
    recent = [p.name for p in files
              if not is_complete_mcap(p) and time.time() - p.stat().st_mtime < 5.0]
    if recent and not force:
        raise RuntimeError(f'{bag_dir}: {", ".join(recent)} modified in the last 5 s: is it '
                           'still being recorded? (force=True / --force to repair anyway)')
    result = RepairReport(str(bag_dir))
    for p in files:
        if is_complete_mcap(p):
            rep = ScanReport(str(p), complete=True, has_footer=True, size_bytes=p.stat().st_size)
            from mcap.reader import make_reader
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
