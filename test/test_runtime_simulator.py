"""arm_sim's runtime without ROS: commands refused/clipped, the realtime steps and their stamps,
the joint-level command timeout, and the lockstep barrier (one step per set of answers, a joint
that stops answering stepped on passive, end_time_s)."""
import math

from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.runtime.simulator import ERROR, OK, LockstepSim, RealtimeSim, sim_runtime


def _runtime(lockstep: bool, **kw) -> LockstepSim | RealtimeSim:
    args = dict(seed=0, mode='blocked', timing='lockstep' if lockstep else 'realtime',
                command_timeout_s=0.1,
                max_catch_up_steps=5, lockstep_timeout_s=0.2, real_time_factor=0.0,
                end_time_s=0.0)
    args.update(kw)
    rt = sim_runtime(load_plant_params().arm, **args)
    rt.start_clock(0.0)
    return rt


def test_realtime_steps_stamps_and_command_timeout():
    rt = _runtime(False)
    assert rt.command(0, math.nan, 0.0) == ('refused', False) and rt.refused[0] == 1
    assert rt.command(0, 1e3, 0.0)[0] == 'clipped' and rt.clipped[0] == 1
    for k in range(3):
        rt.command(k, 1.0, 0.0)
    stamps = list(rt.realtime_steps(0.0035, 10_000_000_000))   # one late callback
    assert len(stamps) == 3 and stamps[-1] == 10_000_000_000   # 3 periods elapsed: 3 steps
    assert all(b - a == 1_000_000 for a, b in zip(stamps, stamps[1:]))
    # joint1_neg's commands stop: after command_timeout_s both joint-1 clutches at 0 A
    rt.command(0, 1.0, 0.2)
    rt.command(2, 1.0, 0.2)
    assert rt.check_timeouts(0.2) == [1] and rt.timeouts[1] == 1
    list(rt.realtime_steps(0.2, 10_200_000_000))
    assert rt.command_a[0].tolist() == [0.0, 0.0, 1.0]
    plant, clutches = rt.diagnostics(0.3)
    assert plant[2]['overruns'] >= 1 and [c[1] for c in clutches][1].startswith('command timeout')


def _checks_until(rt, t0_s, t1_s, period_s=0.01):
    """The node's 10 ms checks from t0_s to t1_s; the last one's result."""
    n = round((t1_s - t0_s) / period_s)
    for i in range(1, n):
        out = rt.check_lockstep(t0_s + i * period_s)
        if out != ([], 0):
            return out
    return rt.check_lockstep(t1_s)


def test_a_paused_machine_is_not_a_silent_controller():
    """A check far later than its 10 ms period: this process (or the whole machine) did not
    run, nor could the controller; the pause does not count toward lockstep_timeout_s, and the
    answers queued meanwhile still count. A controller silent while this process runs is
    faulted after the timeout as ever."""
    rt = _runtime(True)
    rt.begin_step(0.0)
    assert _checks_until(rt, 0.0, 0.1) == ([], 0)
    assert rt.check_lockstep(3.1) == ([], 0)                # held 3 s (> the 0.2 s timeout)
    assert _checks_until(rt, 3.1, 3.15) == ([], 0)          # still 0.05 s of it left
    assert rt.command(0, 1.0, 3.15)[1] is False and rt.command(1, 1.0, 3.15)[1] is False
    assert rt.command(2, 1.0, 3.15) == (None, True)         # the step completes, no fault
    assert rt.barrier.faults == 0
    rt.advance()
    rt.begin_step(3.2)
    faulted, _ = _checks_until(rt, 3.2, 3.5)                # then nobody answers: faulted
    assert sorted(faulted) == [0, 1] and rt.barrier.faults == 2
    rt2 = _runtime(True)                                    # checks 0.1 s apart: jitter
    rt2.begin_step(0.0)
    assert rt2.check_lockstep(0.1) == ([], 0)
    assert sorted(rt2.check_lockstep(0.25)[0]) == [0, 1]    # counted in full


def test_lockstep_barrier_fault_and_end():
    rt = _runtime(True, end_time_s=0.003)
    assert rt.diagnostics(0.0)[0][:2] == (OK, 'waiting for subscribers and the controller')
    assert rt.begin_step(0.0) == (0, [])
    assert rt.command(0, 1.0, 0.0) == (None, False)
    assert rt.command(1, 0.0, 0.0) == (None, False)
    assert rt.command(2, 1.0, 0.0) == (None, True)         # every clutch answered step 0
    assert rt.advance() and rt.k == 1
    assert rt.begin_step(0.001)[0] == 1_000_000
    rt.command(2, 1.0, 0.001)                              # joint 1 silent
    for i in range(1, 21):                                 # the node checks every 10 ms
        assert rt.check_lockstep(0.01 * i) == ([], 0)
    faulted, steps = _checks_until(rt, 0.2, 0.25)
    assert faulted == [0] and steps == 1                   # joint 1 passive, joint 2 answered
    assert rt.diagnostics(0.25)[0][0] == ERROR
    assert rt.advance() and rt.command_a[0].tolist() == [0.0, 0.0, 1.0]
    rt.begin_step(0.26)
    rt.command(2, 1.0, 0.26)
    assert not rt.advance() and rt.finished               # end_time_s: 3 steps
    assert rt.command(2, 1.0, 0.27) == (None, False)


def test_lockstep_non_finite_answers_0_a_and_passive_pacing():
    rt = _runtime(True, real_time_factor=1.0)
    rt.begin_step(10.0)
    assert rt.command(0, math.nan, 10.0) == ('refused', False)   # answers the step, with 0 A
    rt.command(1, 2.0, 10.0)
    assert rt.command(2, 2.0, 10.0) == (None, True)
    rt.advance()
    assert rt.command_a[0].tolist() == [0.0, 2.0, 2.0]
    assert (abs(rt.pace_s(10.0) - 0.001) < 1e-9 and
            rt.pace_s(10.01) == 0.0)  # rtf 1: step 1 at +1 ms
    rt.begin_step(10.001)
    faulted, steps = rt.check_lockstep(10.3)                     # nobody answers
    assert sorted(faulted) == [0, 1] and steps == 1
    rt.advance()
    rt.begin_step(10.3)
    assert rt.check_lockstep(10.3055)[1] == 4    # passive, at the wall clock: 5 periods since its
                                                 # first step
    assert rt.command_a[0].tolist() == [0.0, 0.0, 0.0]


def test_realtime_refused_command_does_not_count_as_alive():
    rt = _runtime(False)
    rt.command(0, 1.0, 0.0)
    rt.command(0, math.nan, 0.15)                    # refused: the clutch's commands still stopped
    assert rt.check_timeouts(0.15) == [0] and rt.timeouts[0] == 1


def test_both_drivers_step_one_core_alike():
    """The timing lives in the drivers only: the same commands for the same number of periods
    leave the core's plant in the same state whichever driver stepped it."""
    import numpy as np
    ls, rt = _runtime(True), _runtime(False)
    for _ in range(5):
        ls.begin_step(0.0)
        for c in range(3):
            ls.command(c, 0.5 + 0.25 * c, 0.0)
        ls.advance()
    for c in range(3):
        rt.command(c, 0.5 + 0.25 * c, 0.0)
    assert len(list(rt.realtime_steps(0.005, 10_000_000_000))) == 5
    a, b = ls.plant.measure(), rt.plant.measure()
    assert ls.command_a.tolist() == rt.command_a.tolist() == [[0.5, 0.75, 1.0]]
    np.testing.assert_array_equal(a.load_cell_nm, b.load_cell_nm)
    np.testing.assert_array_equal(a.field_t, b.field_t)
    assert np.all(a.field_t != 0.0)
    assert ls.core is not rt.core and type(ls.core) is type(rt.core)
