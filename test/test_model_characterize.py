"""`mr_arm characterize`: writes the loops (PNG) and their figures (JSON) with the physics
shown."""
import json

from mr_actuator_ros.tools.characterize import main


def test_characterize_writes_png_and_json(tmp_path):
    out = tmp_path / 'char'
    assert main(['--out', str(out), '--freqs', '0.2', '1', '5', '--cycles', '2']) == 0
    png = (out / 'hysteresis.png').read_bytes()
    assert png[:8] == b'\x89PNG\r\n\x1a\n' and len(png) > 10_000
    rows = json.loads((out / 'hysteresis.json').read_text())
    assert [r['freq_hz'] for r in rows] == [0.2, 1.0, 5.0]
    for r in rows:
        for key in ('freq_hz', 'loop_area', 'remanent_field_t', 'coercive_current_a',
                    'peak_torque_nm'):
            assert isinstance(r[key], float)
        assert r['remanent_field_t'] > 0
        assert abs(r['peak_torque_nm'] - r['capacity_nm']) < 0.05 * r['capacity_nm']
    areas = [r['loop_area'] for r in rows]
    assert areas[0] < areas[1] < areas[2]


def test_characterize_bad_config_is_refused(tmp_path, capsys):
    bad = tmp_path / 'plant.yaml'
    bad.write_text('fluid: {}\n')
    assert main(['--out', str(tmp_path / 'o'), '--config', str(bad)]) == 2
    assert 'fluid.' in capsys.readouterr().err
