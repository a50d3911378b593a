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
    # behind on a busy 2-core machine, and what it then loses is not the simulator's fault.
    # First the samples and joint states in full (reliable; depth 10000: a probe seconds behind
    # still holds the window it judges), for the rate window; then the samples and the truth
    # best effort, the newest 200 (the states are judged by their stamps; a probe taking 1 kHz
    # streams in full behind a loaded host never catches up, and every wait on them with it)
    sn_raw = probe.collect(JointState, '/mr_arm/sensors', 10000, raw=True)
    js_raw = probe.collect(JointState, '/joint_states', 1000, raw=True)
    diags = probe.collect(DiagnosticArray, '/diagnostics')
    # 0.5 s: a probe sending every 2 ms that a loaded host stalls for 0.1 s must not look silent
    procs.start('arm_sim', params={'command_timeout_s': 0.5, 'seed': 3})
    assert probe.spin_until(lambda: len(sn_raw) > 50 and len(js_raw) > 5, 20.0), 'no sensor data'
    # The rate window: the second of the simulator's own time (header stamps) from 0.5 s after
    # the first sample the probe took (past the start), judged at the end
    t_a = cdr.joint_state(sn_raw[0])[0] + 0.5
    assert probe.spin_until(lambda: cdr.joint_state(sn_raw[-1])[0] > t_a + 1.0, 60.0)
    probe.uncollect('/mr_arm/sensors')
    stamps = np.array([cdr.joint_state(raw)[0] for raw in sn_raw])
    sensors = _Last(sn_raw, JointState)
    js = _Last(js_raw, JointState)
    assert list(sensors[-1].name) == list(interface.SENSOR_NAMES)
    assert js[-1].name == ['joint1', 'joint2', 'motor']
    assert js[-1].velocity[2] > 1.0, 'motor turning'
    s = dict(zip(sensors[-1].name, sensors[-1].position))
    assert s['motor_velocity'] > 1.0 and abs(s['joint1_pos_field']) < 0.1

    sn_live = probe.collect(JointState, '/mr_arm/sensors', 200, raw=True, lossy=True)
    truth_raw = probe.collect(JointState, '/mr_arm/ground_truth/effort', 200, raw=True,
                              lossy=True)
    truth = _Last(truth_raw, JointState)
    live = [truth_raw, sn_live, js_raw]          # the collections still taken

    def caught_up() -> float:
        """Now, s, once the probe holds the truth, samples and joint states the plant stamped
        after it (realtime stamps are the system clock): a loaded host's probe lags."""
        now = time.time()
        assert probe.spin_until(lambda: all(raw and cdr.joint_state(raw[-1])[0] > now
                                            for raw in live), 60.0), 'behind'
        return now

    def at(raw: list, t_s: float):
        """The newest message of a raw collection stamped at or before t_s, deserialized."""
        return deserialize_message(next(m for m in reversed(raw)
                                        if cdr.joint_state(m)[0] <= t_s), JointState)

    cmd = probe.publisher(Float64, '/mr_arm/clutch/joint1_pos/current_command')
    # the antagonist of joint 1: without its commands, the joint-level fail-safe holds both at 0 A
    neg = probe.publisher(Float64, '/mr_arm/clutch/joint1_neg/current_command')

    def command(until, both: bool = True, what: str = ''):
        """1.5 A on joint1_pos (and 0 A on joint1_neg with ``both``) until ``until()`` holds
        (60 s at most). The 2 ms between sends paces the commands on purpose: a stream of them,
        as a controller's, at 500 Hz."""
        end = time.monotonic() + 60.0
        while not until():
            assert time.monotonic() < end, f'{what}: not within 60 s'
            cmd.publish(Float64(data=1.5))
            if both:
                neg.publish(Float64(data=0.0))
            probe.spin_for(0.002)

    def newest_after(t_s: float, none: float) -> float:
        """The newest truth sample's joint1_pos torque, if the plant stamped it after t_s; else
        ``none``."""
        if not truth_raw:
            return none
        stamp, _, _, _, effort = cdr.joint_state(truth_raw[-1])
        return effort[2] if stamp > t_s else none

    def engaged_after(t_s: float) -> bool:
        """The newest truth, joint state and sensor sample, each stamped after t_s, show joint
        1 engaged as judged below (the clutch's torque, and the load cell in both streams)."""
        if not sn_live or newest_after(t_s, 0.0) <= engaged_nm:
            return False
        t_js, _, _, _, lc = cdr.joint_state(js_raw[-1])
        t_sn, names, pos, _, _ = cdr.joint_state(sn_live[-1])
        return t_js > t_s and lc[0] > 1.0 and t_sn > t_s and \
            dict(zip(names, pos))['joint1_load_cell'] > 1.0

    caught_up()                                # the truth taken, past what was in flight
    base_torque = truth[-1].effort[2]          # joint1_pos clutch, no current
    engaged_nm = base_torque + 1.0             # engaged, as judged below

    # 1.5 A on joint1_pos (0 A on joint1_neg): its true torque and the joint-1 load cell rise.
    # Commanded until the probe sees it engaged, then judged by the plant's stamps at the moment
    # the commands end.
    t_on = time.time()
    command(lambda: engaged_after(t_on), what='engaged')
    t_s = caught_up()
    engaged = at(truth_raw, t_s).effort[2]
    assert engaged > base_torque + 1.0, (base_torque, engaged)
    assert at(js_raw, t_s).effort[0] > 1.0, 'load cell sees the positive joint torque'
    sn = at(sn_live, t_s)
    assert dict(zip(sn.name, sn.position))['joint1_load_cell'] > 1.0
    low_nm = base_torque + 0.25 * (engaged - base_torque)     # released, as judged below
    probe.uncollect('/mr_arm/sensors')
    live.remove(sn_live)

    # Out of range: clipped and counted (sent before the non-finite ones: the reports that
    # count those count it too).
    cmd.publish(Float64(data=1e6))
    # Non-finite commands are refused (counted) and do not change the coil current; sent until
    # 20 are counted (a reader stalled on a loaded host drops the oldest of its depth 10); the
    # 10 ms between rounds paces the sends
    def refused():
        value = _diag_value(diags, 'arm_sim: clutch joint1_pos', 'refused_non_finite')
        return 0 if value is None else int(value)
    nan_sent = 0
    while nan_sent < 2000 and not (nan_sent >= 20 and refused() >= 20):
        cmd.publish(Float64(data=math.nan))
        cmd.publish(Float64(data=1.5))
        neg.publish(Float64(data=0.0))
        nan_sent += 1
        probe.spin_for(0.01)
    assert 20 <= refused() <= nan_sent, (refused(), nan_sent)
    assert probe.spin_until(lambda: _diag_value(diags, 'arm_sim: clutch joint1_pos', 'clipped')
                            not in (None, '0'), 30.0), 'clipped and counted'
    assert float(_diag_value(diags, 'arm_sim: clutch joint1_pos', 'hall_noise_variance_t2')) > 0

    # Joint-level fail-safe: joint1_neg falls silent while joint1_pos is still commanded 1.5 A
    # -> after its command timeout both clutches of joint 1 go to 0 A. Both commanded until the
    # plant's samples show joint 1 engaged again (its antagonist answering), then joint1_pos
    # alone until the probe sees the torque fall; judged at the moment the commands end.
    t_on = time.time()
    command(lambda: newest_after(t_on, 0.0) > engaged_nm, what='engaged again')
    t_off = time.time()
    command(lambda: newest_after(t_off, math.inf) < low_nm, both=False,
            what='joint 1 released by the fail-safe')
    held = at(truth_raw, caught_up()).effort[2]
    assert held < low_nm, (base_torque, engaged, held)
    assert probe.spin_until(lambda: int(_diag_value(diags, 'arm_sim: clutch joint1_neg',
                                                    'timeouts')) >= 1, 30.0)

    # Timeout: no command for > 0.5 s -> coil to 0 A, torque decays toward the idle value.
    t_on = time.time()
    command(lambda: newest_after(t_on, 0.0) > engaged_nm, what='engaged again')
    t_off = time.time()
    assert probe.spin_until(lambda: newest_after(t_off + 0.5, math.inf) < low_nm,
                            60.0), 'released after the command timeout'
    released = at(truth_raw, caught_up()).effort[2]
    assert released < low_nm, (base_torque, engaged, released)
    assert probe.spin_until(lambda: int(_diag_value(diags, 'arm_sim: clutch joint1_pos',
                                                    'timeouts')) >= 1, 30.0)

    # Rate: the sensor samples of the window: 1 kHz, every step one sample (a late callback
    # publishes the samples it owes as a burst; > max_catch_up_steps late, steps are dropped and
    # counted). 1 s: the accounting's 5 % allowance is 50 steps of it.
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
    # the offline plant (the same seed, free) at 0 A, while arm_sim starts: position after k steps
    arm = load_plant_params().arm
    plant = ArmPlant(arm, n=1, seed=3, mode='free')
    want = []

    def offline(k: int):
        while len(want) <= k:
            want.append(plant.measure().joint_pos_rad[0].copy())
            plant.step(np.zeros((1, len(CLUTCHES))))
        return want[k]
    offline(1000)
    # 0.5 s: the offline plant swings joint 2 onto its stop within 0.18 s and joint 1 to 95 %
    # of its travel within 0.1 s; the run covers the swing, the stop and the drag after it
    assert probe.spin_until(lambda: sensors and joint_sample(sensors[-1])[0] >= 0.5, 60.0), \
        'no 0.5 s of free-mode samples'
    rows = [joint_sample(raw) for raw in sensors]
    stamps_s = np.array([r[0] for r in rows])
    q = np.array([r[2][:2] for r in rows])
    steps = np.round(stamps_s / arm.dt_s).astype(int)
    assert np.all(np.diff(steps) >= 1) and steps[-1] >= 500, steps[-1]
    expected = np.array([offline(k) for k in steps])
    assert np.max(np.abs(q - expected)) < 1e-9, np.max(np.abs(q - expected))
    assert np.ptp(q[:, 0]) > 0.05 or np.ptp(q[:, 1]) > 0.05, 'the arm moves'
    # a viewer that joins late (as RViz or Foxglove) still gets the arm's URDF
    desc = []
    probe.node.create_subscription(String, '/robot_description', desc.append, QoSProfile(
        depth=1, reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert probe.spin_until(lambda: desc, 10.0), 'no robot_description for a late subscriber'
    assert desc[0].data == arm_urdf(arm)
    print(f'free mode: joint travel {np.ptp(q, axis=0)} rad over {steps[-1]} steps, '
          f'off the offline plant by {np.max(np.abs(q - expected)):.1e} rad')
    assert procs.stop('arm_sim') == 0
