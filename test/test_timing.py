"""The timing core (mr_actuator_ros.timing), without ROS: lockstep barriers on both sides, the
lockstep fault, and the realtime pieces (catch-up, command latch, burst stamps, stale hold)."""
import math

import pytest

from mr_actuator_ros.timing import (CatchUp, CommandLatch, SampleSetBarrier, StaleHold,
                                    StepBarrier, burst_stamps_ns, step_stamp_ns)

JOINT_OF = [0, 0, 1]


def test_step_stamps_are_exact_integers():
    assert step_stamp_ns(123456789, 1_000_000) == 123456789000000
    assert step_stamp_ns(0, 1_000_000) == 0


def test_step_barrier_takes_the_first_answer_of_each_clutch():
    b = StepBarrier(JOINT_OF, timeout_s=2.0)
    b.begin(0, wall_s=0.0)
    assert not b.ready()
    assert b.receive(0, 1.0) and b.receive(1, 0.5)
    assert not b.ready()
    assert not b.receive(0, 9.0)          # a second command on clutch 0 in this step
    assert b.extra == 1
    assert b.receive(2, 0.25) and b.ready()
    assert b.commands() == [1.0, 0.5, 0.25]
    b.begin(1, wall_s=0.001)
    assert not b.ready() and b.fault_steps == 0


def test_step_barrier_faults_the_whole_joint_and_rearms():
    b = StepBarrier(JOINT_OF, timeout_s=2.0)
    b.begin(0, 0.0)
    b.receive(0, 2.0)                      # joint1_pos answered, joint1_neg not
    b.receive(2, 1.0)
    assert b.check_timeout(1.9) == [] and not b.ready()
    assert b.check_timeout(2.1) == [0]     # joint 1 faulted: both of its clutches at 0 A
    assert b.ready() and b.commands() == [0.0, 0.0, 1.0]
    assert b.faults == 1 and b.fault_steps == 1
    # while faulted, joint-1 commands are not applied; joint 2 still answers each step
    b.begin(1, 2.1)
    assert not b.receive(0, 3.0) and b.ignored == 1
    assert not b.ready()
    b.receive(2, 1.5)
    assert b.ready() and b.commands() == [0.0, 0.0, 1.5]
    # one joint-1 clutch alone does not re-arm it; both in one step do, from the next step
    b.begin(2, 2.2)
    b.receive(0, 3.0), b.receive(1, 3.0), b.receive(2, 1.0)
    assert b.commands() == [0.0, 0.0, 1.0]
    assert b.begin(3, 2.3) == [0]
    assert not b.ready()
    b.receive(0, 3.0), b.receive(1, 2.0), b.receive(2, 1.0)
    assert b.commands() == [3.0, 2.0, 1.0]
    assert b.fault_steps == 3


def test_step_barrier_refuses_a_bad_timeout():
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match='lockstep_timeout_s'):
            StepBarrier(JOINT_OF, bad)


def test_sample_set_barrier_waits_for_every_source_and_the_stamped_setpoint():
    b = SampleSetBarrier(n_sources=4, n_joints=2)
    for src in range(3):
        b.sample(src, 0)
    assert b.due() is None                 # /joint_states of step 0 missing
    b.sample(3, 0)
    assert b.due() == 0                    # no stamped stream: the held value applies
    assert b.take(0, [1.5, 0.0]) == [1.5, 0.0]
    assert b.due() is None                 # step 0 is answered once only
    b.setpoint(0, 1_000_000, 2.0)          # a stamped stream for joint 1, ahead of the samples
    b.setpoint(0, 2_000_000, 3.0)
    for src in range(4):
        b.sample(src, 1_000_000)
    assert b.due() == 1_000_000
    assert b.take(1_000_000, [9.0, 0.5]) == [2.0, 0.5]
    for src in range(4):
        b.sample(src, 3_000_000)
    assert b.due() is None                 # joint 1's setpoint of t = 3 ms not in yet
    b.setpoint(0, 3_000_000, 4.0)
    assert b.due() == 3_000_000 and b.take(3_000_000, [0.0, 0.0]) == [4.0, 0.0]
    assert b.setpoints[0] == {}            # older buffered setpoints dropped
    b.setpoint(0, 2_000_000, 1.0)          # a setpoint for a past step is ignored
    assert b.setpoints[0] == {}


def test_a_stream_that_begins_ahead_holds_no_step_before_its_first():
    """A reference that begins after a calibration (its first setpoint stamped ahead) leaves
    the steps before it to the held value; awaited from a step on (await_stream), that step
    waits for it."""
    b = SampleSetBarrier(n_sources=1, n_joints=2)
    b.setpoint(0, 5_000_000, 2.0)          # the stream begins at t = 5 ms
    for k in range(5):
        b.sample(0, k * 1_000_000)
        assert b.due() == k * 1_000_000 and b.take(k * 1_000_000, [0.0, 0.0]) == [0.0, 0.0]
    b.sample(0, 5_000_000)
    assert b.take(b.due(), [0.0, 0.0]) == [2.0, 0.0]
    b.await_stream(1)                      # joint 2's stream awaited from the next step
    b.sample(0, 6_000_000)
    b.setpoint(0, 6_000_000, 3.0)
    assert b.due() is None                 # joint 2's setpoint of 6 ms not in yet
    b.setpoint(1, 6_000_000, -1.0)
    assert b.take(b.due(), [0.0, 0.0]) == [3.0, -1.0]


def test_catch_up_counts_due_steps_and_gives_up_beyond_the_bound():
    c = CatchUp(0.001, max_steps=1, lead=1)
    assert c.due(10.0) == 1 and c.done == 1          # sample 0 at the first call
    assert c.due(10.0015) == 1 and c.done == 2
    assert c.due(10.0055) == 1                       # 4 due, 1 taken, 3 given up
    assert (c.overruns, c.skipped, c.done) == (1, 3, 6)
    c5 = CatchUp(0.001, max_steps=5, t0_s=0.0)
    assert c5.due(0.0035) == 3 and c5.due(0.0036) == 1 and c5.done == 4


def test_command_latch_takes_commands_before_the_latch_point():
    latch = CommandLatch(1, 0.001, t0_s=0.0)
    out = [0.0]
    for k in range(200):                  # answers arrive 0.2 ms into every period
        latch.receive(0, float(k), k * 0.001 + 0.0002)
    latch.latch(0.2002, out)              # latch point half a period from the arrivals
    assert out[0] == 199.0
    latch.receive(0, 500.0, 0.2002)
    latch.latch(0.2004, out)              # arrived after the latch point of this tick
    assert out[0] == 199.0
    latch.latch(0.2012, out)
    assert out[0] == 500.0


def test_burst_stamps_spread_back_and_stay_strictly_increasing():
    assert burst_stamps_ns(10_000_000, 3, 1_000_000, 0) == [8_000_000, 9_000_000, 10_000_000]
    s = burst_stamps_ns(10_000_000, 3, 1_000_000, 9_500_000)
    assert s == [9_501_000, 9_502_000, 10_000_000]


def test_stale_hold_reports_transitions():
    h = StaleHold(2, 0.1)
    assert h.stale == [True, True]
    h.receive(0, 1.0)
    assert h.update(1.05) == ([], [0]) and h.stale == [False, True]
    assert h.update(1.2) == ([0], []) and h.stale == [True, True]
