"""The comparison with the paper's table: rows per scenario from analysis results, and a malformed
scenarios file refused by name (not taken for "no paper row")."""
import pytest

from mr_actuator_ros.analysis.paper_comparison import PAPER_RMSE_NM, comparison_rows
from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.tools import analyze


def _result(scenario, controller, rmse):
    return {'scenario': scenario, 'controller': controller,
            'joints': {'joint1': {'rmse_nm': rmse}}}


def test_rows_put_our_mean_beside_the_paper():
    rows = comparison_rows([_result('2dof_sine_5hz', 'adaptive', 0.2),
                            _result('2dof_sine_5hz', 'adaptive', 0.4),
                            _result('2dof_sine_5hz', 'pid', 0.5),
                            _result('no_such_scenario', 'pid', 1.0)])
    five, unknown = rows
    assert five['frequency_hz'] == 5.0 and five['adaptive_n'] == 2
    assert five['adaptive'] == pytest.approx(0.3) and five['ratio'] == pytest.approx(0.6)
    assert five['paper_pid'] == PAPER_RMSE_NM[5.0]['pid']
    assert unknown['frequency_hz'] is None and unknown['paper_pid'] is None


def test_a_malformed_scenarios_file_is_an_error_naming_the_key(tmp_path, monkeypatch, capsys):
    bad = tmp_path / 'scenarios.yaml'
    bad.write_text('2dof_sine_5hz:\n  plant: arm\n  rate_hz: 1000.0\n  duration_s: -1.0\n')
    with pytest.raises(ConfigError, match='duration_s'):
        comparison_rows([_result('2dof_sine_5hz', 'pid', 0.5)], scenarios_path=bad)
    # the CLI says so and fails, without a traceback
    monkeypatch.setattr(analyze, '_arms', lambda bag, ns: [None])       # no bag to read
    monkeypatch.setattr(analyze, 'analyze_bag', lambda *a, **k: _Stub())
    monkeypatch.setattr(analyze, 'comparison_rows',
                        lambda results: comparison_rows(results, scenarios_path=bad))
    assert analyze.main(['some_bag', '--settle-s', '0', '--out', str(tmp_path / 'out'),
                         '--no-plots']) == 2
    assert 'duration_s' in capsys.readouterr().err


class _Stub:
    def to_json(self):
        return _result('2dof_sine_5hz', 'pid', 0.5)
