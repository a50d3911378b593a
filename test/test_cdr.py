"""The raw-CDR field readers agree with rclpy's own serializer."""
import math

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
    assert list(p) == list(m.position) and list(v) == list(m.velocity) and list(e) == list(m.effort)
