"""Our joint-1 tracking RMSE per scenario beside the paper's (Yadmellat & Kermani, section V-B)."""
from __future__ import annotations

import numpy as np

from ..scenarios import load_scenarios


PAPER_RMSE_NM = {  # paper section V-B, joint 1 of the 2-DOF arm, Figs. 7-8
    1.0: {'adaptive': 0.2243, 'pid': 0.2776},
    5.0: {'adaptive': 0.2365, 'pid': 0.2914},
}


def scenario_frequency_hz(scenario: str | None, scenarios_path=None) -> float | None:
    """Frequency of a scenario's sinusoidal joint-1 reference (None if not a sinusoid/unknown)."""
    if not scenario:
        return None
    scenarios = load_scenarios(scenarios_path)          # a malformed file is an error, said so
    if scenario not in scenarios:                       # an unknown scenario has no paper row
        return None
    return getattr(scenarios[scenario].reference, 'frequency_hz', None)


def comparison_rows(results: list[dict], joint: str = 'joint1', scenarios_path=None) -> list[dict]:
    """One row per scenario: our adaptive and PID RMSE (mean over bags) beside the paper's."""
    by = {}
    for r in results:
        v = (r.get('joints') or {}).get(joint, {}).get('rmse_nm')
        if v is None:
            continue
        by.setdefault(r.get('scenario'), {}).setdefault(r.get('controller'), []).append(v)
    rows = []
    for scen in sorted(by, key=lambda s: (s is None, str(s))):
        f = scenario_frequency_hz(scen, scenarios_path)
        paper = PAPER_RMSE_NM.get(float(f)) if f is not None else None
        row = {'scenario': scen, 'frequency_hz': f}
        for ctrl in ('adaptive', 'pid'):
            vals = by[scen].get(ctrl, [])
            row[ctrl] = float(np.mean(vals)) if vals else None
            row[f'{ctrl}_n'] = len(vals)
            row[f'paper_{ctrl}'] = paper[ctrl] if paper else None
        row['ratio'] = (row['adaptive'] / row['pid']) if row['adaptive'] and row['pid'] else None
        row['paper_ratio'] = (paper['adaptive'] / paper['pid']) if paper else None
        row['other'] = {k: float(np.mean(v)) for k, v in by[scen].items()
                        if k not in ('adaptive', 'pid')}
        rows.append(row)
    return rows


def format_comparison(rows: list[dict], joint: str = 'joint1') -> str:
    def f(x, w=8, p=4):
        return f'{x:>{w}.{p}f}' if x is not None else f'{"-":>{w}}'
    lines = [f'{joint} torque RMSE, load cell vs desired after the settle window (N*m); '
             'paper: Yadmellat & Kermani section V-B',
             f'{"scenario":<18} {"f_hz":>5} {"adaptive":>8} {"paper":>8} {"pid":>8} {"paper":>8}'
             f' {"ratio":>6} {"paper":>6}']
    for r in rows:
        fz = f'{r["frequency_hz"]:g}' if r['frequency_hz'] is not None else '-'
        lines.append(f'{str(r["scenario"]):<18} {fz:>5} {f(r["adaptive"])}'
                     f' {f(r["paper_adaptive"])}'
                     f' {f(r["pid"])} {f(r["paper_pid"])} {f(r["ratio"], 6, 2)}'
                     f' {f(r["paper_ratio"], 6, 2)}')
        for k, v in r['other'].items():
            lines.append(f'{"":<18} {"":>5} (controller {k}: {v:.4f})')
    return '\n'.join(lines)
