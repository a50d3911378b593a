"""arm_sim as a separate process over DDS: publishes the contract's topics (mr_arm/sensors and the
truth at 1 kHz, /joint_states every joint_states_divider steps), refuses non-finite commands,
clips out-of-range ones, and drops a coil to 0 A on command timeout."""
import math
import time
import pytest

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.serialization import deserialize_message
from rosutil import joint_sample, needs_install, status_values
from sensor_msgs.msg import JointState
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64, String

from mr_actuator_ros import cdr, interface
from mr_actuator_ros.model import CLUTCHES, ArmPlant, load_plant_params
from mr_actuator_ros.model.urdf import arm_urdf

pytestmark = [pytest.mark.ros, needs_install]


def _diag_value(arrays, name, key):
    for arr in reversed(arrays):
        for st in arr.status:
            if st.name == name:
                return status_values(st)[key]
    return None


class _Last:
    """``[-1]``: the newest message of a raw collection, deserialized."""

    def __init__(self, raw: list, msg_type):
        self.raw, self.type = raw, msg_type

    def __len__(self):
        return len(self.raw)

    def __getitem__(self, i):
        return deserialize_message(self.raw[i], self.type)


def _plant_reports(diags):
    for arr in diags:
        for st in arr.status:
            if st.name == 'arm_sim: plant':
                yield arr.header.stamp.sec + arr.header.stamp.nanosec * 1e-9, st


def _report_after(diags, t_s):
    return next((st for t, st in _plant_reports(diags) if t >= t_s), None)


def _report_before(diags, t_s):
    before = [st for t, st in _plant_reports(diags) if t <= t_s]
    return before[-1] if before else {'values': []}


def _values_of(st) -> dict:
    values = st['values'] if isinstance(st, dict) else st.values
    return {kv.key: kv.value for kv in values} or {'steps_given_up': '0'}


def test_arm_sim_topics_commands_and_timeout(ros):
    procs, probe = ros
    # raw (CDR bytes, parsed here): a Python probe deserializing three 1 kHz streams falls
    # behind on a busy 2-core machine, and what it then loses is not the simulator's fault
    # (depth 10000: a probe seconds behind still holds the window it judges)
    sn_raw = probe.collect(JointState, '/mr_arm/sensors', 10000, raw=True)
    js_raw = probe.collect(JointState, '/joint_states', 1000, raw=True)
    truth_raw = probe.collect(JointState, '/mr_arm/ground_truth/effort', 10000, raw=True)
    sensors = _Last(sn_raw, JointState)
    js = _Last(js_raw, JointState)
    truth = _Last(truth_raw, JointState)
    diags = probe.collect(DiagnosticArray, '/diagnostics')

    def caught_up() -> float:
        """Now, s, once the probe holds the truth, samples and joint states the plant stamped
        after it (realtime stamps are the system clock): a loaded host's probe lags seconds."""
        now = time.time()
        assert probe.spin_until(lambda: all(cdr.joint_state(raw[-1])[0] > now for raw in
                                            (truth_raw, sn_raw, js_raw)), 60.0), 'behind'
        return now

    def at(raw: list, t_s: float):
        """The newest message of a raw collection stamped at or before t_s, deserialized."""
        return deserialize_message(next(m for m in reversed(raw)
                                        if cdr.joint_state(m)[0] <= t_s), JointState)

    cmd = probe.publisher(Float64, '/mr_arm/clutch/joint1_pos/current_command')
    # the antagonist of joint 1: without its commands, the joint-level fail-safe holds both at 0 A
    neg = probe.publisher(Float64, '/mr_arm/clutch/joint1_neg/current_command')
    # 0.5 s: a probe sending every 2 ms that a loaded host stalls for 0.1 s must not look silent
    procs.start('arm_sim', params={'command_timeout_s': 0.5, 'seed': 3})
    assert probe.spin_until(lambda: len(sensors) > 50 and len(js) > 5, 20.0), 'no sensor data'

    # Rate: the sensor samples of one second of the simulator's own time (header stamps), taken
    # once the probe has caught up: 1 kHz, every step one sample (a late callback publishes the
    # samples it owes as a burst; > max_catch_up_steps late, steps are dropped and counted).
    probe.spin_for(0.5)
    t_a = cdr.joint_state(sn_raw[-1])[0]
    probe.spin_for(1.5)
    assert probe.spin_until(lambda: cdr.joint_state(sn_raw[-1])[0] > t_a + 1.0, 60.0)
    stamps = np.array([cdr.joint_state(raw)[0] for raw in sn_raw])
    window = stamps[(stamps > t_a) & (stamps <= t_a + 1.0)]
    # a loaded host makes late callbacks give steps up: every period is a sample or counted as
    # given up (the reports bracketing the window count at least those inside it)
    assert probe.spin_until(lambda: _report_after(diags, t_a + 1.0) is not None, 10.0)
    given_up = int(_values_of(_report_after(diags, t_a + 1.0))['steps_given_up']) - \
        int(_values_of(_report_before(diags, t_a))['steps_given_up'])
    assert len(window) + given_up >= 950, (len(window), given_up)
    print(f'arm_sim realtime: {len(window)} samples in 1 s of its stamps, {given_up} steps '
          'given up around it (host-dependent: reported)')
    assert np.all(np.diff(stamps) > 0), 'stamps strictly increasing: no sample twice'
    assert abs(np.median(np.diff(window)) - 1e-3) < 2e-5, 'one sample per 1 ms step'
    # /joint_states is every 10th step: judged by the steps' own stamps, not by wall-clock
    # spacing (steps given up on a loaded host stretch it: 11.2 ms in a fresh-clone run)
    js_stamps = np.array([cdr.joint_state(raw)[0] for raw in js_raw])
    js_in = js_stamps[(js_stamps >= stamps[0]) & (js_stamps <= stamps[-1])]
    idx = np.minimum(np.searchsorted(stamps, js_in), len(stamps) - 1)
    found = stamps[idx] == js_in                  # (a sample the probe missed is not judged)
    assert len(js_in) > 20 and found.mean() > 0.9, 'a /joint_states sample is a step'
    assert np.median(np.diff(idx[found])) == 10, '/joint_states every 10th step'
    assert list(sensors[-1].name) == list(interface.SENSOR_NAMES)
    assert js[-1].name == ['joint1', 'joint2', 'motor']
    assert js[-1].velocity[2] > 1.0, 'motor turning'
    s = dict(zip(sensors[-1].name, sensors[-1].position))
    assert s['motor_velocity'] > 1.0 and abs(s['joint1_pos_field']) < 0.1
    assert probe.spin_until(lambda: _diag_value(diags, 'arm_sim: clutch joint1_pos',
                                                'hall_noise_variance_t2') is not None, 3.0)
    assert float(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'hall_noise_variance_t2')) > 0
    base_torque = truth[-1].effort[2]          # joint1_pos clutch, no current

    # 1.5 A on joint1_pos (0 A on joint1_neg): its true torque and the joint-1 load cell rise.
    for _ in range(400):
        cmd.publish(Float64(data=1.5))
        neg.publish(Float64(data=0.0))
        probe.spin_for(0.002)
    t_s = caught_up()                 # the plant's state as the commands end, by its stamps
    engaged = at(truth_raw, t_s).effort[2]
    assert engaged > base_torque + 1.0, (base_torque, engaged)
    assert at(js_raw, t_s).effort[0] > 1.0, 'load cell sees the positive joint torque'
    sn = at(sn_raw, t_s)
    assert dict(zip(sn.name, sn.position))['joint1_load_cell'] > 1.0

    # Non-finite commands are refused (counted) and do not change the coil current; sent until
    # 20 are counted (a reader stalled on a loaded host drops the oldest of its depth 10)
    def refused():
        return int(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'refused_non_finite'))
    nan_sent = 0
    while nan_sent < 2000 and not (nan_sent >= 20 and refused() >= 20):
        cmd.publish(Float64(data=math.nan))
        cmd.publish(Float64(data=1.5))
        neg.publish(Float64(data=0.0))
        nan_sent += 1
        probe.spin_for(0.01)
    assert 20 <= refused() <= nan_sent, (refused(), nan_sent)
    # Out of range: clipped and counted.
    cmd.publish(Float64(data=1e6))
    assert probe.spin_until(lambda: _diag_value(diags, 'arm_sim: clutch joint1_pos', 'clipped')
                            not in (None, '0'), 30.0), 'clipped and counted'

    # Joint-level fail-safe: joint1_neg falls silent while joint1_pos is still commanded 1.5 A
    # -> after its command timeout both clutches of joint 1 go to 0 A.
    for _ in range(200):
        cmd.publish(Float64(data=1.5))
        neg.publish(Float64(data=0.0))
        probe.spin_for(0.002)
    for _ in range(800):
        cmd.publish(Float64(data=1.5))
        probe.spin_for(0.002)
    held = at(truth_raw, caught_up()).effort[2]
    assert held < base_torque + 0.25 * (engaged - base_torque), (base_torque, engaged, held)
    assert probe.spin_until(lambda: int(_diag_value(diags, 'arm_sim: clutch joint1_neg',
                                                    'timeouts')) >= 1, 30.0)

    # Timeout: no command for > 0.5 s -> coil to 0 A, torque decays toward the idle value.
    for _ in range(200):
        cmd.publish(Float64(data=1.5))
        neg.publish(Float64(data=0.0))
        probe.spin_for(0.002)
    probe.spin_for(2.0)
    released = at(truth_raw, caught_up()).effort[2]
    assert released < base_torque + 0.25 * (engaged - base_torque), (base_torque, engaged,
                                                                      released)
    assert probe.spin_until(lambda: int(_diag_value(diags, 'arm_sim: clutch joint1_pos',
                                                    'timeouts')) >= 1, 30.0)
    assert procs.stop('arm_sim') == 0, 'clean exit on SIGINT'


def test_free_mode_falls_as_the_offline_plant(ros):
    """``mode: free`` over ROS: a command publisher that never sends (a controller that hangs)
    lets the lockstep simulator start; its joints fault after ``lockstep_timeout_s`` and it
    steps on at 0 A, one period per step. The arm swings under the clutches' viscous drag (the
    motor spins; plant.yaml's arm is in a horizontal plane) and its stops, and each sample
    stamped k*dt is the offline plant (the
    same seed, free) after k steps at 0 A. Its URDF is latched on /robot_description."""
    procs, probe = ros
    sensors = probe.collect(JointState, '/mr_arm/sensors', 5000, raw=True)
    probe.publisher(Float64, '/mr_arm/clutch/joint1_pos/current_command')
    procs.start('arm_sim', params={'timing': 'lockstep', 'mode': 'free', 'seed': 3,
                                   'lockstep_timeout_s': 0.2})
    assert probe.spin_until(lambda: sensors and joint_sample(sensors[-1])[0] >= 1.5, 60.0), \
        'no 1.5 s of free-mode samples'
    rows = [joint_sample(raw) for raw in sensors]
    stamps_s = np.array([r[0] for r in rows])
    q = np.array([r[2][:2] for r in rows])
    steps = np.round(stamps_s / load_plant_params().arm.dt_s).astype(int)
    assert np.all(np.diff(steps) >= 1) and steps[-1] >= 1500, steps[-1]
    plant = ArmPlant(load_plant_params().arm, n=1, seed=3, mode='free')
    want = {}
    for k in range(steps[-1] + 1):
        want[k] = plant.measure().joint_pos_rad[0].copy()
        plant.step(np.zeros((1, len(CLUTCHES))))
    expected = np.array([want[k] for k in steps])
    assert np.max(np.abs(q - expected)) < 1e-9, np.max(np.abs(q - expected))
    assert np.ptp(q[:, 0]) > 0.05 or np.ptp(q[:, 1]) > 0.05, 'the arm moves'
    # a viewer that joins late (as RViz or Foxglove) still gets the arm's URDF
    desc = []
    probe.node.create_subscription(String, '/robot_description', desc.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert probe.spin_until(lambda: desc, 10.0), 'no robot_description for a late subscriber'
    assert desc[0].data == arm_urdf(load_plant_params().arm)
    print(f'free mode: joint travel {np.ptp(q, axis=0)} rad over {steps[-1]} steps, '
          f'off the offline plant by {np.max(np.abs(q - expected)):.1e} rad')
    assert procs.stop('arm_sim') == 0
