"""Reading and writing the few fields the 1 kHz nodes need straight in serialized CDR bytes.

The controller and simulator subscribe with ``raw=True`` (rclpy hands the callback ``bytes``)
and publish ``bytes`` (rclpy's ``publish`` takes them as the serialized message): at 1 kHz per
topic, building and converting a Python message object per sample costs more than the control
law. These helpers decode XCDR1 little/big-endian layouts of the ROS 2 messages used, and patch a
message serialized once (:class:`Template`: its stamp and fixed-length double fields) (pure
Python, no rclpy); test/test_cdr.py checks both against rclpy's own serializer.

Any process on the domain can publish any bytes: every reader raises :class:`CdrError` (a
ValueError naming what is wrong) on a payload it cannot parse -- empty, truncated, a length
beyond the buffer, a name that is not UTF-8 -- and nothing else.
"""
from __future__ import annotations

import struct

_HEADER = struct.Struct('<iI')  # builtin_interfaces/Time: int32 sec, uint32 nanosec


class CdrError(ValueError):
    """A payload that is not a well-formed serialized message of the expected type."""


def _endian(buf: bytes) -> str:
    # Encapsulation: 0x00 0x01 = CDR_LE, 0x00 0x00 = CDR_BE (the 2nd byte's low bit).
    if len(buf) < 4 or buf[0] != 0 or buf[1] > 1:
        raise CdrError(f'not a CDR payload ({len(buf)} bytes, encapsulation {bytes(buf[:4])!r})')
    return '<' if buf[1] & 1 else '>'


def _guard(fn):
    """Turn every parse failure of a reader into CdrError."""
    import functools

    @functools.wraps(fn)
    def reader(buf, *args):
        try:
            return fn(buf, *args)
        except CdrError:
            raise
        except (struct.error, IndexError, UnicodeDecodeError, TypeError, OverflowError) as e:
            raise CdrError(f'{fn.__name__}: malformed payload of {len(buf)} bytes: {e}') from None
    return reader


def _skip_header(buf: bytes, e: str) -> tuple[float, int]:
    """Return (stamp_s, offset after std_msgs/Header) for a message starting with a Header."""
    sec, nsec = struct.unpack_from(e + 'iI', buf, 4)
    (slen,) = struct.unpack_from(e + 'I', buf, 12)
    if slen < 1 or 16 + slen > len(buf):
        raise CdrError(f'a frame_id of {slen} bytes in a {len(buf)}-byte payload')
    return sec + nsec * 1e-9, 16 + slen


def _align(off: int, n: int) -> int:
    # CDR alignment is relative to the start of the payload (after the 4-byte encapsulation).
    rel = off - 4
    return off + (-rel) % n


_CDR_LE = b'\x00\x01\x00\x00'
_F64_LE = struct.Struct('<d')


def float64_bytes(value: float) -> bytes:
    """std_msgs/Float64 serialized (CDR little-endian)."""
    return _CDR_LE + _F64_LE.pack(value)


def _pad(off: int, n: int, pads: list) -> int:
    """_align, recording the padding bytes skipped (start, end) in ``pads``."""
    end = _align(off, n)
    if end > off:
        pads.append((off, end))
    return end


def magnetic_field_layout(buf: bytes) -> tuple[dict, int, list]:
    """Layout of a serialized MagneticField: ({'z': (offset, 1)}, size, padding ranges)."""
    e = _endian(buf)
    _, off = _skip_header(buf, e)
    pads = []
    off = _pad(off, 8, pads)
    return {'z': (off + 16, 1)}, off + 24 + 72, pads


def joint_state_layout(buf: bytes) -> tuple[dict, int, list]:
    """Layout of a serialized JointState: ({'position'|'velocity'|'effort': (offset of element
    0, length)}, size, padding ranges)."""
    e = _endian(buf)
    _, off = _skip_header(buf, e)
    pads = []
    off = _pad(off, 4, pads)
    (count,) = struct.unpack_from(e + 'I', buf, off)
    off += 4
    for _ in range(count):
        off = _pad(off, 4, pads)
        (slen,) = struct.unpack_from(e + 'I', buf, off)
        off += 4 + slen
    out = {}
    for field in ('position', 'velocity', 'effort'):
        off = _pad(off, 4, pads)
        (n,) = struct.unpack_from(e + 'I', buf, off)
        off += 4
        if n:
            off = _pad(off, 8, pads)
        out[field] = (off, n)
        off += 8 * n
    return out, off, pads


def header_only_layout(buf: bytes) -> tuple[dict, int, list]:
    """Layout of a message that is one builtin_interfaces/Time (rosgraph_msgs/Clock)."""
    return {}, 12, []


class Template:
    """A message serialized once (``buf``: its bytes, e.g. from rclpy's ``serialize_message``),
    published again with a new header stamp and new values of fixed-length double fields.
    ``layout`` = (fields: name -> (offset, length), size, padding ranges), from the ``*_layout``
    helpers: the template is cut to ``size`` and its padding zeroed (rclpy's serializer leaves
    whatever was in its buffer there, and can hand back trailing bytes past the message).
    ``fill`` patches in place and returns the bytes to publish; a value is a float or a
    sequence of floats."""

    def __init__(self, buf: bytes, layout: tuple):
        fields, size, pads = layout
        self.buf = bytearray(buf[:size])
        for start, end in pads:
            self.buf[start:end] = bytes(end - start)
        e = _endian(buf)
        self._stamp = struct.Struct(e + 'iI')
        self._fields = {name: (off, struct.Struct(e + f'{n}d'))
                        for name, (off, n) in fields.items()}

    def fill(self, stamp_ns: int, **values) -> bytes:
        buf = self.buf
        sec, nsec = divmod(stamp_ns, 1_000_000_000)
        self._stamp.pack_into(buf, 4, sec, nsec)
        fields = self._fields
        for name, v in values.items():
            off, st = fields[name]
            if isinstance(v, float):
                st.pack_into(buf, off, v)
            else:
                st.pack_into(buf, off, *v)
        return bytes(buf)


@_guard
def stamp_ns(buf: bytes) -> int:
    """Header stamp of a message that starts with std_msgs/Header, int ns (exact)."""
    sec, nsec = struct.unpack_from(_endian(buf) + 'iI', buf, 4)
    return sec * 1_000_000_000 + nsec


@_guard
def float64(buf: bytes) -> float:
    """std_msgs/Float64 -> data."""
    return struct.unpack_from(_endian(buf) + 'd', buf, 4)[0]


@_guard
def magnetic_field(buf: bytes) -> tuple[float, float, float, float]:
    """sensor_msgs/MagneticField -> (stamp_s, x_t, y_t, z_t)."""
    e = _endian(buf)
    stamp, off = _skip_header(buf, e)
    off = _align(off, 8)
    x, y, z = struct.unpack_from(e + 'ddd', buf, off)
    return stamp, x, y, z


def _double_seq(buf: bytes, off: int, e: str) -> tuple[tuple[float, ...], int]:
    off = _align(off, 4)
    (n,) = struct.unpack_from(e + 'I', buf, off)
    off += 4
    if n == 0:
        return (), off
    if 8 * n > len(buf):
        raise CdrError(f'a sequence of {n} doubles in a {len(buf)}-byte payload')
    off = _align(off, 8)
    vals = struct.unpack_from(e + f'{n}d', buf, off)
    return vals, off + 8 * n


@_guard
def joint_state(buf: bytes) -> tuple[float, list[str], tuple, tuple, tuple]:
    """sensor_msgs/JointState -> (stamp_s, names, positions, velocities, efforts)."""
    e = _endian(buf)
    stamp, off = _skip_header(buf, e)
    off = _align(off, 4)
    (count,) = struct.unpack_from(e + 'I', buf, off)
    off += 4
    if 4 * count > len(buf):
        raise CdrError(f'{count} names in a {len(buf)}-byte payload')
    names = []
    for _ in range(count):
        off = _align(off, 4)
        (slen,) = struct.unpack_from(e + 'I', buf, off)
        off += 4
        if slen < 1 or off + slen > len(buf):
            raise CdrError(f'a name of {slen} bytes at offset {off} of a {len(buf)}-byte payload')
        names.append(bytes(buf[off:off + slen - 1]).decode())
        off += slen
    pos, off = _double_seq(buf, off, e)
    vel, off = _double_seq(buf, off, e)
    eff, off = _double_seq(buf, off, e)
    return stamp, names, pos, vel, eff


class NamedReader:
    """A JointState reader that maps entries by name: ``read(raw)`` -> (stamp_ns, {name: index},
    position, velocity, effort), fast when ``raw`` has the layout of the last message read (the
    same bytes outside its stamp and doubles: only those are unpacked), else a full parse.
    CdrError on a malformed payload."""

    def __init__(self):
        self._size = -1
        self._gaps = ()          # (start, bytes) of every stretch outside the stamp and doubles
        self._structs = ()
        self._index = {}
        self._checked = None     # the index named_efforts last found valid

    def named_efforts(self, raw: bytes, allowed) -> tuple:
        """(stamp_ns, {name: index}, effort) of a JointState naming some of ``allowed``, one
        effort each (a command or setpoint array); CdrError naming what is wrong otherwise."""
        stamp, index, _, _, effort = self.read(raw)
        if index is not self._checked:
            if len(effort) != len(index) or not index or any(n not in allowed for n in index):
                raise CdrError(f'names {sorted(index)} / {len(effort)} efforts: expected some of '
                               f'{list(allowed)}, one effort each')
            self._checked = index
        return stamp, index, effort

    def read(self, raw: bytes):
        if len(raw) == self._size and type(raw) is bytes:
            for a, b in self._gaps:
                if not raw.startswith(b, a):
                    break
            else:                            # the layout of the last message: unpack only
                sec, nsec = _HEADER.unpack_from(raw, 4)
                return (sec * 1_000_000_000 + nsec, self._index,
                        *[st.unpack_from(raw, off) if st else () for off, st in self._structs])
        stamp, names, pos, vel, eff = joint_state(raw)
        ns = stamp_ns(raw)
        index = {n: i for i, n in enumerate(names)}
        if len(index) != len(names):
            raise CdrError(f'duplicate names {names}')
        self._size = -1
        if raw[1] & 1:                       # little-endian: remember the layout
            fields, size, _ = joint_state_layout(raw)
            offs = [fields[f] for f in ('position', 'velocity', 'effort')]
            if size <= len(raw):            # serializers may pad past the message's end
                gaps, start = [], 12
                for off, n in offs:
                    gaps.append((start, bytes(raw[start:off])))
                    start = off + 8 * n
                gaps.append((start, bytes(raw[start:size])))
                self._gaps = tuple(g for g in gaps if g[1])
                self._structs = [(o, struct.Struct(f'<{n}d') if n else None) for o, n in offs]
                self._size = len(raw)
        self._index = index
        return ns, index, pos, vel, eff
