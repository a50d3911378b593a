"""Calibration before sensorless control: the fit from samples (control/calibration.py), the
procedure step by step (control/calibration_procedure.py) and on the plant
(experiments/calibrate.py), the file, and what calibrated controllers do. No ROS processes here."""
from __future__ import annotations

import numpy as np
import pytest

from mr_actuator_ros.control import AdaptiveController, load_controller_params
from mr_actuator_ros.control.calibration import (Calibration, TabulatedCurve, fit_curve,
                                                 isotonic, load_calibration)
from mr_actuator_ros.experiments.calibrate import calibrate, evaluate, held_out_fluid
from mr_actuator_ros.model import FluidCurve, load_plant_params
from mr_actuator_ros.tools import calibrate as calibrate_tool


@pytest.fixture(scope='module')
def plant():
    return load_plant_params()


@pytest.fixture(scope='module')
def bench_cal():
    return calibrate('bench', seed=0)


def test_isotonic_is_the_monotone_least_squares_fit():
    y = np.array([1.0, 3.0, 2.0, 2.0, 5.0, 4.0])
    np.testing.assert_allclose(isotonic(y), [1.0, 7 / 3, 7 / 3, 7 / 3, 4.5, 4.5])
    z = np.sort(np.random.default_rng(1).normal(size=50))
    np.testing.assert_allclose(isotonic(z), z)


def test_fit_recovers_a_curve_of_another_shape_from_noisy_branches():
    """Samples of a curve the base curve does not have (another shape), with the two ramp
    branches offset in opposite directions (a lagging measurement): the fit averages the
    branches and finds the curve to well under the branch offset."""
    base = FluidCurve(0.32, 1.0)
    true = FluidCurve(0.32, 1.0, shape=((2e4, 8e4), (0.8, 1.1)))
    rng = np.random.default_rng(0)
    b = np.concatenate([np.linspace(0, 0.9, 5000), np.linspace(0.9, 0, 5000)])
    rising = np.arange(b.size) < 5000
    offset = np.where(rising, -300.0, 300.0)                 # Pa, +-1 % of full scale
    tau = true.tau_y(b) + offset + rng.normal(0, 100.0, b.size)
    grid, table, bmax, resid = fit_curve(b, tau, rising, base)
    assert bmax == pytest.approx(0.9, abs=0.01)
    inside = (grid > 0.05) & (grid < 0.88)
    err = table[inside] - true.tau_y(grid[inside])
    assert np.max(np.abs(err)) < 120.0                       # Pa: far below the 300 Pa offset
    assert np.all(np.diff(table) >= 0)
    uncal = base.tau_y(grid[inside]) - true.tau_y(grid[inside])
    assert np.max(np.abs(uncal)) > 10 * np.max(np.abs(err))
    assert 250.0 < resid < 400.0                             # the branches' spread remains in it


def test_fit_refuses_too_little_data():
    with pytest.raises(ValueError, match='fewer than 3'):
        fit_curve(np.full(20, 0.001), np.zeros(20), np.ones(20, bool), FluidCurve(0.32))


def test_bench_calibration_removes_the_bias(plant, bench_cal):
    c = plant.bench.clutch
    cal = bench_cal.clutches['bench']
    assert abs(cal.hall_zero_t - c.hall_offset_t) < 1e-3       # T: the zero is found within 1 mT
    before, after = evaluate(None, c, 35.0), evaluate(cal, c, 35.0)
    assert abs(before['op_error_nm']) > 0.5                    # the shape + offset error, N*m
    assert abs(after['op_error_nm']) < 0.1
    assert after['rms_error_nm'] < 0.1 * before['rms_error_nm']
    # a fluid the calibration never saw: the calibrated curve is off again
    ho = evaluate(cal, c, 35.0, held_out_fluid(c, plant))
    assert ho['rms_error_nm'] > 5 * after['rms_error_nm']


def test_calibration_is_deterministic_and_survives_its_file(tmp_path, bench_cal):
    again = calibrate('bench', seed=0)
    np.testing.assert_array_equal(again.clutches['bench'].tau_pa,
                                  bench_cal.clutches['bench'].tau_pa)
    path = tmp_path / 'cal.yaml'
    bench_cal.save(path)
    back = load_calibration(path, 'bench')
    a, b = bench_cal.clutches['bench'], back.clutches['bench']
    assert b.hall_zero_t == pytest.approx(a.hall_zero_t, abs=1e-12)
    np.testing.assert_array_equal(b.tau_pa, a.tau_pa)           # exact: runs from it agree
    np.testing.assert_array_equal(b.b_grid_t, a.b_grid_t)
    with pytest.raises(ValueError, match="'bench' plant, not of the 'arm'"):
        load_calibration(path, 'arm')


@pytest.mark.parametrize('change, message', [
    (lambda t: t.replace('format: mr_actuator_ros/calibration-1', 'format: x'),
     'not a calibration'),
    (lambda t: t.replace('hall_zero_t:', 'hall_zero:'), 'hall_zero_t'),
    (lambda t: t.replace('tau_pa: [0.0,', 'tau_pa: [.nan,'), 'NaN'),
    (lambda t: t.replace('tau_pa: [0.0,', 'tau_pa: [9.0e+9,'), 'must not decrease'),
    (lambda t: t + '\n  bad: [', 'not YAML'),
])
def test_malformed_calibration_files_are_refused_by_name(tmp_path, bench_cal, change, message):
    path = tmp_path / 'cal.yaml'
    bench_cal.save(path)
    path.write_text(change(path.read_text()))
    with pytest.raises(ValueError, match=message) as exc:
        load_calibration(path)
    assert str(path) in str(exc.value)
    with pytest.raises(ValueError, match='cannot read'):
        load_calibration(tmp_path / 'missing.yaml')


def test_per_lane_curves_in_the_adaptive_controller(plant):
    """Lane j reads its own curve: two lanes given the same curve as one shared curve agree;
    a lane given a curve 10 % stronger estimates 10 % more yield torque at the same field."""
    cp = load_controller_params(plant='arm').adaptive
    c = plant.arm.clutches[0]
    base = c.fluid_datasheet
    b, tau, _ = base.table()
    strong = TabulatedCurve(b, 1.1 * tau)
    args = dict(p1_m3=c.p1_m3, p2_nm_s=0.0, dt_s=1e-3, n=2, current_limit_a=3.0)
    shared = AdaptiveController(cp, fluid=base, **args)
    lanes = AdaptiveController(cp, fluid=[base, strong], **args)
    field = np.array([0.4, 0.4])
    zero = np.zeros(2)
    shared.step(field, zero, zero, zero)
    lanes.step(field, zero, zero, zero)
    assert lanes.estimate_nm[0] == shared.estimate_nm[0]
    assert lanes.estimate_nm[1] == pytest.approx(1.1 * shared.estimate_nm[1], rel=1e-3)
    with pytest.raises(ValueError, match='one curve or one per lane'):
        AdaptiveController(cp, fluid=[base] * 3, **args)
    with pytest.raises(ValueError, match='one B grid'):
        AdaptiveController(cp, fluid=[base, TabulatedCurve(b[::2], tau[::2])], **args)


def test_arm_calibration_and_the_cli(tmp_path, capsys, plant):
    out = tmp_path / 'arm.yaml'
    assert calibrate_tool.main(['--plant', 'arm', '--out', str(out), '--json',
                                str(tmp_path / 'rep.json')]) == 0
    text = capsys.readouterr().out
    assert 'joint1_pos' in text and 'held out' in text
    cal = load_calibration(out, 'arm')
    assert (isinstance(cal, Calibration) and
            sorted(cal.clutches) == ['joint1_neg', 'joint1_pos', 'joint2'])
    for c in plant.arm.clutches:
        e = evaluate(cal.clutches[c.name], c, 3.0)
        assert abs(e['op_error_nm']) < 0.03 and e['rms_error_nm'] < 0.05, (c.name, e)
    assert calibrate_tool.main(['--plant', 'arm', '--out', str(out)]) == 2      # never overwritten


def test_calibrated_arm_loop_batches_lane_by_clutch(plant):
    """ArmTorqueLoop with a calibration and n = 2 arms: lane 3*j + k runs clutch k's curve and
    Hall zero, as the single-arm loop does."""
    from mr_actuator_ros.control.arm_loop import ArmTorqueLoop
    cal = calibrate('arm', ramp_s=4.0)
    cp = load_controller_params(plant='arm')
    one = ArmTorqueLoop('adaptive', plant.arm, cp, 1e-3, n=1, calibration=cal)
    two = ArmTorqueLoop('adaptive', plant.arm, cp, 1e-3, n=2, calibration=cal)
    raw = ArmTorqueLoop('adaptive', plant.arm, cp, 1e-3, n=1)
    field = np.array([[0.31, 0.12, 0.45]])
    slip = np.full((1, 3), 20.0)
    sp = np.array([[2.0, 0.0]])
    for _ in range(5):
        a = one.step(sp, field, slip).copy()
        b = two.step(np.vstack([sp, sp]), np.vstack([field, field]),
                     np.vstack([slip, slip])).copy()
        raw.step(sp, field, slip)
    np.testing.assert_array_equal(b[0], a[0])
    np.testing.assert_array_equal(b[1], a[0])
    np.testing.assert_array_equal(two.estimate_nm[1], one.estimate_nm[0])
    assert not np.allclose(one.estimate_nm, raw.estimate_nm)      # the calibration is in use
    assert one.hall_zero_t.tolist() == [cal.clutches[c.name].hall_zero_t
                                        for c in plant.arm.clutches]


def test_older_plant_file_without_shape_or_held_out_still_loads(tmp_path):
    from mr_actuator_ros.config import config_path
    text = config_path('plant.yaml').read_text()
    start = text.index('  true_points:')
    end = text.index('magnetics:')
    old = tmp_path / 'plant.yaml'
    old.write_text(text[:start] + text[end:])
    pp = load_plant_params(old)
    assert pp.arm.clutches[0].fluid_true.shape is None
    assert pp.fluid_held_out['tau_scale'] == 1.0


def test_the_procedure_runs_step_by_step_as_a_node_would_drive_it():
    """control/calibration_procedure.py one step at a time, its sample from the plant each step
    (as torque_controller gets it over topics): the phases in order per clutch, progress to
    1.0, only the commanded clutch ramped, and the same calibration calibrate() gives."""
    from mr_actuator_ros.control.calibration_procedure import CalibrationProcedure
    from mr_actuator_ros.model import ArmPlant, load_plant_params
    from mr_actuator_ros.model.clutch import CLUTCH_DIR, CLUTCH_JOINT
    settings = dict(ramp_s=2.0, demag_s=0.5, zero_s=0.1)
    arm = load_plant_params().arm
    plant = ArmPlant(arm, n=1, seed=4, mode='blocked')
    proc = CalibrationProcedure(arm.clutches, CLUTCH_JOINT, CLUTCH_DIR, plant.dt_s, **settings)
    seen, last = [], -1.0
    with pytest.raises(RuntimeError, match='not done'):
        proc.result()
    while not proc.done:
        if not seen or seen[-1] != (proc.clutch, proc.phase):
            seen.append((proc.clutch, proc.phase))
        i = proc.command()
        if proc.phase == 'ramp':          # the others at 0 A
            k = [c.name for c in arm.clutches].index(proc.clutch)
            assert (np.all(np.delete(i, k) == 0.0) and
                    0.0 <= i[k] <= arm.clutches[k].current_limit_a)
        plant.step(i[None, :])
        m = plant.measure()
        proc.observe(m.field_t[0], m.load_cell_nm[0])
        assert proc.fraction_done > last
        last = proc.fraction_done
    assert last == 1.0 and proc.phase == 'done'
    assert seen == [(c.name, ph) for c in arm.clutches for ph in ('demagnetise', 'zero', 'ramp')]
    with pytest.raises(RuntimeError, match='done'):
        proc.command()
    ours, offline = proc.result(seed=4), calibrate('arm', seed=4, **settings)
    for c in arm.clutches:
        a, b = ours.clutches[c.name], offline.clutches[c.name]
        assert a.hall_zero_t == b.hall_zero_t and np.array_equal(a.tau_pa, b.tau_pa)
    with pytest.raises(ValueError, match='ramp_s must be > 0'):
        CalibrationProcedure(arm.clutches, CLUTCH_JOINT, CLUTCH_DIR, 1e-3, ramp_s=0.0)


def test_the_lab_day_twin_calibrates_its_own_plant_as_calibrate_does():
    """run_closed_loop(calibrate_first=...): the procedure on the run's plant (as the
    torque_controller's calibrate_at_start) gives calibrate()'s calibration, and the plant
    is left for the run; procedure_steps counts the procedure's samples."""
    from mr_actuator_ros.control.calibration_procedure import CalibrationProcedure, procedure_steps
    from mr_actuator_ros.experiments.offline import calibrate_on
    from mr_actuator_ros.model import ArmPlant, load_plant_params
    from mr_actuator_ros.model.clutch import CLUTCH_DIR, CLUTCH_JOINT
    settings = {'ramp_s': 1.0, 'demag_s': 0.2, 'zero_s': 0.1}
    arm = load_plant_params().arm
    proc = CalibrationProcedure(arm.clutches, CLUTCH_JOINT, CLUTCH_DIR, arm.dt_s, **settings)
    assert proc.total_steps == procedure_steps(3, arm.dt_s, **settings) == 3 * 1300
    plant = ArmPlant(arm, n=1, seed=7, mode='blocked')
    ours, theirs = (calibrate_on(plant, arm.clutches, **settings),
                    calibrate('arm', seed=7, **settings))
    for name, c in theirs.clutches.items():
        assert ours.clutches[name].hall_zero_t == c.hall_zero_t
        assert np.array_equal(ours.clutches[name].tau_pa, c.tau_pa)
