"""``mr_arm analyze BAG [BAG ...] [--out DIR]``: tracking RMSE and plots from recorded bags.

Writes ``DIR/analysis.json`` (``DIR`` by default ``<BAG>_analysis`` next to the first bag, as
``mr_arm replay`` writes ``<BAG>_replay``): ``{"bags": [per bag: path, scenario, controller,
duration_s, settle_s, settle_source, custom_data, joints: {joint: {rmse_nm, rmse_true_nm,
n_samples}}, clutches: {clutch: {estimate_rmse_nm, estimate_mean_error_nm, n_samples}}],
"comparison": rows}``. With several bags, prints the joint-1 comparison adaptive vs PID per
scenario (1 Hz, 5 Hz) beside the paper's figures (section V-B). PNGs:
``DIR/<scenario>_<joint>_tracking.png`` (all bags of the scenario, like Figs. 7-8) and
``DIR/<scenario>_<controller>_parameters.png`` (adapted v_hat, alpha_hat).

A bag of several arms (launched under ``push_ros_namespace``: /arm1/joint_states, ...) gives one
analysis per arm, or the one ``--namespace`` names.

Scenario and controller come from metadata.yaml ``custom_data`` (keys ``scenario``,
``controller``); else ``--scenario`` / the /diagnostics ``mode``. The settle window is the
scenario's ``settle_s`` (config/scenarios.yaml) unless ``--settle-s`` is given; the alignment rule
is in :mod:`mr_actuator_ros.analysis.alignment`.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mr_actuator_ros.analysis.bag_analysis import adapted_parameters, analyze_bag
from mr_actuator_ros.analysis.bag_loading import LOG_LAG_WARN_MS, AnalysisError, arm_namespaces
from mr_actuator_ros.analysis.paper_comparison import comparison_rows, format_comparison
from mr_actuator_ros.bag.reader import BagError, BagReader
from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.model import CLUTCHES


def _fmt(x, p=4):
    return f'{x:.{p}f}' if x is not None else '-'


def bag_label(path: str) -> str:
    """A bag's file stem (a single-file bag) or directory name."""
    p = Path(path)
    return p.stem if p.is_file() else p.name


def run_labels(analyses: list) -> list[str]:
    """A unique, readable label per bag: <scenario>_<controller> when known (bags written by
    the experiment runner are all called ``bag``), else the bag's directory name."""
    labels, seen = [], {}
    for a in analyses:
        base = (f'{a.scenario}_{a.controller}' if a.scenario and a.controller
                else bag_label(a.data.path))
        if a.data.namespace:
            base += '_' + a.data.namespace.strip('/').replace('/', '_')
        seen[base] = seen.get(base, 0) + 1
        labels.append(base if seen[base] == 1 else f'{base}_{seen[base]}')
    return labels


def write_plots(out: Path, analyses: list, zoom_s: float = 1.0) -> list[Path]:
    from mr_actuator_ros.analysis import bag_plots
    written = []
    label = dict(zip(map(id, analyses), run_labels(analyses)))
    by_scen = {}
    for a in analyses:
        by_scen.setdefault(a.scenario or 'unknown', []).append(a)
    for scen, group in by_scen.items():
        runs = [(label[id(a)], a) for a in
                sorted(group, key=lambda a: (str(a.controller), a.data.path))]
        for joint in sorted({j for _, a in runs for j in a.joints}):
            written.append(bag_plots.tracking_figure(out / f'{scen}_{joint}_tracking.png', runs,
                                                     joint, zoom_s, scen))
    for a in analyses:
        if a.controller == 'pid':           # the PID adapts nothing
            continue
        params = {}
        for c in CLUTCHES:
            p = adapted_parameters(a.data, c)
            if p is not None and p[1].size and not all(x != x for x in p[1]):
                params[c] = p
        if params:
            written.append(bag_plots.parameters_figure(
                out / f'{label[id(a)]}_parameters.png', params,
                f'{a.scenario} {a.controller}'))
    return written


def _arms(bag, namespace: str | None) -> list:
    """The arms to analyse in ``bag``: the one named, else each of several (None: the only one)."""
    if namespace is not None:
        return [namespace]
    found = arm_namespaces(BagReader(bag).topics)
    return found if len(found) > 1 else [None]


def default_output(bag, suffix: str) -> Path:
    """The output directory of a tool beside its bag: ``runs/x`` or ``runs/x.mcap`` ->
    ``runs/x_<suffix>``."""
    p = Path(bag).resolve()
    return p.with_name((p.stem if p.is_file() else p.name) + '_' + suffix)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='mr_arm analyze', description=__doc__.split('\n')[0])
    ap.add_argument('bags', nargs='+', metavar='BAG', help='bag directories (or .mcap/.db3 files)')
    ap.add_argument('--out', default=None,
                    help='output directory (analysis.json, PNGs; default <first BAG>_analysis)')
    ap.add_argument('--settle-s', type=float, default=None,
                    help='transient excluded from every metric, s (default: the scenario\'s '
                         'settle_s in config/scenarios.yaml)')
    ap.add_argument('--scenario', default=None,
                    help='scenario of bags without custom_data scenario')
    ap.add_argument('--controller', default=None,
                    help='controller of bags without custom_data controller nor /diagnostics mode')
    ap.add_argument('--estimate-align', choices=('log', 'stamp'), default='log',
                    help='sensorless-estimate error: truth held at the controller_state log time '
                         '(default) or header stamp')
    ap.add_argument('--namespace', default=None,
                    help="the arm's namespace in a bag of several ('/arm2'; default: every arm)")
    ap.add_argument('--zoom-s', type=float, default=1.0, help='zoomed window of the plots, s')
    ap.add_argument('--no-plots', action='store_true', help='write analysis.json only')
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else default_output(args.bags[0], 'analysis')
    analyses = []
    for b in args.bags:
        try:
            for ns in _arms(b, args.namespace):
                analyses.append(analyze_bag(b, args.settle_s, args.scenario, args.controller,
                                             estimate_align=args.estimate_align, namespace=ns))
        except (AnalysisError, BagError, ConfigError) as exc:
            where = '' if str(exc).startswith(str(b)) else f'{b}: '
            print(f'mr_arm analyze: {where}{exc}', file=sys.stderr)
            return 2
    results = [a.to_json() for a in analyses]
    try:
        rows = comparison_rows(results)
    except ConfigError as exc:                  # a malformed scenarios.yaml: say which key
        print(f'mr_arm analyze: {exc}', file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    (out / 'analysis.json').write_text(json.dumps({'bags': results, 'comparison': rows},
                                                  indent=2, allow_nan=False) + '\n')
    for r in results:
        j = r['joints']
        arm = f" (arm {r['namespace']})" if r['namespace'] else ''
        print(f"{r['path']}{arm}: scenario {r['scenario']}, controller {r['controller']}, "
              f"{r['duration_s']:.2f} s, settle {r['settle_s']:g} s ({r['settle_source']})")
        cal = r['calibration']
        if cal['source'] == 'file':
            resid = ', '.join(f'{c} {v:.4f}' for c, v in cal['fit_residual_nm'].items()
                              if v is not None)
            print(f"  calibration: {cal['file']} (sha256 {str(cal['sha256'])[:12]}; fit "
                  f"residual N*m: {resid or '-'})")
        elif cal['source'] == 'none':
            print('  calibration: none (datasheet curve, raw Hall readings)')
        else:
            print('  calibration: not recorded')
        for name, v in j.items():
            print(f"  {name}: RMSE load cell {_fmt(v['rmse_nm'])} N*m, true "
                  f"{_fmt(v['rmse_true_nm'])} N*m ({v['n_samples']} samples); load cell below "
                  f"/ above {v['band_hz']:g} Hz {_fmt(v['rmse_below_band_nm'])} / "
                  f"{_fmt(v['rmse_above_band_nm'])} N*m")
        for c, v in r['clutches'].items():
            if v['estimate_rmse_nm'] is not None:
                print(f"  {c}: sensorless estimate - true: RMSE {_fmt(v['estimate_rmse_nm'])}, "
                      f"mean {_fmt(v['estimate_mean_error_nm'])} N*m")
        rec = r['recording']
        if rec['recorder_lag_ok'] is False:
            print(f"  warning: the recorder logged messages up to {rec['log_lag_max_ms']:.1f} ms "
                  f"late (p99 {rec['log_lag_p99_ms']:.1f} ms > {LOG_LAG_WARN_MS:g} ms): signals "
                  "are aligned on log times, so this bag's RMSE is suspect", file=sys.stderr)
        flags = r['flags']
        if flags['uncalibrated_sensorless']:
            print('  note: the sensorless controller ran uncalibrated (`mr_arm calibrate`, '
                  'calibration_file): its figures are not the paper\'s calibrated ones')
        print(f"  run_ok: {str(flags['run_ok']).lower()}"
              + ''.join(f'\n  warning: {p}' for p in flags['problems']
                        if not p.startswith('the recorder lagged')))
    if len(results) > 1:
        print()
        print(format_comparison(rows))
    if not args.no_plots:
        for p in write_plots(out, analyses, args.zoom_s):
            print(f'wrote {p}')
    print(f"wrote {out / 'analysis.json'}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
