"""The sensitivity of the ranking (`mr_arm experiment --offline --sensitivity`): the net-error
axis is what it says, the JSON/PNG it writes, and bad input refused."""
import json

import numpy as np
import pytest

from mr_actuator_ros.experiments.sensitivity import (clutch_with_net_error, operating_field_t,
                                                     plant_for)
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.tools import experiment


@pytest.fixture(scope='module')
def pp():
    return load_plant_params()


@pytest.mark.parametrize('e', [-0.08, 0.0, 0.04])
def test_net_error_at_the_operating_point_is_the_axis(pp, e):
    """The controllers read curve(B + Hall offset); the true torque at B is (1 + e) times it."""
    for c in pp.arm.clutches + (pp.bench.clutch,):
        op = 35.0 if c.name == 'bench' else 3.0
        b = operating_field_t(c, op)
        assert c.p1_m3 * float(c.fluid_datasheet.tau_y(b)) == pytest.approx(op, rel=1e-3)
        t = clutch_with_net_error(c, e, op)
        seen = float(c.fluid_datasheet.tau_y(b + c.hall_offset_t))
        assert float(t.fluid_true.tau_y(b)) / seen - 1 == pytest.approx(e, abs=1e-9)
        assert t.fluid_true.shape is None and t.fluid_datasheet is c.fluid_datasheet


def test_plant_for_sets_the_mount(pp):
    v = plant_for(pp, 'arm', errors=[0.02, -0.02, 0.02], damping=0.1, stiffness=0.5)
    assert v.arm.blocked_damping_ratio == 0.1
    assert v.arm.load_cell.stiffness_nm_rad == pytest.approx(
        0.5 * pp.arm.load_cell.stiffness_nm_rad)
    assert pp.arm.blocked_damping_ratio == 0.03                     # the shipped one untouched


def test_cli_writes_json_and_png(tmp_path, capsys, monkeypatch):
    import mr_actuator_ros.experiments.sensitivity as sens
    monkeypatch.setattr(sens, 'AXES', {'damping': (0.03, 0.2), 'curve_error': (0.0, 0.08)})
    rc = experiment.main(['--offline', '--sensitivity', '--scenario', '2dof_sine_5hz',
                          '--duration', '4.5', '--draws', '2', '--out', str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / 'sensitivity.json').read_text())[0]
    assert (tmp_path / 'sensitivity.png').stat().st_size > 10_000
    assert res['scenario'] == '2dof_sine_5hz' and res['draws'] == 2 and len(res['signs']) == 2
    assert set(res['axes']) == {'damping', 'curve_error'}
    assert res['operating_point']['torque_nm'] == 3.0 and 'curve_error' in res['axes_defined']
    ce = res['axes']['curve_error']
    for r in ce:
        assert len(r['ratios']) == 2 and np.isfinite(r['ratio_mean'])
    # the sensorless loop cannot see the curve error: it costs the adaptive loop
    assert ce[1]['adaptive_rmse_nm'] > 2 * ce[0]['adaptive_rmse_nm']
    assert 'adaptive < PID in every draw at' in capsys.readouterr().out


def test_cli_refuses_bad_input(tmp_path, capsys):
    assert experiment.main(['--offline', '--sensitivity', '--draws', '0', '--out',
                            str(tmp_path)]) == 2
    assert 'draws' in capsys.readouterr().err
    assert experiment.main(['--offline', '--scenario', 'a', '--scenario', 'b']) == 2
    assert 'one --scenario' in capsys.readouterr().err
    assert experiment.main(['--sensitivity', '--scenario', '2dof_sine_5hz', '--out',
                            str(tmp_path)]) == 2
    assert 'offline' in capsys.readouterr().err
