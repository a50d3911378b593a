"""Both topic layouts of a recorded run analyse alike. test/data holds two lockstep bags of the
same run (2dof_sine_5hz, adaptive, seed 0, 4.3 simulated s, zstd), recorded on 2026-12-16 by the
code before issue 20 (per-clutch topics: MagneticField fields, Float64 commands, per-clutch
controller_state, per-joint stamped setpoints, /joint_states every step) and after it (one
message per direction: mr_arm/sensors, mr_arm/current_command, mr_arm/torque_setpoint, one
controller_state, /joint_states every 10th step). The same physics went through both, so every
figure of the analysis agrees, and replay runs on both."""
import math
from pathlib import Path

import numpy as np
import pytest

from mr_actuator_ros.analysis.bag_analysis import analyze_bag
from mr_actuator_ros.analysis.bag_loading import load_bag
from mr_actuator_ros.model import CLUTCHES

DATA = Path(__file__).parent / 'data'
OLD, NEW = DATA / 'bag_per_clutch_layout', DATA / 'bag_combined_layout'


def test_the_two_layouts_are_the_two_layouts():
    old, new = load_bag(OLD), load_bag(NEW)
    assert '/mr_arm/clutch/joint1_pos/field' in old.topic_counts
    assert '/mr_arm/sensors' not in old.topic_counts
    assert '/mr_arm/sensors' in new.topic_counts and '/mr_arm/current_command' in new.topic_counts
    assert not any(t.startswith('/mr_arm/clutch/') for t in new.topic_counts)
    assert new.topic_counts['/joint_states'] * 9 < new.topic_counts['/mr_arm/sensors']
    assert old.time_base == new.time_base == 'stamp'
    assert old.undecodable == {} and new.undecodable == {}


def test_the_same_columns_from_either_layout():
    old, new = load_bag(OLD), load_bag(NEW)
    np.testing.assert_array_equal(old.joint_states.stamp_ns, new.joint_states.stamp_ns)
    np.testing.assert_array_equal(old.joint_states.effort[:, :2], new.joint_states.effort[:, :2])
    np.testing.assert_array_equal(old.joint_states.velocity, new.joint_states.velocity)
    for c in CLUTCHES:
        np.testing.assert_array_equal(old.fields[c].value, new.fields[c].value)
        np.testing.assert_array_equal(old.currents[c].value, new.currents[c].value)
        a, b = old.states[c], new.states[c]
        assert a.names == b.names
        np.testing.assert_array_equal(a.position, b.position)
    for j in old.setpoints:           # the reference runs lead_steps ahead: 20 then, 40 now
        n = old.setpoints[j].value.size
        assert new.setpoints[j].value.size == n + 20
        np.testing.assert_array_equal(old.setpoints[j].value, new.setpoints[j].value[:n])


def test_the_analysis_agrees_to_the_last_digit():
    old, new = analyze_bag(OLD).to_json(), analyze_bag(NEW).to_json()
    for j in old['joints']:
        for key in ('rmse_nm', 'rmse_true_nm', 'n_samples'):
            assert old['joints'][j][key] == new['joints'][j][key], (j, key)
    assert math.isfinite(new['joints']['joint1']['rmse_nm'])
    for c in CLUTCHES:
        assert old['clutches'][c] == pytest.approx(new['clutches'][c], rel=0, abs=0), c
    assert old['flags']['run_ok'] and new['flags']['run_ok']


def test_replay_reads_both(tmp_path):
    import json

    from mr_actuator_ros.tools import replay
    out = {}
    for name, bag in (('old', OLD), ('new', NEW)):
        assert replay.main([str(bag), '--json', str(tmp_path / f'{name}.json')]) == 0
        out[name] = json.loads((tmp_path / f'{name}.json').read_text())
    for c in CLUTCHES:
        assert out['old']['clutches'][c] == out['new']['clutches'][c]


def test_an_uncalibrated_sensorless_run_is_marked(tmp_path, capsys):
    """The committed run is adaptive on the datasheet curve (custom_data calibration ''): the
    analysis says so and flags it, beside its figures (not a fault: run_ok stays true)."""
    from mr_actuator_ros.tools import analyze
    for bag in (OLD, NEW):
        a = analyze_bag(bag).to_json()
        assert a['calibration']['source'] == 'none'
        assert a['flags']['uncalibrated_sensorless'] is True and a['flags']['run_ok'] is True
    data = load_bag(NEW)
    del data.custom_data['calibration']          # the controller's /diagnostics say it too
    assert data.calibration['source'] == 'none'
    assert analyze.main([str(NEW), '--out', str(tmp_path), '--no-plots']) == 0
    out = capsys.readouterr().out
    assert 'calibration: none (datasheet curve' in out and 'ran uncalibrated' in out
