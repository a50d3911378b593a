"""Lane groups (model/plant.py): one batched plant whose lanes are different plants. Each lane
reads, to the bit, what a plant of its group alone reads, for the arm blocked and free and the
bench; the calibration, the tuner and the closed loop over lane groups give each plant what it
gives alone; and groups that do not share what one plant must share are refused by name."""
import dataclasses

import numpy as np
import pytest

from mr_actuator_ros.analysis.metrics import rmse
from mr_actuator_ros.control import PidGains
from mr_actuator_ros.experiments.calibrate import calibrate, calibrate_many
from mr_actuator_ros.experiments.offline import run_closed_loop
from mr_actuator_ros.experiments.tuning import tune_pid, tune_pid_many
from mr_actuator_ros.model import ArmPlant, BenchPlant, load_plant_params
from mr_actuator_ros.model.profiles import with_load_cell_noise_floor, with_mount

FIELDS = ('field_t', 'load_cell_nm', 'joint_pos_rad', 'joint_vel_rad_s', 'motor_pos_rad',
          'motor_vel_rad_s')


def _variants():
    """Three plants differing in every per-plant value: fluid, amplifier, Hall offset and noise,
    load-cell stiffness and noise, held-mode damping, motor speed."""
    pp0 = load_plant_params()

    def vary(pp, k):
        def clutch(c):
            return dataclasses.replace(
                c, fluid_true=c.fluid_true.perturbed(1.0 + 0.03 * k, 1.0 - 0.01 * k),
                amp_bandwidth_hz=c.amp_bandwidth_hz * (1.0 + 0.2 * k),
                hall_offset_t=c.hall_offset_t + 5e-4 * k)
        hall = dataclasses.replace(pp.arm.hall, noise_std_t=pp.arm.hall.noise_std_t * (1 + k))
        arm = dataclasses.replace(pp.arm, clutches=tuple(clutch(c) for c in pp.arm.clutches),
                                  hall=hall,
                                  motor_speed_rad_s=pp.arm.motor_speed_rad_s * (1 + .1 * k))
        bench = dataclasses.replace(pp.bench, clutch=clutch(pp.bench.clutch), hall=hall,
                                    motor_speed_rad_s=pp.bench.motor_speed_rad_s * (1 - .1 * k))
        out = dataclasses.replace(pp, arm=arm, bench=bench)
        out = with_mount(out, stiffness_factor=1.0 - 0.2 * k, damping_ratio=0.03 + 0.02 * k)
        return with_load_cell_noise_floor(out, 0.05 * k)
    return [vary(pp0, k) for k in range(3)]


@pytest.fixture(scope='module')
def variants():
    return _variants()


@pytest.mark.parametrize('mode', ['blocked', 'free'])
def test_each_lane_of_a_grouped_arm_reads_what_its_plant_alone_reads(variants, mode):
    seeds = [11, 12, 13]
    grouped = ArmPlant([p.arm for p in variants], n=2, seed=seeds, mode=mode)
    alone = [ArmPlant(p.arm, n=2, seed=s, mode=mode) for p, s in zip(variants, seeds)]
    assert grouped.n == 6 and [sl.start for sl in grouped.lane_groups] == [0, 2, 4]
    rng = np.random.default_rng(0)
    differ = np.zeros(3, bool)
    for _ in range(600):
        cmd = rng.uniform(0.0, 2.5, (6, 3))
        grouped.step(cmd)
        mg = grouped.measure()
        for g, p in enumerate(alone):
            p.step(cmd[2 * g:2 * g + 2])
            m = p.measure()
            for f in FIELDS:
                assert np.array_equal(getattr(mg, f)[2 * g:2 * g + 2], getattr(m, f)), (g, f)
            differ[g] |= not np.array_equal(mg.load_cell_nm[2 * g], mg.load_cell_nm[0])
    assert differ[1:].all()                    # the groups are different plants
    if mode == 'blocked':
        f = [grouped.mode_frequencies_hz(lane=2 * g) for g in range(3)]
        assert f[0][0] > f[1][0] > f[2][0]      # the softer load cells ring lower
        for g, p in enumerate(alone):
            assert np.array_equal(f[g], p.mode_frequencies_hz())
            assert grouped.load_cell_noise_std_nm(lane=2 * g) == p.load_cell_noise_std_nm()
            assert np.array_equal(grouped.hall_noise_std_t(lane=2 * g), p.hall_noise_std_t())


def test_a_grouped_arm_swung_free_then_held_holds_each_lane_as_its_arm_alone(variants):
    """set_mode('blocked') after a free swing: each lane's mount from its own angles, with its
    group's load-cell stiffness and damping, at rest in equilibrium with its torques."""
    grouped = ArmPlant([p.arm for p in variants], n=2, seed=[1, 2, 3], mode='free')
    alone = [ArmPlant(p.arm, n=2, seed=s, mode='free') for p, s in zip(variants, (1, 2, 3))]
    rng = np.random.default_rng(4)
    cmds = [rng.uniform(0.0, 2.5, (6, 3)) for _ in range(300)]
    for k, cmd in enumerate(cmds):
        if k == 150:
            grouped.set_mode('blocked')
            for p in alone:
                p.set_mode('blocked')
        grouped.step(cmd)
        for g, p in enumerate(alone):
            p.step(cmd[2 * g:2 * g + 2])
    for g, p in enumerate(alone):
        for f in FIELDS:
            assert np.array_equal(getattr(grouped.measure(), f)[2 * g:2 * g + 2],
                                  getattr(p.measure(), f)), (g, f)
        for lane in (0, 1):
            assert np.array_equal(grouped.mode_frequencies_hz(lane=2 * g + lane),
                                  p.mode_frequencies_hz(lane=lane))


def test_a_grouped_bench_reads_what_each_bench_alone_reads(variants):
    grouped = BenchPlant([p.bench for p in variants], n=2, seed=[1, 2, 3])
    alone = [BenchPlant(p.bench, n=2, seed=s) for p, s in zip(variants, (1, 2, 3))]
    for k in range(400):
        cmd = np.full((6, 1), 2.0 + np.sin(k / 40.0))
        cmd[1::2] *= 0.5
        grouped.step(cmd)
        for g, p in enumerate(alone):
            p.step(cmd[2 * g:2 * g + 2])
            for f in ('load_cell_nm', 'field_t', 'motor_vel_rad_s'):
                assert np.array_equal(getattr(grouped.measure(), f)[2 * g:2 * g + 2],
                                      getattr(p.measure(), f)), (g, f)


def test_groups_that_do_not_share_a_plants_common_values_are_refused(variants):
    pp = variants[0]
    with pytest.raises(ValueError, match='seed: one per lane group'):
        ArmPlant([p.arm for p in variants], n=1, seed=0)
    with pytest.raises(ValueError, match='lane group 1: dt_s'):
        ArmPlant([pp.arm, dataclasses.replace(pp.arm, dt_s=2e-3)], n=1, seed=[0, 1])
    heavy = dataclasses.replace(pp.arm, mass_kg=tuple(2 * m for m in pp.arm.mass_kg))
    with pytest.raises(ValueError, match='lane group 1: the arm geometry'):
        ArmPlant([pp.arm, heavy], n=1, seed=[0, 1])
    with pytest.raises(ValueError, match='empty sequence'):
        BenchPlant([], n=1, seed=[])
    with pytest.raises(ValueError, match='one plant takes one seed'):
        BenchPlant(pp.bench, n=2, seed=[1, 2])
    grouped = ArmPlant([p.arm for p in variants], n=1, seed=[0, 1, 2])
    with pytest.raises(ValueError, match='different speeds'):
        _ = grouped.motor_speed_rad_s
    with pytest.raises(ValueError, match="each group's own speed"):
        grouped.set_motor_speed(10.0)
    with pytest.raises(ValueError, match='2 seeds for 3 plants'):
        calibrate_many('bench', seeds=[0, 1], plant_params=variants)
    # the controller is one for every lane: what it knows of the plant must be shared
    other_lim = dataclasses.replace(pp, bench=dataclasses.replace(
        pp.bench, clutch=dataclasses.replace(pp.bench.clutch, current_limit_a=1.0)))
    with pytest.raises(ValueError, match=r'plant_params\[1\]'):
        run_closed_loop('1dof_multisine_250hz', 'adaptive', plant_params=[pp, other_lim],
                        seed=[0, 1], duration_s=5.0)
    cal = calibrate('bench', seed=0, plant_params=pp)
    with pytest.raises(ValueError, match='a list is for lane groups'):
        run_closed_loop('1dof_multisine_250hz', 'adaptive', plant_params=pp, seed=0,
                        calibration=[cal], duration_s=5.0)
    with pytest.raises(ValueError, match='one per lane group'):
        run_closed_loop('1dof_multisine_250hz', 'adaptive', plant_params=variants,
                        seed=[0, 1, 2], calibration=[cal], duration_s=5.0)
    with pytest.raises(ValueError, match='1 calibrations'):
        tune_pid_many('1dof_multisine_250hz', variants, [cal], seeds=[0, 1, 2],
                      sim_seeds=[0, 1, 2], batch=4, rounds=1, duration_s=5.0)


def test_calibrations_tuning_and_runs_over_lane_groups_are_each_plants_own(variants):
    """The study's stages on three plants at once give each what it gives alone, to the bit."""
    sc, seeds = '1dof_multisine_250hz', [5, 6, 7]
    cals = calibrate_many('bench', seeds=seeds, plant_params=variants)
    for c, p, s in zip(cals, variants, seeds):
        assert _numbers(c) == _numbers(calibrate('bench', seed=s, plant_params=p))
    assert _numbers(cals[0]) != _numbers(cals[2])
    tuned = tune_pid_many(sc, variants, cals, seeds=seeds, sim_seeds=seeds, batch=4, rounds=1,
                          duration_s=5.0, log=lambda *_: None)
    for t, p, c, s in zip(tuned, variants, cals, seeds):
        alone = tune_pid(sc, batch=4, rounds=1, seed=s, sim_seed=s, duration_s=5.0,
                         log=lambda *_: None, plant_params=p, calibration=c)
        assert (t.best, t.best_rmse_nm, t.history) == (alone.best, alone.best_rmse_nm,
                                                       alone.history)
    grouped = run_closed_loop(sc, 'adaptive', plant_params=variants, seed=seeds,
                              calibration=cals, duration_s=5.0, record_params=False)
    gains = PidGains(*(np.array([getattr(t.best, k) for t in tuned])
                       for k in ('kp_a_per_nm', 'ki_a_per_nm_s', 'kd_a_s_per_nm')))
    pid = run_closed_loop(sc, 'pid', plant_params=variants, seed=seeds, calibration=cals,
                          pid_gains=gains, duration_s=5.0, record_params=False)
    assert grouped.calibration == cals and grouped.info['lane_groups'] == 3
    for g, (p, c, s, t) in enumerate(zip(variants, cals, seeds, tuned)):
        alone = run_closed_loop(sc, 'adaptive', plant_params=p, seed=s, calibration=c,
                                duration_s=5.0, record_params=False)
        assert np.array_equal(grouped.measured_nm[g], alone.measured_nm[0])
        assert grouped.rmse_nm()[g] == alone.rmse_nm()[0]
        mine, own = grouped.summary(lane=g), alone.summary()
        for k in ('rmse_nm', 'bias_nm', 'run_ok', 'flags', 'seed', 'max_abs_current_a'):
            assert mine[k] == own[k], k
        pid_alone = run_closed_loop(sc, 'pid', plant_params=p, seed=s, calibration=c,
                                    pid_gains=t.best, duration_s=5.0, record_params=False)
        assert pid.summary(lane=g)['rmse_nm'] == pid_alone.summary()['rmse_nm']
        assert pid.summary(lane=g)['pid_gains'] == pid_alone.summary()['pid_gains'] == \
            dataclasses.asdict(t.best)


def _numbers(cal):
    return {n: (c.hall_zero_t, c.b_fit_max_t, c.tau_pa.tolist(), c.figures, c.b_grid_t.tolist())
            for n, c in cal.clutches.items()}, cal.procedure


def test_a_lanes_rmse_does_not_depend_on_the_batch_around_it():
    """The settle mask's rows come out in Fortran order; each lane's RMSE is still its row's
    alone (a batched study's draw gives what it gives alone)."""
    rng = np.random.default_rng(2)
    t = np.arange(4000) * 1e-3
    err = rng.standard_normal((5, 4000))
    batch = rmse(t, err, np.zeros_like(err), 0.5)
    for j in range(5):
        assert batch[j] == rmse(t, err[j:j + 1], np.zeros((1, 4000)), 0.5)[0]
        assert batch[j] == rmse(t, err[j], np.zeros(4000), 0.5)
