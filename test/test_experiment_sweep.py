"""The datasheet-curve error sweep (`mr_arm experiment --offline --sweep-fluid-error`): the
scaling of every clutch's true-fluid error, the JSON/PNG it writes, and bad input refused."""
import json

import numpy as np
import pytest

from mr_actuator_ros.experiments.sweep import plant_with_fluid_error, shipped_error
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.tools import experiment


@pytest.fixture(scope='module')
def pp():
    return load_plant_params()


def test_error_scaling_keeps_signs_and_proportions(pp):
    ship = shipped_error(pp.arm.clutches)
    assert ship == pytest.approx(0.04)                    # plant.yaml: joint1_pos +4 %
    same, s = plant_with_fluid_error(pp, 'arm', ship)
    assert s == pytest.approx(1.0)
    for a, b in zip(same.arm.clutches, pp.arm.clutches):
        assert a.fluid_true.tau_scale == pytest.approx(b.fluid_true.tau_scale)
        assert a.fluid_true.b_scale == pytest.approx(b.fluid_true.b_scale)
    zero, _ = plant_with_fluid_error(pp, 'arm', 0.0)
    for c in zero.arm.clutches:                           # perfect calibration: true == datasheet
        bb = np.linspace(0.0, 0.9, 7)
        np.testing.assert_allclose(c.fluid_true.tau_y(bb), c.fluid_datasheet.tau_y(bb), rtol=1e-12)
    big, s3 = plant_with_fluid_error(pp, 'arm', 0.12)
    assert s3 == pytest.approx(3.0)
    for a, b in zip(big.arm.clutches, pp.arm.clutches):
        assert a.fluid_true.tau_scale - 1 == pytest.approx(3 * (b.fluid_true.tau_scale - 1))
        assert a.fluid_true.b_scale - 1 == pytest.approx(3 * (b.fluid_true.b_scale - 1))
        assert a.fluid_datasheet is b.fluid_datasheet     # the controllers' curve is untouched
    bench, _ = plant_with_fluid_error(pp, 'bench', 0.08)
    assert bench.bench.clutch.fluid_true.tau_scale == pytest.approx(1 - 0.08)   # shipped -4 %
    with pytest.raises(ValueError, match='fluid error'):
        plant_with_fluid_error(pp, 'arm', -0.01)


def test_cli_writes_sweep_json_and_png(tmp_path, capsys):
    rc = experiment.main(['--offline', '--sweep-fluid-error', '0,0.08', '--scenario',
                          '2dof_sine_5hz', '--duration', '4.5', '--lanes', '2',
                          '--out', str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / 'sweep.json').read_text())
    assert (tmp_path / 'sweep.png').stat().st_size > 10_000
    assert res['scenario'] == '2dof_sine_5hz' and res['lanes'] == 2
    assert [r['fluid_error'] for r in res['rows']] == [0.0, 0.08]
    for r in res['rows']:
        for ctl in ('adaptive', 'pid'):
            assert len(r[ctl]['rmse_nm_lanes']) == 2 and np.isfinite(r[ctl]['rmse_nm'])
        assert r['ratio_adaptive_over_pid'] == pytest.approx(r['adaptive']['rmse_nm'] / r['pid']['rmse_nm'])
    # the sensorless estimate rests on the curve: a larger curve error costs the adaptive loop
    assert res['rows'][1]['adaptive']['rmse_true_nm'] > res['rows'][0]['adaptive']['rmse_true_nm']


def test_cli_refuses_bad_sweep_input(tmp_path, capsys):
    assert experiment.main(['--offline', '--sweep-fluid-error', '0,abc', '--scenario',
                            '2dof_sine_5hz', '--out', str(tmp_path)]) == 2
    assert 'sweep-fluid-error' in capsys.readouterr().err
    assert experiment.main(['--offline', '--sweep-fluid-error', '0.04', '--out', str(tmp_path)]) == 2
    assert '--scenario' in capsys.readouterr().err
    assert experiment.main(['--offline', '--sweep-fluid-error', '-0.1', '--scenario',
                            '2dof_sine_5hz', '--out', str(tmp_path)]) == 2
    assert 'fluid error' in capsys.readouterr().err
