"""The raw-CDR field readers agree with rclpy's own serializer."""
import math
import re

import pytest

from mr_actuator_ros import cdr

serialization = pytest.importorskip('rclpy.serialization')
from sensor_msgs.msg import JointState, MagneticField  # noqa: E402
from std_msgs.msg import Float64  # noqa: E402


@pytest.mark.parametrize('frame', ['', 'a', 'hall_joint1_pos', 'xyz12'])
def test_magnetic_field(frame):
    m = MagneticField()
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 345_000_000
    m.header.frame_id = frame
    m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z = 0.1, -0.2, 0.734
    stamp, x, y, z = cdr.magnetic_field(serialization.serialize_message(m))
    assert math.isclose(stamp, 12.345) and (x, y, z) == (0.1, -0.2, 0.734)


def test_float64():
    assert cdr.float64(serialization.serialize_message(Float64(data=-3.25))) == -3.25


@pytest.mark.parametrize('names', [['joint1', 'joint2', 'motor'], ['a'], []])
def test_joint_state(names):
    m = JointState()
    m.header.stamp.sec = 7
    m.header.frame_id = 'base'
    m.name = names
    m.position = [float(i) for i in range(len(names))]
    m.velocity = [10.0 + i for i in range(len(names))]
    m.effort = [] if len(names) == 1 else [-1.5 * i for i in range(len(names))]
    stamp, n, p, v, e = cdr.joint_state(serialization.serialize_message(m))
    assert stamp == 7 and n == names
    assert (list(p) == list(m.position) and list(v) == list(m.velocity) and
            list(e) == list(m.effort))


# -- the writers: a template serialized once and patched must equal rclpy's own serialization
# (cut to the message's size and with zeroed padding: rclpy leaves stale bytes in both), must
# deserialize in rclpy to the values written, and must be accepted by an independent reader
STAMPS_NS = [0, 1_000_000, 1_797_313_280_570_560_377, 2_147_483_647_999_999_999]
TS = pytest.importorskip('rosbags.typesys').get_typestore(
    pytest.importorskip('rosbags.typesys').Stores.ROS2_JAZZY)


def _canonical(raw: bytes, layout) -> bytes:
    _, size, pads = layout(raw)
    out = bytearray(raw[:size])
    for start, end in pads:
        out[start:end] = bytes(end - start)
    return bytes(out)


def _same(a, b):
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


@pytest.mark.parametrize('frame', ['', 'joint1_pos_hall', 'xyz12', 'joint2_hall'])
def test_magnetic_field_template_equals_rclpy(frame):
    m = MagneticField()
    m.header.frame_id = frame
    m.magnetic_field_covariance = [0.0] * 8 + [2.5e-9]
    raw = serialization.serialize_message(m)
    tpl = cdr.Template(raw, cdr.magnetic_field_layout(raw))
    for stamp_ns, z in zip(STAMPS_NS, [0.0, 0.734, -1e-300, math.nan]):
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        m.magnetic_field.z = z
        out = tpl.fill(stamp_ns, z=z)
        assert out == _canonical(serialization.serialize_message(m), cdr.magnetic_field_layout)
        back = serialization.deserialize_message(out, MagneticField)
        assert back.header == m.header and _same(back.magnetic_field.z, z)
        assert list(back.magnetic_field_covariance) == list(m.magnetic_field_covariance)
        assert TS.deserialize_cdr(out, 'sensor_msgs/msg/MagneticField').header.frame_id == frame


@pytest.mark.parametrize('names,fields', [
    (['joint1', 'joint2', 'motor'], ('position', 'velocity', 'effort')),
    (['joint1', 'joint2', 'joint1_pos_clutch', 'joint1_neg_clutch', 'joint2_clutch'], ('effort',)),
    (['torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat', 'alpha_0',
      'alpha_1'], ('position',)),
    (['joint1'], ('effort',)),          # torque_reference's stamped setpoint
])
def test_joint_state_template_equals_rclpy(names, fields):
    m = JointState(name=names)
    for f in fields:
        setattr(m, f, [0.0] * len(names))
    raw = serialization.serialize_message(m)
    tpl = cdr.Template(raw, cdr.joint_state_layout(raw))
    for i, stamp_ns in enumerate(STAMPS_NS):
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
        values = {f: [(-1.0) ** k * (k + i) * 0.37 for k in range(len(names))] for f in fields}
        if 'effort' in fields and i == 1:
            values['effort'][-1] = math.nan
        for f, v in values.items():
            setattr(m, f, v)
        as_given = {f: (v[0] if len(v) == 1 and i % 2 else tuple(v)) for f, v in values.items()}
        out = tpl.fill(stamp_ns, **as_given)
        assert out == _canonical(serialization.serialize_message(m), cdr.joint_state_layout)
        back = serialization.deserialize_message(out, JointState)
        assert back.header == m.header and list(back.name) == names
        for f in ('position', 'velocity', 'effort'):
            assert all(map(_same, getattr(back, f), getattr(m, f))), f
        theirs = TS.deserialize_cdr(out, 'sensor_msgs/msg/JointState')
        assert list(theirs.name) == names and len(theirs.effort) == len(m.effort)


def test_clock_template_equals_rclpy():
    from rosgraph_msgs.msg import Clock
    tpl = cdr.Template(serialization.serialize_message(Clock()), cdr.header_only_layout(b''))
    for stamp_ns in STAMPS_NS:
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(stamp_ns, 1_000_000_000)
        out = tpl.fill(stamp_ns)
        assert out == serialization.serialize_message(c)[:12]
        assert serialization.deserialize_message(out, Clock).clock == c.clock


def test_float64_bytes_equals_rclpy():
    for v in (0.0, -3.25, 1e308, math.inf):
        assert cdr.float64_bytes(v) == serialization.serialize_message(Float64(data=v))


# -- bad bytes: every reader refuses what it cannot parse with CdrError (a ValueError), never
# another exception, whatever the bytes
def _payloads():
    good_js = serialization.serialize_message(JointState(name=['joint1', 'joint2'],
                                                         effort=[1.0, 2.0]))
    good_mf = serialization.serialize_message(MagneticField())
    rng = __import__('random').Random(0)
    out = [b'', b'\x00', b'\x00\x01', b'\x00\x01\x00\x00', b'\x00\x01\x00\x00' + b'\x00' * 3,
           b'\xff\xff\xff\xff' + b'\x00' * 40, good_js[:len(good_js) // 2], good_js[:13],
           good_mf[:30], b'\x00\x01\x00\x00' + b'\xff' * 60]
    out += [good_js[:i] for i in range(0, len(good_js), 3)]
    out += [bytes(rng.getrandbits(8) for _ in range(rng.randint(0, 120))) for _ in range(300)]
    # a name that is not UTF-8
    bad = bytearray(good_js)
    bad[bad.index(b'joint1')] = 0xff
    out.append(bytes(bad))
    return out


@pytest.mark.parametrize('reader', [cdr.float64, cdr.magnetic_field, cdr.joint_state,
                                    cdr.stamp_ns, lambda b: cdr.NamedReader().read(b)])
def test_readers_refuse_bad_bytes_with_cdr_error(reader):
    refused = 0
    for raw in _payloads():
        try:
            reader(raw)
        except cdr.CdrError:
            refused += 1
    assert refused > 100                  # most random payloads are refused, none crash


def test_named_reader_fast_path_and_layout_changes():
    r = cdr.NamedReader()
    m = JointState(name=['a', 'b'], position=[1.0, 2.0], effort=[3.0, 4.0])
    m.header.stamp.sec = 2
    raw = serialization.serialize_message(m)
    assert r.read(raw) == (2_000_000_000, {'a': 0, 'b': 1}, (1.0, 2.0), (), (3.0, 4.0))
    assert r.read(raw)[2] == (1.0, 2.0)          # the remembered layout
    m.name = ['a', 'c']                          # same size, other names: parsed again
    assert r.read(serialization.serialize_message(m))[1] == {'a': 0, 'c': 1}
    m.position, m.velocity = [], [5.0, 6.0]      # arrays moved
    assert r.read(serialization.serialize_message(m))[2:] == ((), (5.0, 6.0), (3.0, 4.0))
    m.name = ['a', 'a']
    with pytest.raises(cdr.CdrError, match='duplicate'):
        r.read(serialization.serialize_message(m))


def test_big_endian_cdr_from_another_writer():
    import struct
    # std_msgs/Float64 and a JointState as a big-endian writer serializes them
    assert cdr.float64(b'\x00\x00\x00\x00' + struct.pack('>d', -2.5)) == -2.5
    body = struct.pack('>iI', 3, 5) + struct.pack('>I', 1) + b'\x00' + b'\x00' * 3
    body += struct.pack('>I', 1) + struct.pack('>I', 2) + b'a\x00' + b'\x00' * 2
    body += struct.pack('>I', 0) + struct.pack('>I', 0) + struct.pack('>I', 1)
    body += struct.pack('>d', 7.5)
    stamp, names, pos, vel, eff = cdr.joint_state(b'\x00\x00\x00\x00' + body)
    assert names == ['a'] and pos == () and vel == () and eff == (7.5,)
    assert cdr.NamedReader().read(b'\x00\x00\x00\x00' + body)[0] == 3_000_000_005


def test_named_efforts_takes_some_of_the_names_one_effort_each():
    serialize_message = serialization.serialize_message
    r = cdr.NamedReader()
    ok = serialize_message(JointState(name=['joint2'], effort=[1.5]))
    for bad, why in ((JointState(name=['nobody'], effort=[1.0]), "['nobody']"),
                     (JointState(name=['joint1', 'joint2'], effort=[1.0]), '1 efforts'),
                     (JointState(), '[] / 0 efforts')):
        with pytest.raises(cdr.CdrError, match=re.escape(why)):
            r.named_efforts(serialize_message(bad), ('joint1', 'joint2'))
        for _ in range(2):                  # the full parse, then the same layout's fast path
            _, index, effort = r.named_efforts(ok, ('joint1', 'joint2'))
            assert index == {'joint2': 0} and list(effort) == [1.5]
