"""Loading a recorded experiment: a rosbag2 bag as numpy columns (:class:`BagData`).

Pure (no rclpy). Reads any bag :class:`mr_actuator_ros.bag.reader.BagReader` opens (ours,
rosbag2's, ``rosbags``'), MCAP or sqlite3. Topics (docs/interfaces.md):

  /joint_states                         joint1, joint2 effort = load cell (N*m); velocities rad/s
  /mr_arm/ground_truth/effort           true joint torques and clutch torques T_c (N*m)
  /mr_arm/<joint>/torque_setpoint       Float64 desired joint torque (N*m), unstamped
  /mr_arm/clutch/<c>/field              MagneticField, z = B (T)
  /mr_arm/clutch/<c>/current_command    Float64 (A)
  /mr_arm/clutch/<c>/controller_state   JointState as a named array (torque_estimate, v_hat,
                                        alpha_i ... in ``position``)
  /diagnostics                          torque_controller loops report key ``mode``

Time base (the alignment rule is in :mod:`.alignment`):

- **simulated time** (a lockstep run: the bag has ``/mr_arm/<joint>/torque_setpoint_stamped``):
  every stamped message is placed at its header stamp, and the desired torque is the stamped
  setpoint stream. All those stamps come from one simulated clock, exact to the step, so the
  bag's samples pair up exactly as the offline runner's (the Float64 topics keep their log
  times). Otherwise:
- every time is the bag's **log time** (receive time, int ns). The setpoints are unstamped, and the
  header stamps of the other topics come from other clocks; log time is the one clock all share.
  The package's recorder logs each message at its DDS reception time (message info
  ``received_timestamp``), so log times of different topics are comparable to ~0.1 ms even when
  the recorder takes messages in batches.
- ``t0`` = log time of the first torque setpoint (either joint): the start of the reference.

Experiment identity: ``metadata.yaml`` ``rosbag2_bagfile_information.custom_data`` keys
``scenario`` and ``controller``; else the ``mode`` the torque_controller loops report in
/diagnostics; else the caller's options.
"""
from __future__ import annotations

import json
import math
import os
import struct
from dataclasses import dataclass, field

import numpy as np

from .. import cdr, interface
from ..bag.reader import BagMessage, BagReader
from ..model import CLUTCHES, JOINTS

JOINT_STATES = '/joint_states'
TRUTH = '/mr_arm/ground_truth/effort'
# the combined layout (interface.py, since 2026-12-16): one message per direction per step
SENSORS = '/' + interface.SENSORS
COMMANDS = '/' + interface.CURRENT_COMMAND
STATES = '/' + interface.CONTROLLER_STATE
SETPOINTS = '/' + interface.TORQUE_SETPOINT
SIM_TIME_MAX_NS = 10 ** 17   # stamps below this (3 years from 0) are simulated time
DIAGNOSTICS = '/diagnostics'
DIAG_ERROR = 2                       # diagnostic_msgs/DiagnosticStatus.ERROR
STATE_NAMES_FIXED = ('torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat')


# The recorder's log time may trail the publisher's stamp by this much (p99, ms) before a bag's
# figures are flagged: at 1 kHz a 5 ms misalignment of a 6 N*m, 5 Hz sine is ~0.9 N*m of error.
LOG_LAG_WARN_MS = 5.0


def setpoint_topic(joint: str, ns: str = '') -> str:
    return f'{ns}/mr_arm/{joint}/torque_setpoint'


def stamped_setpoint_topic(joint: str, ns: str = '') -> str:
    return f'{ns}/mr_arm/{joint}/torque_setpoint_stamped'


def field_topic(clutch: str, ns: str = '') -> str:
    return f'{ns}/mr_arm/clutch/{clutch}/field'


def current_topic(clutch: str, ns: str = '') -> str:
    return f'{ns}/mr_arm/clutch/{clutch}/current_command'


def state_topic(clutch: str, ns: str = '') -> str:
    return f'{ns}/mr_arm/clutch/{clutch}/controller_state'


# the topics of one arm (either layout), without its namespace: what marks an arm in a bag
ARM_TOPICS = (JOINT_STATES, TRUTH, SENSORS, COMMANDS, STATES, SETPOINTS,
              *(f(j) for j in JOINTS for f in (setpoint_topic, stamped_setpoint_topic)),
              *(f(c) for c in CLUTCHES for f in (field_topic, current_topic, state_topic)))


def arm_namespaces(topics) -> list[str]:
    """The namespaces of the arms whose topics are among ``topics`` ('' = the root), sorted: an
    arm launched under ``<push_ros_namespace namespace="arm2"/>`` records /arm2/joint_states..."""
    found = set()
    for t in topics:
        for suffix in ARM_TOPICS:
            if t.endswith(suffix) and (t == suffix or t[:-len(suffix)].startswith('/')):
                found.add(t[:-len(suffix)])
    return sorted(found)


def pick_namespace(path, topics, namespace: str | None) -> str:
    """The arm to analyse: ``namespace`` ('/arm2' or 'arm2'; '' or '/' = the root) if the bag
    holds it, else the bag's only arm; AnalysisError naming the choices otherwise."""
    found = arm_namespaces(topics)
    if namespace is not None:
        ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
        if ns not in found:
            raise AnalysisError(f'{path}: no arm in namespace {ns or "/"!r} (the bag holds: '
                                f'{", ".join(repr(n or "/") for n in found) or "none"})')
        return ns
    if len(found) > 1:
        raise AnalysisError(f'{path}: the bag holds {len(found)} arms, in namespaces '
                            f'{", ".join(repr(n or "/") for n in found)}: name one (--namespace)')
    return found[0] if found else ''


def truth_name(clutch: str) -> str:
    """Name of a clutch's torque in /mr_arm/ground_truth/effort."""
    return f'{clutch}_clutch'


_UNCALIBRATED = {'source': 'none', 'file': None, 'sha256': None, 'fit_residual_nm': {}}


class AnalysisError(ValueError):
    """The bag lacks what an analysis needs; the message says what."""


@dataclass
class Scalar:
    """A scalar stream: log times (int64 ns), values (float64) and, for stamped messages
    (MagneticField), the header stamps (int64 ns; None for Float64)."""
    t_ns: np.ndarray
    value: np.ndarray
    stamp_ns: np.ndarray | None = None


@dataclass
class Named:
    """A named-array stream (JointState): log times (N,) and per-field (N, len(names)) arrays
    (NaN where a message lacks a name or a field)."""
    t_ns: np.ndarray
    names: tuple
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    stamp_ns: np.ndarray | None = None   # header stamps, int64 ns

    def col(self, name: str, kind: str = 'effort') -> np.ndarray:
        if name not in self.names:
            raise AnalysisError(f'no {name!r} in {self.names}')
        return getattr(self, kind)[:, self.names.index(name)]


@dataclass
class BagData:
    """A recorded experiment as numpy arrays (times are log times, int64 ns since the epoch)."""
    path: str
    custom_data: dict
    first_ns: int
    last_ns: int
    joint_states: Named | None = None
    truth: Named | None = None
    setpoints: dict = field(default_factory=dict)   # joint -> Scalar (N*m)
    fields: dict = field(default_factory=dict)      # clutch -> Scalar (T)
    currents: dict = field(default_factory=dict)    # clutch -> Scalar (A)
    states: dict = field(default_factory=dict)      # clutch -> Named (values in .position)
    modes: list = field(default_factory=list)       # 'mode' values seen in /diagnostics
    topic_counts: dict = field(default_factory=dict)
    log_lag_ms: np.ndarray | None = None            # log time - publish time per message, ms
                                                    # (float32)
    time_base: str = 'log'                          # 'log' | 'stamp' (simulated time, module doc)
    sim_diagnostics: dict | None = None             # arm_sim's last 'arm_sim: plant' key/values
    controller_diagnostics: dict = field(default_factory=dict)  # loop name -> last key/values
    diagnostics_errors: dict = field(default_factory=dict)      # status name -> ERROR reports
    undecodable: dict = field(default_factory=dict)  # topic -> messages skipped (no decoder read
                                                     # them)
    namespace: str = ''                             # the arm's ('' = root; '/arm2':
                                                    # /arm2/joint_states)

    def recording_timing(self) -> dict:
        """How late the recorder logged the messages (log time - the publisher's source
        timestamp), ms. The analysis aligns on log times, so a recorder that lagged behind
        (descheduled, overloaded) shifts signals against each other: a p99 above
        LOG_LAG_WARN_MS makes the figures of that bag suspect. None where the writer stored no
        publish times (publish time 0 or equal to the log time, as some writers do).
        ``recorder_lag_ok`` is None too in simulated time (``time_base`` 'stamp'): the analysis
        aligns on the header stamps there, so the recorder's lateness changes no figure."""
        lag = self.log_lag_ms
        if lag is None or not lag.size:
            return {'log_lag_p50_ms': None, 'log_lag_p99_ms': None, 'log_lag_max_ms': None,
                    'recorder_lag_ok': None}
        p99 = float(np.percentile(lag, 99))
        ok = None if self.time_base == 'stamp' else p99 <= LOG_LAG_WARN_MS
        return {'log_lag_p50_ms': float(np.median(lag)), 'log_lag_p99_ms': p99,
                'log_lag_max_ms': float(lag.max()), 'recorder_lag_ok': ok}

    @property
    def duration_s(self) -> float:
        """Log-time span of all messages in the bag, s."""
        return (self.last_ns - self.first_ns) * 1e-9

    @property
    def t0_ns(self) -> int:
        """Start of the reference: log time of the first torque setpoint (either joint)."""
        firsts = [int(s.t_ns[0]) for s in self.setpoints.values() if s.t_ns.size]
        if not firsts:
            ns = self.namespace
            raise AnalysisError(f'{self.path}: no torque setpoint recorded '
                                f'({", ".join(setpoint_topic(j, ns) for j in JOINTS)}, '
                                f'{ns}{SETPOINTS})')
        return min(firsts)

    @property
    def controller(self) -> str | None:
        """custom_data 'controller', else the single /diagnostics 'mode' ('mixed' if several)."""
        if self.custom_data.get('controller'):
            return str(self.custom_data['controller'])
        modes = sorted(set(self.modes))
        if len(modes) == 1:
            return modes[0]
        return 'mixed:' + '+'.join(modes) if modes else None

    @property
    def calibration(self) -> dict:
        """The curve the controller ran: {'source': 'file' | 'none' | 'unknown', 'file', 'sha256',
        'fit_residual_nm': {clutch: N*m}}, from custom_data (``mr_arm experiment``) or else the
        controller's recorded /diagnostics (any recording of the node)."""
        cd = self.custom_data
        if 'calibration' in cd:
            if not cd['calibration']:
                return dict(_UNCALIBRATED)
            try:
                resid = json.loads(cd.get('calibration_fit_residual_nm') or '{}')
            except ValueError:
                resid = {}
            return {'source': 'file', 'file': str(cd['calibration']),
                    'sha256': cd.get('calibration_sha256'), 'fit_residual_nm': resid}
        loops = {name.rsplit(' ', 1)[-1]: v for name, v in self.controller_diagnostics.items()
                 if name.startswith('torque_controller: loop ')}
        if not loops or any('calibration' not in v for v in loops.values()):
            return {**_UNCALIBRATED, 'source': 'unknown'}
        files = {v['calibration'] for v in loops.values()}
        if files == {'none (datasheet curve)'}:
            return dict(_UNCALIBRATED)
        resid = {}
        for c, v in loops.items():
            try:
                resid[c] = float(v.get('calibration_fit_residual_nm', 'nan'))
            except ValueError:
                resid[c] = math.nan
        return {'source': 'file', 'file': sorted(files)[0],
                'sha256': next((v.get('calibration_sha256') for v in loops.values()), None),
                'fit_residual_nm': resid}

    @property
    def scenario(self) -> str | None:
        return str(self.custom_data['scenario']) if self.custom_data.get('scenario') else None


# ------------------------------------------------------------------------------------- loading
def _columns(raws: list, layout):
    """Decode messages of one fixed layout at once: (stamps int64 ns (N,), {field: (N, n)
    float64}) where every message has the first one's length and the same bytes outside its
    stamp and double fields (names, frame, lengths, padding); None otherwise (the caller then
    parses message by message)."""
    first = raws[0]
    if len(first) < 12 or not first[1] & 1:             # little-endian CDR only
        return None
    try:
        fields, size, _ = layout(first)
    except (struct.error, IndexError, cdr.CdrError):
        return None
    n_msg, width = len(raws), len(first)
    if size != width or any(len(r) != width for r in raws):
        return None
    buf = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(n_msg, width)
    fixed = np.ones(width, dtype=bool)
    fixed[4:12] = False
    for off, n in fields.values():
        fixed[off:off + 8 * n] = False
    if not (buf[:, fixed] == buf[0, fixed]).all():
        return None
    stamps = buf[:, 4:8].copy().view('<i4')[:, 0].astype(np.int64) * 1_000_000_000 + \
        buf[:, 8:12].copy().view('<u4')[:, 0]
    cols = {name: buf[:, off:off + 8 * n].copy().view('<f8').reshape(n_msg, n)
            for name, (off, n) in fields.items()}
    return stamps, cols


def _sorted_by(t: np.ndarray, *arrays):
    """(t, arrays) in time order (stable); no copy when already in order (a bag read in file
    order nearly always is)."""
    if t.size < 2 or bool(np.all(t[1:] >= t[:-1])):
        return (t, *arrays)
    order = np.argsort(t, kind='stable')
    return (t[order], *(None if a is None else a[order] for a in arrays))


def _merge_named(parts: list) -> Named:
    """One Named from segments (names united in order of appearance, NaN where a segment lacks
    a name), sorted by time; each segment is released once copied (the peak stays near the
    result's size)."""
    if len(parts) == 1:                              # nothing to merge: sort in place
        p = parts.pop()
        t, st, pos, vel, eff = _sorted_by(p.t_ns, p.stamp_ns, p.position, p.velocity, p.effort)
        return Named(t, tuple(p.names), pos, vel, eff, stamp_ns=st)
    names = []
    for p in parts:
        names += [n for n in p.names if n not in names]
    total = sum(p.t_ns.size for p in parts)
    # np.empty: pages are touched only as each segment is copied in and released
    arrs = [np.empty((total, len(names))) for _ in range(3)]
    t = np.empty(total, dtype=np.int64)
    st = np.empty(total, dtype=np.int64)
    row = 0
    while parts:
        p = parts.pop(0)
        n = p.t_ns.size
        cols = [names.index(x) for x in p.names]
        same = cols == list(range(len(names)))
        for a, src in zip(arrs, (p.position, p.velocity, p.effort)):
            if same:
                a[row:row + n] = src
            else:
                a[row:row + n] = np.nan
                a[row:row + n, cols] = src
        t[row:row + n], st[row:row + n] = p.t_ns, p.stamp_ns
        row += n
        del p
    t, st, *arrs = _sorted_by(t, st, *arrs)
    return Named(t, tuple(names), *arrs, stamp_ns=st)


class _Rows:
    """Decoded column segments of one topic, copied into arrays allocated once for the topic's
    message count (from the bag's summary): the segments are not all held and then merged,
    which took twice the result's memory. A segment that does not fit (another layout, more
    rows than counted) is kept aside in ``overflow`` for the caller's merge."""

    def __init__(self, expected: int):
        self.expected = int(expected)
        self.arrays: list | None = None
        self.key = None
        self.row = 0
        self.overflow: list = []

    def add(self, key, arrays: tuple, segment) -> None:
        n = arrays[0].shape[0]
        if self.arrays is None and not self.overflow and n <= self.expected:
            # np.empty: pages are touched only as rows are copied in
            self.arrays = [np.empty((self.expected,) + a.shape[1:], a.dtype) for a in arrays]
            self.key = key
        fits = (self.arrays is not None and key == self.key and self.row + n <= self.expected
                and all(a.shape[1:] == d.shape[1:] for a, d in zip(arrays, self.arrays)))
        if not fits:
            self.overflow.append(segment)
            return
        for dst, src in zip(self.arrays, arrays):
            dst[self.row:self.row + n] = src
        self.row += n

    def filled(self) -> list | None:
        return None if self.arrays is None else [a[:self.row] for a in self.arrays]


class _NamedAcc:
    def __init__(self, expected: int = 0):
        self.bad = 0                       # messages neither the CDR readers nor the bag decoded
        self.t, self.rows, self.names, self.stamps = [], [], [], []
        self.index = {}
        self.raw_t, self.raw = [], []      # messages kept as bytes for the columnar decode
        self.segments = _Rows(expected)    # decoded column segments

    def add_raw(self, t_ns, data):
        self.raw_t.append(t_ns)
        self.raw.append(data)

    def flush(self, decode):
        """Decode what is kept as bytes into a column segment (memory bounded by the signals,
        not by the messages read)."""
        nm = self.decode_raw(decode)
        if nm is not None:
            self.segments.add(nm.names, (nm.t_ns, nm.stamp_ns, nm.position, nm.velocity,
                                         nm.effort), nm)

    def result(self, decode) -> Named | None:
        self.flush(decode)
        seg, self.segments = self.segments, _Rows(0)
        parts = seg.overflow
        filled = seg.filled()
        if filled is not None:
            t, st, pos, vel, eff = filled
            parts.insert(0, Named(t, tuple(seg.key), pos, vel, eff, stamp_ns=st))
        if self.t:
            parts.append(self.build())
        return _merge_named(parts) if parts else None

    def decode_raw(self, decode):
        """The kept messages as columns when they share one layout, else one by one
        (``decode``: the bag's decoder, for what the CDR readers cannot parse)."""
        if not self.raw:
            return None
        cols = _columns(self.raw, cdr.joint_state_layout)
        if cols is not None and not self.t:
            names = cdr.joint_state(self.raw[0])[1]
            stamps, c = cols
            k = len(names)
            arrs = []
            for kind in ('position', 'velocity', 'effort'):
                a = np.full((len(self.raw), k), np.nan)
                m = min(k, c[kind].shape[1])
                a[:, :m] = c[kind][:, :m]
                arrs.append(a)
            t = np.asarray(self.raw_t, dtype=np.int64)
            order = np.argsort(t, kind='stable')
            self.raw, self.raw_t = [], []
            return Named(t[order], tuple(names), *(a[order] for a in arrs),
                         stamp_ns=stamps[order])
        for t, data in zip(self.raw_t, self.raw):
            try:
                _, names, pos, vel, eff = cdr.joint_state(data)
                stamp = cdr.stamp_ns(data)
            except cdr.CdrError:
                try:
                    msg = decode(data)
                    names, pos, vel, eff = (list(msg.name), list(msg.position),
                                            list(msg.velocity), list(msg.effort))
                    stamp = _msg_stamp_ns(msg)
                except Exception:  # noqa: BLE001 - any decoder failure: skip and count
                    self.bad += 1
                    continue
            self.add(t, stamp, names, pos, vel, eff)
        self.raw, self.raw_t = [], []
        return None

    def add(self, t_ns, stamp_ns, names, pos, vel, eff):
        for n in names:
            if n not in self.index:
                self.index[n] = len(self.names)
                self.names.append(n)
        self.t.append(t_ns)
        self.stamps.append(stamp_ns)
        self.rows.append(([self.index[n] for n in names], pos, vel, eff))

    def build(self) -> Named:
        k = len(self.names)
        arrs = [np.full((len(self.t), k), np.nan) for _ in range(3)]
        for r, (idx, *vals) in enumerate(self.rows):
            for a, v in zip(arrs, vals):
                m = min(len(idx), len(v))
                if m:
                    a[r, idx[:m]] = v[:m]
        order = np.argsort(np.asarray(self.t, dtype=np.int64), kind='stable')
        return Named(np.asarray(self.t, dtype=np.int64)[order], tuple(self.names),
                     *(a[order] for a in arrs),
                     stamp_ns=np.asarray(self.stamps, dtype=np.int64)[order])


FLUSH_MESSAGES = 100_000      # messages read between two decodes into columns


def _scalar_result(rows: _Rows) -> Scalar | None:
    """The Scalar of a topic's segments (see :class:`_Rows`), sorted by time."""
    parts = rows.overflow
    filled = rows.filled()
    if filled is not None:
        t, v, *st = filled
        parts.insert(0, Scalar(t, v, st[0] if st else None))
    if not parts:
        return None
    if len(parts) == 1:
        p = parts.pop()
        t, v, st = _sorted_by(p.t_ns, p.value, p.stamp_ns)
        return Scalar(t, v, st)
    return _concat_scalars(parts)


def _concat_scalars(parts: list) -> Scalar:
    t = np.concatenate([p.t_ns for p in parts])
    v = np.concatenate([p.value for p in parts])
    st = np.concatenate([p.stamp_ns for p in parts]) \
        if all(p.stamp_ns is not None for p in parts) else None
    parts.clear()
    t, v, st = _sorted_by(t, v, st)
    return Scalar(t, v, st)


def _float64_series(t_ns: list, raws: list, decode, skip=lambda: None) -> Scalar:
    """Float64 messages (log times, CDR bytes) as a Scalar: columnar where all are plain 12-byte
    little-endian CDR, else one by one (``decode``: the bag's decoder for the rest; a message
    neither reads is dropped and ``skip()`` called)."""
    t = np.asarray(t_ns, dtype=np.int64)
    if all(len(r) == 12 and r[1] & 1 for r in raws):
        v = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(-1, 12)[:, 4:].copy() \
            .view('<f8')[:, 0]
    else:
        v = np.empty(len(raws))
        ok = np.ones(len(raws), dtype=bool)
        for i, r in enumerate(raws):
            try:
                v[i] = cdr.float64(r)
            except cdr.CdrError:
                try:
                    v[i] = float(decode(r).data)
                except Exception:  # noqa: BLE001 - any decoder failure: skip and count
                    ok[i] = False
                    skip()
        t, v = t[ok], v[ok]
    t, v = _sorted_by(t, v)
    return Scalar(t, v)


def _field_series(t_ns: list, raws: list, decode, skip=lambda: None) -> Scalar:
    """MagneticField messages (log times, CDR bytes) as a Scalar of z with stamps."""
    t = np.asarray(t_ns, dtype=np.int64)
    cols = _columns(raws, cdr.magnetic_field_layout)
    if cols is not None:
        stamps, c = cols
        z = c['z'][:, 0]
    else:
        z, stamps = np.empty(len(raws)), np.empty(len(raws), dtype=np.int64)
        ok = np.ones(len(raws), dtype=bool)
        for i, r in enumerate(raws):
            try:
                z[i], stamps[i] = cdr.magnetic_field(r)[3], cdr.stamp_ns(r)
            except cdr.CdrError:
                try:
                    msg = decode(r)
                    z[i], stamps[i] = float(msg.magnetic_field.z), _msg_stamp_ns(msg)
                except Exception:  # noqa: BLE001 - any decoder failure: skip and count
                    ok[i] = False
                    skip()
        t, z, stamps = t[ok], z[ok], stamps[ok]
    t, z, stamps = _sorted_by(t, z, stamps)
    return Scalar(t, z, stamps)


def _msg_stamp_ns(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


class _ScalarAcc:
    """A scalar topic's messages (field, setpoint, current): log times and CDR bytes, decoded
    by ``series`` into column segments at each flush."""

    def __init__(self, expected: int, series):
        self.t: list[int] = []
        self.raw: list[bytes] = []
        self.rows = _Rows(expected)
        self.series = series

    def add(self, t: int, data: bytes) -> None:
        self.t.append(t)
        self.raw.append(data)

    def flush(self, decode, skip) -> None:
        if self.raw:
            sc = self.series(self.t, self.raw, decode, skip)
            cols = (sc.t_ns, sc.value) if sc.stamp_ns is None else \
                (sc.t_ns, sc.value, sc.stamp_ns)
            self.rows.add(len(cols), cols, sc)
            self.t.clear()
            self.raw.clear()

    def result(self):
        return _scalar_result(self.rows)


class _DiagnosticsAcc:
    """/diagnostics: arm_sim's newest plant status, the controller's last status per loop and
    every mode it reported, and the ERROR statuses counted by name."""

    def __init__(self):
        self.modes: list[str] = []
        self.ctl: dict[str, dict] = {}
        self.errors: dict[str, int] = {}
        self.sim: dict | None = None
        self._sim_t = None

    def add(self, msg, t: int) -> None:
        for st in msg.status:
            name = str(st.name)
            if name == 'arm_sim: plant' and (self._sim_t is None or t >= self._sim_t):
                self.sim, self._sim_t = {kv.key: kv.value for kv in st.values}, t
            level = st.level[0] if isinstance(st.level, (bytes, bytearray)) else int(st.level)
            if level == DIAG_ERROR:
                self.errors[name] = self.errors.get(name, 0) + 1
            if not name.startswith('torque_controller'):
                continue
            self.ctl[name] = {kv.key: kv.value for kv in st.values}
            self.modes += [str(kv.value) for kv in st.values if kv.key == 'mode']


class _BagPass:
    """One pass over a bag's messages: an accumulator per package topic of the namespace
    ``ns``, the log-time lags, the time span, the per-topic counts and what did not decode."""

    def __init__(self, reader: BagReader, ns: str, expected: dict):
        self.reader, self.ns = reader, ns
        self.diagnostics = ns + DIAGNOSTICS if ns + DIAGNOSTICS in expected else DIAGNOSTICS
        self.js = _NamedAcc(expected.get(ns + JOINT_STATES, 0))
        self.truth = _NamedAcc(expected.get(ns + TRUTH, 0))
        self.states = {c: _NamedAcc(expected.get(state_topic(c, ns), 0)) for c in CLUTCHES}
        self.stamped = {j: _NamedAcc(expected.get(stamped_setpoint_topic(j, ns), 0))
                        for j in JOINTS}
        self.combined = {t: _NamedAcc(expected.get(ns + t, 0))
                         for t in (SENSORS, COMMANDS, STATES, SETPOINTS)}
        self.named = {ns + JOINT_STATES: self.js, ns + TRUTH: self.truth,
                      **{state_topic(c, ns): self.states[c] for c in CLUTCHES},
                      **{stamped_setpoint_topic(j, ns): self.stamped[j] for j in JOINTS},
                      **{ns + t: acc for t, acc in self.combined.items()}}
        scalar_topics = [(field_topic(c, ns), _field_series) for c in CLUTCHES] + \
            [(setpoint_topic(j, ns), _float64_series) for j in JOINTS] + \
            [(current_topic(c, ns), _float64_series) for c in CLUTCHES]
        self.scalars = {t: _ScalarAcc(expected.get(t, 0), series) for t, series in scalar_topics}
        self.diag = _DiagnosticsAcc()
        self.undecodable: dict[str, int] = {}
        self.lags, self.lag_parts = [], []   # log time - publish time, ns; then segments in ms
        self.first = self.last = None
        self.counts: dict[str, int] = {}
        self.sample = {}                     # a message per topic: its type for the decoder
        self.n_read = 0

    def decoder(self, topic):
        return lambda raw: self.reader.decode(BagMessage(*self.sample[topic][:4], raw))

    def skipper(self, topic):
        def skip():
            self.undecodable[topic] = self.undecodable.get(topic, 0) + 1
        return skip

    def flush(self) -> None:
        """Kept bytes -> column segments, every FLUSH_MESSAGES messages and at the end."""
        if self.lags:                  # a Python int per message would cost ~36 B: float32 ms
            self.lag_parts.append(
                (np.asarray(self.lags, dtype=np.float64) * 1e-6).astype(np.float32))
            self.lags.clear()
        for topic, acc in self.named.items():
            acc.flush(self.decoder(topic))
        for topic, acc in self.scalars.items():
            acc.flush(self.decoder(topic), self.skipper(topic))

    def add(self, msg_tuple) -> None:
        """One raw message (topic, schema, log time, publish time, data, ...)."""
        topic, _, t, pub, data, _ = msg_tuple
        self.n_read += 1
        if self.n_read % FLUSH_MESSAGES == 0:
            self.flush()
        if pub and pub != t and not topic.endswith('robot_description'):
            self.lags.append(t - pub)       # (a latched URDF is taken whenever the recorder joins)
        if self.first is None:
            self.first = self.last = t
        elif t < self.first:
            self.first = t
        elif t > self.last:
            self.last = t
        if topic not in self.counts:
            self.counts[topic] = 0
            self.sample[topic] = msg_tuple
        self.counts[topic] += 1
        acc = self.named.get(topic)
        if acc is not None:
            acc.add_raw(t, data)
            return
        acc = self.scalars.get(topic)
        if acc is not None:
            acc.add(t, data)
        elif topic == self.diagnostics:
            try:
                msg = self.reader.decode(BagMessage(*msg_tuple))
            except Exception:  # noqa: BLE001 - any decoder failure: skip and count
                self.skipper(topic)()
                return
            self.diag.add(msg, t)

    def result(self, path, custom: dict) -> BagData:
        """The pass's series as BagData (after the last add)."""
        if self.first is None:
            raise AnalysisError(f'{path}: the bag holds no messages')
        self.flush()
        ns, diag = self.ns, self.diag
        data = BagData(str(path), custom, int(self.first), int(self.last),
                       topic_counts=self.counts, modes=diag.modes, sim_diagnostics=diag.sim,
                       controller_diagnostics=diag.ctl, diagnostics_errors=diag.errors,
                       log_lag_ms=np.concatenate(self.lag_parts) if self.lag_parts
                       else np.empty(0))
        data.namespace = ns
        data.joint_states = self.js.result(self.decoder(ns + JOINT_STATES))
        data.truth = self.truth.result(self.decoder(ns + TRUTH))
        results = {t: a.result(self.decoder(ns + t)) for t, a in self.combined.items()}
        concat = {topic[len(ns):]: r for topic, acc in self.scalars.items()
                  if (r := acc.result()) is not None}
        data.setpoints = {j: concat[setpoint_topic(j)] for j in JOINTS
                          if setpoint_topic(j) in concat}
        data.fields = {c: concat[field_topic(c)] for c in CLUTCHES if field_topic(c) in concat}
        data.currents = {c: concat[current_topic(c)] for c in CLUTCHES
                         if current_topic(c) in concat}
        data.states = {c: n for c, a in self.states.items()
                       if (n := a.result(self.decoder(state_topic(c, ns)))) is not None}
        stamped = self._stamped_setpoints()
        stamped.update(_combined_layout(data, results))
        for topic, acc in self.named.items():
            if acc.bad:
                self.undecodable[topic] = self.undecodable.get(topic, 0) + acc.bad
        data.undecodable = self.undecodable
        if stamped:
            _to_stamp_time(data, stamped)
        return data

    def _stamped_setpoints(self) -> dict:
        """Per-joint stamped setpoints (JointState effort) by header stamp: joint -> Scalar."""
        stamped = {}
        for j, acc in self.stamped.items():
            sp = acc.result(self.decoder(stamped_setpoint_topic(j, self.ns)))
            if sp is not None and j in sp.names:
                v = sp.col(j, 'effort')
                ok = np.isfinite(v)
                t, v = _sorted_by(sp.stamp_ns[ok], v[ok])
                stamped[j] = Scalar(t, v)
        return stamped


def load_bag(path: str | os.PathLike, namespace: str | None = None) -> BagData:
    """Read the package's topics of a bag into :class:`BagData` (one pass over the messages).

    ``namespace``: the arm's (:func:`pick_namespace`: needed only when the bag holds several).
    JointState, MagneticField and Float64 are read from their CDR bytes with
    :mod:`mr_actuator_ros.cdr` (checked against rclpy's serializer); a message those helpers cannot
    parse is decoded with the bag's own schema (``BagReader.decode``). /diagnostics is decoded.
    """
    reader = BagReader(path)
    custom = dict((reader.metadata or {}).get('custom_data') or {})
    expected = {n: t.message_count for n, t in reader.topics.items()}
    bag_pass = _BagPass(reader, pick_namespace(path, expected, namespace), expected)
    # file order (each series is sorted by time): no heap merge of the chunks
    for msg_tuple in reader.raw_messages():
        bag_pass.add(msg_tuple)
    return bag_pass.result(path, custom)


def _combined_layout(data: BagData, r: dict) -> dict:
    """The combined messages (interface.py) into the per-clutch and per-joint series the
    analysis reads, as the per-topic layout gave them; returns the stamped setpoints (joint ->
    Scalar) of a lockstep run."""
    sn = r[SENSORS]
    if sn is not None:
        pos = sn.position
        col = {n: i for i, n in enumerate(sn.names)}

        def c(name):
            return pos[:, col[name]] if name in col else np.full(sn.t_ns.size, np.nan)
        for k in CLUTCHES:
            data.fields[k] = Scalar(sn.t_ns, c(f'{k}_field'), sn.stamp_ns)
        nan = np.full(sn.t_ns.size, np.nan)
        data.joint_states = Named(
            sn.t_ns, ('joint1', 'joint2', 'motor'),
            np.column_stack([c('joint1_position'), c('joint2_position'), c('motor_position')]),
            np.column_stack([c('joint1_velocity'), c('joint2_velocity'), c('motor_velocity')]),
            np.column_stack([c('joint1_load_cell'), c('joint2_load_cell'), nan]),
            stamp_ns=sn.stamp_ns)
    cm = r[COMMANDS]
    if cm is not None:
        for k in CLUTCHES:
            if k in cm.names:
                v = cm.col(k, 'effort')
                ok = np.isfinite(v)
                data.currents[k] = Scalar(cm.t_ns[ok], v[ok])
    st = r[STATES]
    if st is not None:
        for k in CLUTCHES:
            idx = [i for i, n in enumerate(st.names) if n.startswith(k + '/')]
            if idx:
                vals = st.position[:, idx]
                nan = np.full_like(vals, np.nan)
                data.states[k] = Named(st.t_ns, tuple(st.names[i][len(k) + 1:] for i in idx),
                                       vals, nan, nan.copy(), stamp_ns=st.stamp_ns)
    sp = r[SETPOINTS]
    stamped = {}
    if sp is not None:
        sim_time = sp.stamp_ns.size and int(sp.stamp_ns.max()) < SIM_TIME_MAX_NS
        for j in JOINTS:
            if j not in sp.names:
                continue
            v = sp.col(j, 'effort')
            ok = np.isfinite(v)
            if sim_time:
                t, v = _sorted_by(sp.stamp_ns[ok], v[ok])
                stamped[j] = Scalar(t, v)
            else:
                data.setpoints[j] = Scalar(sp.t_ns[ok], v[ok])
    return stamped


def _to_stamp_time(data: BagData, stamped: dict) -> None:
    """Simulated time (module doc): stamped messages at their header stamps, the stamped
    setpoints as the desired torque."""
    data.time_base = 'stamp'
    data.setpoints = stamped
    for nm in [data.joint_states, data.truth, *data.states.values()]:
        if nm is None:
            continue
        nm.stamp_ns, nm.position, nm.velocity, nm.effort = _sorted_by(
            nm.stamp_ns, nm.position, nm.velocity, nm.effort)
        nm.t_ns = nm.stamp_ns
    for sc in data.fields.values():
        sc.stamp_ns, sc.value = _sorted_by(sc.stamp_ns, sc.value)
        sc.t_ns = sc.stamp_ns
