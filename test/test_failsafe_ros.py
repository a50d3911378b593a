"""The joint-level fail-safe over ROS: one Hall sensor of joint 1 failing (arm_sim's fault
injection, `failed_hall_sensors`, set for 1 s through rclpy's parameter client: its field reads
NaN in mr_arm/sensors) takes both joint-1 clutches to 0 A, and joint 1 falls to within 0.2 N*m of
the remanent torque `mr_arm characterize` reports at zero current; joint 2 keeps its loop.

The failure is judged on the truth samples the plant stamped inside it (realtime stamps are the
system clock), not on when the test's probe received them: a probe behind a loaded host catches
up first."""
import math
import re
import time

import pytest

import numpy as np
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rosutil import clutch_currents, needs_install
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from mr_actuator_ros import cdr
from mr_actuator_ros.experiments.characterize import characterize
from mr_actuator_ros.model import load_plant_params

pytestmark = [pytest.mark.ros, needs_install]
FAILED_S = 1.0
CATCH_UP_S = 60.0     # a probe starved on a loaded host falls seconds behind the plant
LAG_MARGIN_S = 0.3     # how late the controller may see a sample on a loaded host


def _marks(log: str, lane: str) -> list[tuple[float, str]]:
    """The controller log's (stamp s on the system clock, 'stale' or 'fresh again') lines of
    ``lane``'s field, in order."""
    return [(float(stamp), what) for stamp, what in re.findall(
        rf'\[(\d+\.\d+)\] \[torque_controller\]: {lane}: field data (stale|fresh again)', log)]


def _stale_overlap_s(log: str, lane: str, t0_s: float, t1_s: float) -> float:
    """How long, s, the controller log has ``lane``'s field stale within [t0_s, t1_s] (its
    'field data stale' and 'fresh again' lines, stamped on the system clock)."""
    total, since = 0.0, None
    for t, what in _marks(log, lane) + [(t1_s, 'fresh again')]:
        if what == 'stale' and since is None:
            since = t
        elif what != 'stale' and since is not None:
            total += max(0.0, min(t, t1_s) - max(since, t0_s))
            since = None
    return total


def _set(probe, client, value):
    fut = client.set_parameters([Parameter('failed_hall_sensors', Parameter.Type.STRING_ARRAY,
                                           value)])
    assert probe.spin_until(fut.done, 10.0) and fut.result().results[0].successful


def _carrying(probe, truth, setpoints, value_nm: float, timeout_s: float) -> float:
    """Until joint 1's mean torque over the newest 0.3 s the plant stamped (the probe's
    newest samples, however late it runs) is within 1 N*m of ``value_nm``; the setpoints
    re-sent every 0.1 s meanwhile (a publisher matched before its reader has matched it loses
    the first). Returns that mean (the last one seen if the wait timed out)."""
    seen = [math.nan]
    next_s = [0.0]

    def near():
        now = time.monotonic()
        if now < next_s[0]:             # parsing the samples is not free: 10 times a second
            return False
        next_s[0] = now + 0.1
        for pub, v in setpoints:
            pub.publish(Float64(data=v))
        if len(truth) < 300:
            return False
        t, j = _joints(truth[-600:])
        seen[0] = float(np.mean(j[t > t[-1] - 0.3, 0]))
        return abs(seen[0] - value_nm) < 1.0
    probe.spin_until(near, timeout_s)
    return seen[0]


def _joints(msgs):
    rows = [cdr.joint_state(m) for m in msgs]
    return np.array([r[0] for r in rows]), np.array([r[4][:2] for r in rows])


def test_one_failed_hall_sensor_leaves_joint1_passive(ros):
    procs, probe = ros
    # lossy: the newest 2 s, never a backlog of seconds behind a loaded host; 2 s so that a
    # probe late by most of the 1 s failure still holds all of it (depth 200 held 0.199 s once)
    truth = probe.collect(JointState, '/mr_arm/ground_truth/effort', 2000, raw=True, lossy=True)
    currents = probe.collect(JointState, '/mr_arm/current_command', 200, raw=True, lossy=True)
    procs.start('arm_sim')
    procs.start('torque_controller', params={'supervisor': False})
    # `mr_arm characterize --cycles 2` (the CLI's least; the third cycle's figure is the same to
    # 1e-14 N*m), computed while the nodes start
    remanent = max(characterize(load_plant_params(), c, freqs_hz=[1.0], cycles=2)[0][0]
                   ['remanent_torque_nm'] for c in ('joint1_pos', 'joint1_neg'))
    sim = AsyncParameterClient(probe.node, 'arm_sim')
    assert sim.wait_for_services(timeout_sec=30.0)
    sp = probe.publisher(Float64, '/mr_arm/joint1/torque_setpoint')
    sp2 = probe.publisher(Float64, '/mr_arm/joint2/torque_setpoint')
    setpoints = ((sp, 6.0), (sp2, 2.0))
    ctl_log = procs.log_dir / 'torque_controller.log'
    assert probe.spin_until(lambda: sp.get_subscription_count() >= 1
                            and sp2.get_subscription_count() >= 1 and len(truth) > 500
                            and 'joint1_neg: field data fresh' in ctl_log.read_text(), 30.0)
    # carrying 6 N*m before the failure (waited for, not timed: the fall to the remanent torque
    # is judged from there)
    before = _carrying(probe, truth, setpoints, 6.0, CATCH_UP_S)
    assert abs(before - 6.0) < 1.0, before
    n_cur = len(currents)
    # the failure's window on the plant's clock (realtime stamps are the system clock): from
    # the set call's answer (arm_sim applies the parameter before it answers) to the clearing
    # call's start. It lasts until the probe holds FAILED_S of the plant's samples from inside
    # it (a late probe makes it longer, never shorter): the passive window below, which begins
    # 0.5 s into it, then spans 0.5 s, twice the 0.25 s it must cover
    _set(probe, sim, ['joint1_neg'])
    last_ns = time.time_ns()
    assert probe.spin_until(
        lambda: cdr.stamp_ns(truth[-1]) > last_ns + FAILED_S * 1e9, CATCH_UP_S)
    resumed_ns = time.time_ns()
    _set(probe, sim, [])
    # every sample of the window in: the probe holds one stamped after it (a writer's samples
    # arrive in order)
    assert probe.spin_until(lambda: cdr.stamp_ns(truth[-1]) > resumed_ns + 50_000_000, CATCH_UP_S)
    t, j = _joints(truth)
    gap_s = (resumed_ns - last_ns) * 1e-9
    assert gap_s > FAILED_S - 0.05, gap_s
    # stale field_timeout_s (0.1 s) after the last intact sample arrived, plus the clutch's decay
    # (0.1 s); passive until the sensor is back
    since = t - last_ns * 1e-9
    passive = (since > 0.1 + 0.1 + LAG_MARGIN_S) & (since < gap_s)
    # the probe takes the stream lossy: how many of the window's samples it holds is the host's
    # (77 in a fresh-clone run), so the window must be covered, not counted
    assert passive.sum() >= 20 and np.ptp(t[passive]) > 0.25, (passive.sum(), np.ptp(t[passive]))
    assert np.max(np.abs(j[passive, 0])) < remanent + 0.2, (np.max(np.abs(j[passive, 0])),
                                                             remanent)
    # joint 2 keeps its loop: the fail-safe did not hold it through joint 1's failure (a pause
    # of the whole sample stream past field_timeout_s makes every clutch stale together for a
    # moment, 9 ms once on an idle machine, and is not the fail-safe's doing), and it still
    # carries its 2 N*m (the median: a loaded host's late ticks can ring it, -2.6 N*m once)
    held_s = _stale_overlap_s(ctl_log.read_text(), 'joint2', last_ns * 1e-9, resumed_ns * 1e-9)
    assert held_s < 0.25 * gap_s, (held_s, gap_s)
    assert np.median(j[passive, 1]) > 1.0, np.median(j[passive, 1])
    print(f'joint 2 during the failure: median {np.median(j[passive, 1]):.2f} N*m, '
          f'min {np.min(j[passive, 1]):.2f} N*m')
    i_pos = np.array([clutch_currents(m)['joint1_pos'] for m in currents[n_cur:]])
    assert (i_pos == 0.0).sum() >= 20                              # the fresh clutch at 0 A too
    # fresh again: the fail-safe lets go, and the loop carries its 6 N*m again (waited for)
    assert probe.spin_until(
        lambda: _marks(ctl_log.read_text(), 'joint1_neg')[-1][1] == 'fresh again', CATCH_UP_S)
    after = _carrying(probe, truth, setpoints, 6.0, CATCH_UP_S)
    assert abs(after - 6.0) < 1.0, after
