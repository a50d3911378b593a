"""torque_controller's runtime without ROS: realtime ticks (catch-up, stale-field hold, setpoint
timeout) and lockstep samples (one per step, once every input of the step is in)."""
import math

import numpy as np
import pytest

from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
from mr_actuator_ros.model import CLUTCHES, load_plant_params
from mr_actuator_ros.runtime.controller import ERROR, controller_runtime

DT = 1e-3
VEL = [0.0, 0.0, 20.0]        # joint1, joint2, motor velocities, rad/s


def _runtime(lockstep: bool, **kw):
    arm = load_plant_params().arm
    loop = ArmTorqueLoop('adaptive', arm, load_controller_params(plant='arm'), DT, n=1)
    args = dict(timing='lockstep' if lockstep else 'realtime', max_catch_up_steps=5,
                field_timeout_s=0.1,
                setpoint_timeout_s=0.0, watchdog_s=1.0, start_s=0.0)
    args.update(kw)
    return controller_runtime(loop, DT, **args)


def _feed(rt, now, stamp_ns, z=0.05, fields=None, load_cells=(0.0, 0.0)):
    f = [z] * len(CLUTCHES) if fields is None else fields
    return rt.sensors(f, VEL, load_cells, stamp_ns * 1e-9, stamp_ns, now)


def test_realtime_catch_up_and_stale_hold():
    rt = _runtime(False)
    _feed(rt, 0.0, 0)
    rt.setpoint_in(0, 3.0, 0.0)
    cur, went, back = rt.tick(0.0, 0.0)
    assert back == [0, 1, 2] and went == [] and rt.samples == 1
    assert cur[0, 0] > 0.0                              # joint 1 pulls its positive clutch
    rt.tick(0.0045, 0.0045)                             # a late callback takes the missed samples
    assert rt.samples == 5 and rt.caught_up == 3
    rt.tick(0.05, 0.05)                                 # beyond max_catch_up_steps: dropped,
                                                        # counted
    assert rt.catch_up.overruns == 1 and rt.catch_up.skipped > 0
    # joint1_neg's field stops (NaN, as a failed Hall reads): after field_timeout_s both joint-1
    # clutches are held at 0 A
    assert _feed(rt, 0.2, 200_000_000, fields=[0.05, math.nan, 0.05]) == 1
    cur, went, back = rt.tick(0.2, 0.2)
    assert went == [1] and rt.hold[0].tolist() == [False, True, False]
    assert cur[0, 0] == 0.0 and cur[0, 1] == 0.0
    levels = [lvl for lvl, _, _ in rt.diagnostics(0.3)]
    assert levels[:2] == [ERROR, ERROR] and levels[2] != ERROR   # the stale one and its partner


def test_non_finite_inputs_are_refused():
    rt = _runtime(False)
    _feed(rt, 0.0, 0, z=0.07)
    assert rt.sensors([math.nan] * 3, [math.nan, 0.0, 0.0], [math.inf, 0.0], 0.0, 0, 0.0) == 5
    assert rt.field_t[0].tolist() == [0.07] * 3         # held
    assert rt.slip[0].tolist() == [20.0, 20.0, 20.0]    # held
    assert rt.non_finite_inputs == 5
    assert not rt.setpoint_in(1, math.inf, 0.0)
    assert rt.refused_setpoints == 1


def test_lockstep_one_sample_per_step_when_every_input_is_in():
    rt = _runtime(True)
    rt.stamped_setpoint(0, 0, 2.0)
    rt.stamped_setpoint(1, 0, 1.0)
    assert rt.lockstep_sample(0.0) is None              # step 0's sample still missing
    _feed(rt, 0.0, 0, load_cells=(0.1, 0.2))
    cur, stamp = rt.lockstep_sample(0.0)
    assert stamp == 0 and rt.setpoint[0].tolist() == [2.0, 1.0]
    assert rt.load_cell[0].tolist() == [0.1, 0.2]
    assert rt.lockstep_sample(0.0) is None              # answered once
    assert _feed(rt, 0.0, 0, z=0.9) == -1 and rt.field_t[0, 0] == 0.05   # step 0 again: not taken
    assert rt.stale_samples == 1
    _feed(rt, 0.001, 1_000_000)
    assert rt.lockstep_sample(0.001) is None            # step 1's stamped setpoints missing
    rt.stamped_setpoint(0, 1_000_000, 2.0)
    rt.stamped_setpoint(1, 1_000_000, 1.0)
    assert rt.lockstep_sample(0.001)[1] == 1_000_000 and rt.samples == 2
    checks = [rt.watchdog(0.1 * i) for i in range(1, 16)]   # every 0.1 s, as the node
    assert not any(checks[:10]) and checks[-1]          # no sample for watchdog_s: 0 A
    assert rt.diagnostics(1.5)[0][0] == ERROR
    rows = rt.state_rows(cur, 3)
    assert np.isfinite(np.array(rows[:-1])[:, :5]).all()
    assert rows[-1] == rt.loop.joint_des_nm[0].tolist()     # the prefiltered joint setpoints


def test_setpoint_timeout_and_held_float_setpoints_in_lockstep():
    from mr_actuator_ros.runtime.controller import START_RAMP_S
    rt = _runtime(False, setpoint_timeout_s=0.05)
    # the fields fresh from t = 0: the setpoint scaled up from 0 over START_RAMP_S (soft start)
    for t, want in ((0.0, 0.0), (START_RAMP_S / 2, 1.5), (START_RAMP_S, 3.0)):
        _feed(rt, t, round(t * 1e9))
        rt.setpoint_in(0, 3.0, t)
        rt.tick(t, t)
        assert rt.setpoint[0, 0] == pytest.approx(want, abs=1e-12), t
    _feed(rt, START_RAMP_S + 0.1, round((START_RAMP_S + 0.1) * 1e9))
    rt.tick(START_RAMP_S + 0.1, START_RAMP_S + 0.1)     # no setpoint for > 0.05 s: 0 N*m
    assert rt.setpoint[0, 0] == 0.0
    ls = _runtime(True)
    ls.setpoint_in(1, 1.5, 0.0)                         # a Float64 setpoint: held for the next
                                                        # step
    _feed(ls, 0.0, 0)
    ls.stamped_setpoint(0, 0, 2.0)
    ls.lockstep_sample(0.0)
    assert ls.setpoint[0].tolist() == [2.0, 1.5]


def _settings() -> dict:
    """torque_controller's settings as LoopFactory reads them (lockstep: the paper's gains)."""
    from mr_actuator_ros.runtime.controller import default_gains
    p = {'plant_config': '', 'controller_config': '', 'pid_scenario': '2dof_sine_1hz',
         'pid_gains_file': '', 'mode': 'adaptive', 'supervisor': True, 'field_timeout_s': 0.1,
         'setpoint_timeout_s': 0.0, 'calibration_file': ''}
    p.update(default_gains(p, lockstep=True))
    return p


def test_loop_factory_refuses_a_mode_switch_while_tripped():
    """A change is checked (nothing changed if refused), then applied."""
    import pytest

    from mr_actuator_ros.runtime.controller import LoopFactory
    p = _settings()
    assert p['deployment'] == 'paper'
    f = LoopFactory(p)
    rt = _runtime(True)
    rt.loop = f.warm(p, DT, None)
    assert rt.loop.gains['a_per_s'] == p['a_per_s']

    def change(**changes):
        f.check(rt, {**p, **changes}, changes)
        return f.apply(rt, {**p, **changes}, changes)
    assert change(a_per_s=700.0) is False
    assert rt.loop.gains['a_per_s'] == 700.0
    rt.loop.supervisor.tripped[:] = True
    with pytest.raises(ValueError, match='tripped'):
        f.check(rt, {**p, 'mode': 'pid'}, {'mode': 'pid'})
    assert rt.loop.mode == 'adaptive'
    rt.loop.rearm()
    assert change(mode='pid') is True and rt.loop.mode == 'pid'
    with pytest.raises(ValueError):
        f.check(rt, {**p, 'calibration_file': '/nonexistent/calibration.yaml'},
                {'calibration_file': '/nonexistent/calibration.yaml'})
    assert rt.loop.mode == 'pid' and f.calibration is None


def test_loop_factory_refuses_a_calibration_without_every_clutch(tmp_path):
    """A calibration file is read, and checked to hold every clutch, before the change is taken:
    a file without joint2's curve is refused there, and the loops keep theirs."""
    import pytest
    import yaml

    from mr_actuator_ros.experiments.calibrate import calibrate
    from mr_actuator_ros.runtime.controller import LoopFactory
    p = _settings()
    f = LoopFactory(p)
    rt = _runtime(True)
    rt.loop = f.warm(p, DT, None)
    whole, part = tmp_path / 'whole.yaml', tmp_path / 'part.yaml'
    calibrate('arm', ramp_s=2.0, demag_s=0.5, zero_s=0.1).save(whole)
    doc = yaml.safe_load(whole.read_text())
    del doc['clutches']['joint2']
    part.write_text(yaml.safe_dump(doc))
    with pytest.raises(ValueError, match='joint2'):
        f.check(rt, {**p, 'calibration_file': str(part)}, {'calibration_file': str(part)})
    assert f.calibration is None
    f.check(rt, {**p, 'calibration_file': str(whole)}, {'calibration_file': str(whole)})
    assert f.apply(rt, {**p, 'calibration_file': str(whole)},
                   {'calibration_file': str(whole)}) is True
    assert f.calibration is not None and rt.loop.mode == 'adaptive'


def test_the_watchdog_does_not_count_a_pause_of_its_own_process():
    """A watchdog check far later than its 0.1 s period: this process (or the machine) was
    paused, and the samples queued meanwhile are still to be read; it trips only on a silence
    it was running through."""
    rt = _runtime(True)
    _feed(rt, 0.0, 0)
    assert not rt.watchdog(0.1)
    assert not rt.watchdog(3.1)                          # held 3 s (watchdog_s 1 s)
    assert not any(rt.watchdog(3.1 + 0.1 * i) for i in range(1, 8))
    assert rt.watchdog(4.1) and rt.watchdog_tripped      # then 1.2 s of silence while running


def test_a_watchdog_late_by_jitter_still_trips():
    """Checks 0.4 s apart (a starved process, not a held one) count in full: a silent
    simulation is still found."""
    rt = _runtime(True)
    _feed(rt, 0.0, 0)
    assert not any(rt.watchdog(0.4 * i) for i in range(1, 3))
    assert rt.watchdog(1.2)


@pytest.mark.parametrize('lockstep', [False, True])
def test_a_cancelled_calibration_ramps_its_currents_down_before_the_loops(lockstep, tmp_path):
    """A calibration cancelled at its peak current: the coils ramp from it to 0 A at
    HANDOVER_A_PER_S (0.03 A per sample here), then the loops answer; a finished run's last
    command (0 A) needs no ramp."""
    from mr_actuator_ros.runtime.calibration import CalibrationRun
    from mr_actuator_ros.runtime.controller import HANDOVER_A_PER_S, HANDOVER_MAX_S
    rt = _runtime(lockstep)
    run = CalibrationRun(load_plant_params().arm, DT, tmp_path / 'c.yaml',
                         demag_s=0.5, zero_s=0.1, ramp_s=1.5)
    rt.calibration = run

    def sample(k):
        _feed(rt, k * DT, k * 1_000_000, load_cells=(0.5, 0.5))
        if lockstep:
            out = rt.lockstep_sample(k * DT)
            return None if out is None else out[0][0]
        return rt.tick(k * DT, k * DT)[0][0]
    currents = [sample(k) for k in range(20)]       # into the demagnetisation: up to 3 A
    peak = np.abs(currents[-1]).max()
    assert peak > 1.0, currents[-1]
    run.abort_reason = 'canceled'
    falls, k = [], 20
    while rt.calibration is not None or rt.handover is not None:
        prev, cur = currents[-1], sample(k)
        currents.append(cur)
        falls.append(np.max(np.abs(prev) - np.abs(cur)))
        k += 1
    assert rt.calibration_ended is run and rt.calibration is None
    assert np.all(currents[-1] == 0.0)                 # the handover's last: 0 A on every clutch
    assert max(falls) <= HANDOVER_A_PER_S * DT + 1e-12, max(falls)
    assert len(falls) <= round(HANDOVER_MAX_S / DT)
    assert sample(k) is not None                      # then the loops answer
