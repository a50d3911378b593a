"""Offline experiments: the JSON of `mr_arm experiment --offline`, determinism, a 10-minute noisy
run that stays bounded, the --offline guard, and a tiny `mr_arm tune-pid`."""
import json

import numpy as np
import pytest
import yaml

from mr_actuator_ros.control import load_controller_params
from mr_actuator_ros.experiments.offline import run_closed_loop
from mr_actuator_ros.tools import experiment, tune_pid

KEYS = {'scenario', 'controller', 'rate_hz', 'duration_s', 'rmse_nm', 'rmse_true_nm', 'settle_s',
        'max_abs_current_a', 'saturated_fraction'}


def test_cli_json_has_the_issue_keys_and_is_deterministic(tmp_path, capsys):
    out = []
    for ctl in ('adaptive', 'adaptive', 'pid'):
        path = tmp_path / f'{ctl}_{len(out)}.json'
        rc = experiment.main(['--offline', '--scenario', '2dof_sine_5hz', '--controller', ctl,
                              '--duration', '4.5', '--seed', '3', '--json', str(path)])
        assert rc == 0
        out.append(json.loads(path.read_text()))
    for d in out:
        assert KEYS <= set(d)
        assert d['rate_hz'] == 1000.0 and d['duration_s'] == 4.5
        assert np.isfinite(d['rmse_nm']) and d['rmse_nm'] < 0.5
    assert out[0]['rmse_nm'] == out[1]['rmse_nm']          # same seed, same result
    assert out[2]['controller'] == 'pid'


def test_without_offline_refuses_clearly(capsys):
    assert experiment.main(['--scenario', '2dof_sine_1hz']) == 2
    assert '--offline' in capsys.readouterr().err
    assert experiment.main(['--offline', '--scenario', 'nope']) == 2
    assert 'unknown scenario' in capsys.readouterr().err


@pytest.mark.long          # 600 simulated seconds: the drift it looks for takes minutes
def test_ten_minutes_under_sensor_noise_stay_bounded():
    r = run_closed_loop('1dof_multisine', 'adaptive', duration_s=600.0, seed=7,
                        param_decimation=1000)
    assert (np.all(np.isfinite(r.current_a)) and np.all(np.isfinite(r.v_hat)) and
            np.all(np.isfinite(r.alpha)))
    late = r.t_s > 540.0
    early = (r.t_s > 4.0) & (r.t_s < 64.0)
    e = r.desired_nm - r.true_nm[0]
    rms_late = np.sqrt(np.mean(e[late] ** 2))
    rms_early = np.sqrt(np.mean(e[early] ** 2))
    assert rms_late < 1.5 * rms_early + 0.05                 # no drift of the tracking
    # parameters bounded: inside the projection's box (controller.yaml bench robust), each
    # alpha_i and |v_hat|, at every logged sample
    rob = load_controller_params(plant='bench').adaptive.robust
    for i, bound in enumerate(rob.alpha_abs_max):
        assert np.max(np.abs(r.alpha[..., i])) <= bound * (1 + 1e-12), i
    v = np.abs(r.v_hat)
    assert np.all((v >= rob.v_hat_min * (1 - 1e-12)) & (v <= rob.v_hat_max * (1 + 1e-12)))
    # parameters settle: the last minute moves them little
    a = r.alpha[0, :, 0, :]
    assert np.all(np.ptp(a[-60:], axis=0) < 0.5 * np.abs(a[-1]).max() + 1.0)   # 1 s apart


def test_tune_pid_writes_gains_with_the_command(tmp_path):
    out = tmp_path / 'gains.yaml'
    rc = tune_pid.main(['--scenario', '2dof_sine_1hz', '--batch', '4', '--rounds', '1',
                        '--duration', '4.5', '--out', str(out)])
    assert rc == 0
    text = out.read_text()
    assert 'mr_arm tune-pid --scenario 2dof_sine_1hz' in text
    g = yaml.safe_load(text)['2dof_sine_1hz']
    assert g['kp_a_per_nm'] > 0 and g['ki_a_per_nm_s'] > 0 and g['rmse_nm'] > 0
