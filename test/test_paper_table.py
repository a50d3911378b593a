"""The printed result tables, pinned: the offline paper table (deterministic by seed) and the
calibration residuals are recomputed and compared with what docs/results.md prints, and the
README's calibrated table with docs/results.md's rows, to the printed precision (+-1 in the last
digit: numba compiles for the host's CPU). The tables are read by structure (test/_markdown.py).
The ranking the paper claims is asserted where it must hold (after calibration: adaptive/PID
<= 0.85 on both arm scenarios, within 1.5x of the PID on the bench at 1 kHz). The table at steady
state (its scenarios run 180 s, scored from 60 s on, beside each scenario's own window) is pinned
the same way."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from mr_actuator_ros.experiments.calibrate import calibrate, evaluate, held_out_fluid
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.tools import experiment

from _markdown import numbers, table as md_table

ROOT = Path(__file__).resolve().parents[1]
RESULTS, README = ROOT / 'docs' / 'results.md', ROOT / 'README.md'
PAPER_HEADER = ['scenario', 'calibrated', 'adaptive RMSE (bias / dynamic)',
                'PID RMSE (bias / dynamic)', 'adaptive / PID']
STEADY_HEADER = ['scenario', 'window', 'adaptive RMSE (bias / dynamic)',
                 'PID RMSE (bias / dynamic)', 'adaptive / PID']


@pytest.fixture(scope='module')
def table(tmp_path_factory):
    out = tmp_path_factory.mktemp('paper_table')
    assert experiment.main(['--offline', '--paper-table', '--steady-state', '--out',
                            str(out / 'plots'), '--json', str(out / 't.json')]) == 0
    return json.loads((out / 't.json').read_text())


def paper_rows(path: Path) -> dict:
    """{(scenario, calibrated): (adaptive, bias, dyn, pid, bias, dyn, ratio)} as printed."""
    rows = {}
    for r in md_table(path.read_text(), PAPER_HEADER):
        name = r['scenario'].split('`')[1]
        assert r['calibrated'] in ('no', 'yes'), r
        printed = numbers(r['adaptive RMSE (bias / dynamic)']) + \
            numbers(r['PID RMSE (bias / dynamic)']) + numbers(r['adaptive / PID'])
        assert len(printed) == 7, r
        rows[(name, r['calibrated'] == 'yes')] = tuple(printed)
    return rows


def _values(a: dict, p: dict) -> tuple:
    return (a['rmse_nm'], a['bias_nm'], a['dynamic_rms_nm'], p['rmse_nm'], p['bias_nm'],
            p['dynamic_rms_nm'], a['rmse_nm'] / p['rmse_nm'])


def _matches(printed: tuple, values: tuple, what) -> None:
    for text, v in zip(printed, values):
        # to the printed digits, +-1 in the last one (numba compiles for the host's CPU)
        unit = 10.0 ** -len(text.split('.')[1])
        assert abs(v - float(text)) <= 1.5 * unit, (what, text, v)


@pytest.mark.long          # the whole paper table with its calibrations, at steady state: ~75 s
def test_the_ranking_holds_after_calibration(table):
    r = table['ratio_adaptive_over_pid_calibrated']
    assert r['2dof_sine_1hz'] <= 0.85 and r['2dof_sine_5hz'] <= 0.85, r
    assert r['1dof_multisine'] <= 1.5, r
    for name, s in table['scenarios'].items():          # the calibration is what buys it
        assert s['adaptive_calibrated']['rmse_nm'] < 0.5 * s['adaptive']['rmse_nm'], name


@pytest.mark.long          # the whole paper table with its calibrations, at steady state: ~75 s
def test_printed_paper_table_matches_to_its_digits(table):
    rows = paper_rows(RESULTS)
    assert len(rows) == 2 * len(table['scenarios']), sorted(rows)
    for (name, cal), printed in rows.items():
        s = table['scenarios'][name]
        a, p = (s['adaptive' + ('_calibrated' if cal else '')],
                s['pid' + ('_calibrated' if cal else '')])
        _matches(printed, _values(a, p), (name, cal))


@pytest.mark.long          # the whole paper table with its calibrations, at steady state: ~75 s
def test_printed_steady_state_table_matches_to_its_digits(table):
    """docs/results.md's table at steady state: each scenario's own window (the calibrated row
    of the table above) and 60-180 s of a 180 s run, to its digits."""
    st = table['steady_state']
    assert st['duration_s'] == 180.0 and st['from_s'] == 60.0, st
    rows = {}
    for r in md_table(RESULTS.read_text(), STEADY_HEADER):
        printed = tuple(numbers(r['adaptive RMSE (bias / dynamic)'])
                        + numbers(r['PID RMSE (bias / dynamic)']) + numbers(r['adaptive / PID']))
        assert len(printed) == 7, r
        rows[(r['scenario'].split('`')[1], r['window'])] = printed
    assert sorted(rows) == sorted((n, w) for n in table['scenarios']
                                  for w in ('own run', '60-180 s')), sorted(rows)
    for (name, window), printed in rows.items():
        s = table['scenarios'][name]
        suffix = '_calibrated' if window == 'own run' else '_steady'
        _matches(printed, _values(s['adaptive' + suffix], s['pid' + suffix]), (name, window))
        if window == '60-180 s':
            assert s['adaptive_steady']['settle_s'] == 60.0
            assert s['adaptive_steady']['duration_s'] == 180.0


def test_readme_table_is_the_calibrated_rows_of_the_results():
    full, short = paper_rows(RESULTS), paper_rows(README)
    assert short and all(cal for _, cal in short), sorted(short)
    assert short == {k: v for k, v in full.items() if k[1]}


@pytest.mark.long          # the default calibrations of both plants: 10-18 s
def test_printed_calibration_residuals_match():
    pp = load_plant_params()
    rows = {}
    for r in md_table(RESULTS.read_text(), ['clutch', 'calibrated', 'uncalibrated']):
        rows[r['clutch']] = [numbers(c)[0] for c in list(r.values())[1:]]
    assert sorted(rows) == ['bench', 'joint1_neg', 'joint1_pos', 'joint2']
    cals = {'arm': calibrate('arm'), 'bench': calibrate('bench')}
    for c in pp.arm.clutches + (pp.bench.clutch,):
        cal = cals['bench' if c.name == 'bench' else 'arm'].clutches[c.name]
        ho = held_out_fluid(c, pp)
        got = [evaluate(cal, c, 1.0)['rms_error_nm'], evaluate(None, c, 1.0)['rms_error_nm'],
               evaluate(cal, c, 1.0, ho)['rms_error_nm'],
               evaluate(None, c, 1.0, ho)['rms_error_nm']]
        for v, text in zip(got, rows[c.name]):
            assert abs(v - float(text)) <= 1.5e-3, (c.name, got, rows[c.name])
