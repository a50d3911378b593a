"""The arm behind a topic-based ros2_control system (topic_based_ros2_control, which is not
installable here): an rclpy client in its role reads arm_sim's ``robot_state_topic`` with
SensorDataQoS and answers each state with effort-only JointState commands (joint1, joint2, N*m)
on mr_arm/joint_command at QoS depth 1, as its write() does. Its own law, a PD on the joint
angles, drives the free arm to a pose and holds it through the adaptive torque loops, in
lockstep and in realtime; arm_sim leaves /joint_states to a joint_state_broadcaster. Commands
it cannot use (unknown names, lengths that differ, NaN) are refused with a reason, counted on
/diagnostics, and the arm holds its pose through them. The poses are judged in lockstep; in
realtime, where a loaded host's stalls make the fail-safe's 0 A move the arm (right, but the
host's doing), the test judges what no host spoils: the client's commands drive the arm, and
the bad ones are refused and counted."""
import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from rclpy.serialization import deserialize_message, serialize_message
from rosutil import latest_status, needs_install, status_values
from sensor_msgs.msg import JointState

pytestmark = [pytest.mark.ros, needs_install]
STATE_TOPIC = '/mr_arm/robot_joint_states'
TARGET_RAD = (0.5, 0.8)                     # from the start pose (0, 0.5) rad
# (N*m/rad, N*m*s/rad, N*m/(rad*s)) per joint, chosen here: slow enough (crossovers of a few
# rad/s) for the latency of a loop that is not in step with the simulation; the integral takes
# out the uncalibrated joint-2 clutch's bias against its spring
GAINS = ((2.0, 0.35, 1.0), (1.0, 0.1, 1.0))


class Ros2ControlClient:
    """topic_based_ros2_control's side: read() the newest state, write() the commands."""

    def __init__(self, node):
        self.pub = node.create_publisher(JointState, '/mr_arm/joint_command', QoSProfile(depth=1))
        node.create_subscription(JointState, STATE_TOPIC, self.on_state, qos_profile_sensor_data,
                                 raw=True)
        self.states = []                    # (stamp s, q1, q2, qd1, qd2)
        self.integral = [0.0, 0.0]          # rad*s
        self.last_s = None

    def on_state(self, raw: bytes):
        m = deserialize_message(raw, JointState)
        assert list(m.name) == ['joint1', 'joint2'] and not math.isnan(m.effort[0])
        q, qd = m.position, m.velocity
        self.states.append((m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec, *q, *qd))
        t_s = self.states[-1][0]
        dt = 0.0 if self.last_s is None else min(max(t_s - self.last_s, 0.0), 0.05)
        self.last_s = t_s
        effort = []
        for j, (kp, kd, ki) in enumerate(GAINS):
            e = TARGET_RAD[j] - q[j]
            self.integral[j] = min(max(self.integral[j] + e * dt, -1.0), 1.0)
            effort.append(kp * e + ki * self.integral[j] - kd * qd[j])
        self.pub.publish(JointState(name=['joint1', 'joint2'], effort=effort))


def _last_second(states) -> np.ndarray:
    """The states stamped in the last second of ``states``, as rows (stamp, q1, q2, qd1, qd2)."""
    s = np.array(states[-3000:])
    return s[s[:, 0] > s[-1, 0] - 1.0]


def _holding(last: np.ndarray) -> bool:
    """At the pose (0.05 rad) and still (0.1 rad/s) through ``last``, a full second of states."""
    return bool(last[-1, 0] - last[0, 0] > 0.99
                and np.abs(last[:, 1:3] - TARGET_RAD).max() < 0.05
                and np.abs(last[:, 3:5]).max() < 0.1)


def _every(period_s: float, predicate):
    """``predicate``, evaluated at most every ``period_s`` (False between): for spin_until with
    a predicate too dear for every message."""
    due = [0.0]

    def check():
        if time.monotonic() < due[0]:
            return False
        due[0] = time.monotonic() + period_s
        return predicate()
    return check


def _refused(diags) -> tuple[int, int]:
    st = latest_status(diags, 'torque_controller: loop joint1_pos')
    v = status_values(st) if st is not None else {}
    return (int(v.get('refused_messages /mr_arm/joint_command', 0)),
            int(v.get('refused_setpoints', 0)))


@pytest.mark.parametrize('timing', ['lockstep', 'realtime'])
def test_a_topic_based_ros2_control_client_drives_the_free_arm(ros, timing):
    procs, probe = ros
    lockstep = timing == 'lockstep'
    client = Ros2ControlClient(probe.node)
    diags = probe.collect(DiagnosticArray, '/diagnostics', 100)
    procs.start('torque_controller', params={'use_sim_time': lockstep, 'mode': 'adaptive'})
    sim = {'timing': timing, 'mode': 'free', 'robot_state_topic': STATE_TOPIC,
           'publish_joint_states': False}
    if lockstep:        # paced at real time at most, as the client's loop runs on the wall clock
        sim.update(wait_for_subscribers=1, wait_for_clock_subscribers=1, real_time_factor=1.0)
    procs.start('arm_sim', params=sim)
    assert probe.spin_until(lambda: len(client.states) > 100, 60.0), 'no joint states'
    assert probe.node.count_publishers('/joint_states') == 0       # the broadcaster's to own
    log_path = procs.log_dir / 'torque_controller.log'
    # 0.4 rad on the way to the pose: the client's commands drive the arm
    assert probe.spin_until(_every(0.1, lambda: np.ptp([st[1] for st in client.states]) > 0.4),
                            60.0)
    if lockstep:
        # at the pose and holding it for a full second within 10 s of simulated time (it settles
        # in about 4.5 s here): waited for until then, judged by the states' stamps
        def settled_or_10_s():
            return _holding(_last_second(client.states)) or \
                client.states[-1][0] - client.states[0][0] > 10.0
        assert probe.spin_until(_every(0.1, settled_or_10_s), 120.0), 'the arm did not run 10 s'
        last = _last_second(client.states)
        for j in range(2):
            assert np.abs(last[:, 1 + j] - TARGET_RAD[j]).max() < 0.05, (j, last[-1])
            assert np.abs(last[:, 3 + j]).max() < 0.1, (j, last[-1])

    # bad commands between the client's: refused with the reason, counted; the arm holds
    n = len(client.states)
    raw = client.pub                        # matched already: nothing sent before the match
    bad = [JointState(name=['joint3'], effort=[1.0]),                  # unknown name
           JointState(name=['joint1', 'joint2'], effort=[1.0]),        # lengths differ
           JointState(name=['joint1'], effort=[math.nan])]             # not a number

    def counted():
        messages, setpoints = _refused(diags)
        return messages >= 3 and setpoints >= 1

    def logged():
        log = log_path.read_text()
        return "names ['joint3']" in log and 'refused non-finite joint command' in log
    # the controller reads commands best effort, and the client's depth-1 writer may replace a
    # bad one with its next: rounds repeat, each begun past the refusals' 1 s log throttle
    for _ in range(10):
        for msg in bad:
            raw.publish(serialize_message(msg))
            # the client's own commands (its callbacks run in this spin) go out between the bad
            # ones, as they would between a real system's writes
            k = len(client.states)
            assert probe.spin_until(lambda k=k: len(client.states) > k + 2, 30.0)
        raw.publish(b'\x00\x01\x00\x00\xff\xff')                       # not a JointState
        if probe.spin_until(lambda: counted() and logged(), 1.2):
            break
    assert counted(), _refused(diags)
    assert logged(), log_path.read_text()[-2000:]
    after = np.array(client.states[n:])
    assert len(after) > 10
    if lockstep:                            # the arm holds its pose through them
        for j in range(2):
            assert np.abs(after[:, 1 + j] - TARGET_RAD[j]).max() < 0.05, j
    assert procs.alive('torque_controller') and procs.alive('arm_sim')
