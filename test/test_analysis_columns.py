"""The bag analysis decodes a topic's messages as columns when they share one layout, and one by
one otherwise: both give the same arrays (values, names, stamps, order), whatever the padding
bytes, the names or the lengths of the messages."""
import math

import numpy as np
import pytest

from mr_actuator_ros import cdr
from mr_actuator_ros.analysis.bag_loading import _NamedAcc, _columns, _field_series, \
    _float64_series

serialization = pytest.importorskip('rclpy.serialization')
from sensor_msgs.msg import JointState, MagneticField  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


def _canonical(raw, layout):
    _, size, pads = layout(raw)
    out = bytearray(raw[:size])
    for a, b in pads:
        out[a:b] = bytes(b - a)
    return bytes(out)


def _js(k, names=('joint1', 'joint2', 'motor'), n_eff=None):
    m = JointState(name=list(names))
    m.header.stamp.sec, m.header.stamp.nanosec = 100 + k // 1000, (k % 1000) * 1_000_000
    n = len(names)
    m.position = [0.1 * k + i for i in range(n)]
    m.velocity = [-0.2 * k - i for i in range(n)]
    m.effort = [math.nan if i == 2 else 0.3 * k * (i + 1)
                for i in range(n if n_eff is None else n_eff)]
    return _canonical(serialization.serialize_message(m), cdr.joint_state_layout)


def _by_rows(raws, times):
    acc = _NamedAcc()
    for t, raw in zip(times, raws):
        _, names, pos, vel, eff = cdr.joint_state(raw)
        acc.add(t, cdr.stamp_ns(raw), names, pos, vel, eff)
    return acc.build()


def _decoded(raws, times):
    acc = _NamedAcc()
    for t, raw in zip(times, raws):
        acc.add_raw(t, raw)
    named = acc.decode_raw(lambda raw: pytest.fail('no decoder needed'))
    return named if named is not None else acc.build()


def _same(a, b):
    assert a.names == b.names
    for f in ('t_ns', 'stamp_ns', 'position', 'velocity', 'effort'):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f)


def test_one_layout_decodes_as_columns_like_row_by_row():
    raws = [_js(k) for k in range(50)]
    times = [1000 + 7 * ((k * 13) % 50) for k in range(50)]          # not in log-time order
    assert _columns(raws, cdr.joint_state_layout) is not None
    _same(_decoded(raws, times), _by_rows(raws, times))


@pytest.mark.parametrize('change', ['padding', 'names', 'lengths'])
def test_mixed_layouts_fall_back_to_row_by_row(change):
    raws = [_js(k) for k in range(30)]
    if change == 'padding':          # another writer's stale padding bytes in one message
        _, _, pads = cdr.joint_state_layout(raws[7])
        assert pads
        buf = bytearray(raws[7])
        for a, b in pads:
            buf[a:b] = b'\xaa' * (b - a)
        raws[7] = bytes(buf)
    elif change == 'names':
        raws[7] = _js(7, names=('joint2', 'joint1', 'motor'))
        raws[8] = _js(8, names=('joint1', 'joint2', 'spare'))
    else:
        raws[7] = _js(7, n_eff=0)
    times = list(range(30))
    assert _columns(raws, cdr.joint_state_layout) is None
    _same(_decoded(raws, times), _by_rows(raws, times))


def test_field_and_float64_series():
    fields, floats = [], []
    for k in range(20):
        m = MagneticField()
        m.header.frame_id = 'joint1_pos_hall'
        m.header.stamp.sec, m.header.stamp.nanosec = 5, k
        m.magnetic_field.z = 0.01 * k
        raw = _canonical(serialization.serialize_message(m), cdr.magnetic_field_layout)
        fields.append(raw)
        floats.append(serialization.serialize_message(Float64(data=-1.5 * k)))
    times = [100 - k for k in range(20)]
    nodecode = lambda raw: pytest.fail('no decoder needed')  # noqa: E731
    f = _field_series(times, fields, nodecode)
    np.testing.assert_array_equal(f.t_ns, np.arange(81, 101))
    np.testing.assert_array_equal(f.value, [0.01 * k for k in range(19, -1, -1)])
    np.testing.assert_array_equal(f.stamp_ns, [5_000_000_000 + k for k in range(19, -1, -1)])
    c = _float64_series(times, floats, nodecode)
    np.testing.assert_array_equal(c.value, [-1.5 * k for k in range(19, -1, -1)])


@pytest.mark.parametrize('expected', [0, 20, 12])
def test_segments_with_other_names_merge_like_row_by_row(expected):
    """Segments go into arrays allocated for the counted messages (``expected``, from the bag's
    summary) when they fit; one of other names, or one beyond the count, is merged row-wise."""
    first = [_js(k) for k in range(10)]
    second = [_js(k, names=('joint1', 'spare')) for k in range(10, 20)]
    times = [100 - k for k in range(20)]
    acc = _NamedAcc(expected)
    for t, raw in zip(times[:10], first):
        acc.add_raw(t, raw)
    acc.flush(lambda raw: pytest.fail('no decoder needed'))
    assert (acc.segments.row, len(acc.segments.overflow)) == ((10, 0) if expected else (0, 1))
    for t, raw in zip(times[10:], second):
        acc.add_raw(t, raw)
    merged = acc.result(lambda raw: pytest.fail('no decoder needed'))
    _same(merged, _by_rows(first + second, times))


@pytest.mark.parametrize('expected', [30, 25, 0])
def test_segments_of_one_layout_fill_the_counted_arrays(expected):
    """Three segments of one layout: copied into the counted arrays (the last one aside when the
    count is short), the result equal to the row-by-row decode."""
    raws = [_js(k) for k in range(30)]
    times = [(k * 7919) % 31 for k in range(30)]
    acc = _NamedAcc(expected)
    for i in range(3):
        for t, raw in zip(times[10 * i:10 * i + 10], raws[10 * i:10 * i + 10]):
            acc.add_raw(t, raw)
        acc.flush(lambda raw: pytest.fail('no decoder needed'))
    assert acc.segments.row == {30: 30, 25: 20, 0: 0}[expected]
    _same(acc.result(lambda raw: pytest.fail('no decoder needed')), _by_rows(raws, times))


def test_raw_messages_equal_messages_on_a_split_bag_cut_short(tmp_path):
    """The bulk reader gives every message once, as messages() does, file by file: complete
    files through their chunk index, a file cut short (a killed recorder) by scanning."""
    from mr_actuator_ros.bag.reader import BagReader
    from mr_actuator_ros.bag.writer import BagWriter
    w = BagWriter(tmp_path / 'bag', max_bag_size_bytes=20_000, chunk_duration_s=0.01)
    w.add_topic('/mr_arm/clutch/joint1_pos/current_command', 'std_msgs/msg/Float64')
    for k in range(3000):
        w.write('/mr_arm/clutch/joint1_pos/current_command', 1_000_000 * k, 1_000_000 * k,
                serialization.serialize_message(Float64(data=float(k))), k + 1)
    w.close()
    files = sorted((tmp_path / 'bag').glob('*.mcap'))
    assert len(files) >= 3
    last = files[-1]
    last.write_bytes(last.read_bytes()[:len(last.read_bytes()) * 2 // 3])   # cut short
    r = BagReader(tmp_path / 'bag')
    raw = [(m[0], m[2], m[4]) for m in r.raw_messages()]
    ref = [(m.topic, m.log_time_ns, m.data) for m in r.messages()]
    assert sorted(raw) == sorted(ref) and len(set(raw)) == len(raw) and len(raw) > 2000


def test_undecodable_messages_are_skipped_and_counted():
    good = serialization.serialize_message(Float64(data=2.0))
    skipped = []

    def refuse(raw):
        raise ValueError('no schema reads this')
    c = _float64_series([1, 2, 3], [good, b'\x00\x01\x00\x00', good[:7]], refuse,
                        lambda: skipped.append(1))
    np.testing.assert_array_equal(c.t_ns, [1]) and np.testing.assert_array_equal(c.value, [2.0])
    assert len(skipped) == 2
    acc = _NamedAcc()
    acc.add_raw(1, b'\x00\x01\x00\x00\xff')
    acc.flush(refuse)
    assert acc.bad == 1 and acc.result(refuse) is None
