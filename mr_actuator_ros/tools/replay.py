"""``mr_arm replay BAG``: offline what-if, the sensorless torque estimator re-run on a bag.

Eq. 6 (Yadmellat & Kermani), per clutch c, from the recorded Hall field B_c and slip speed w_c:

    T_hat_c = p1 * tau_y(B_c) + p2 * w_c

with a chosen yield-stress curve: the datasheet curve the controllers are given (default), the
plant's true curve (``--curve true``), either perturbed by ``--fluid-scale F`` / ``--fluid-b-scale
G`` (``FluidCurve.perturbed``: tau'(B) = F * tau(G * B)). p1, p2, the spring torque and the curves
come from the plant config (``--plant-config``, default config/plant.yaml): the replay assumes the
bag was recorded with that config. Slip: ``model.clutch_slip`` from /joint_states (motor, joint1,
joint2 velocities); the field of each clutch is held (ZOH) at each /joint_states sample, matched
by header stamp (``--align stamp``, default: arm_sim gives the field, /joint_states and the ground
truth of one tick one stamp) or by log time (``--align log``; a loaded recorder receives topics
in batches, so log times skew across topics: docs/measurements.md "Replay alignment").

The joint estimates are compared with the recorded load cell (no arm needed): joint 1: T_hat_pos -
T_hat_neg; joint 2: T_hat_j2 - T_spring. Reported per joint: RMSE and bias (mean of estimate - load
cell) and the least-squares gain of estimate on load cell; per clutch, where the bag holds
/mr_arm/ground_truth/effort, the same against the true clutch torque (the estimate held at the
truth's log times; bias also relative to the mean true torque), and the difference to the
controller's own recorded estimate (controller_state torque_estimate), a check that the replay
reproduces the controller.

``--degree M`` also re-fits the hysteresis polynomial of eq. 10 per clutch by least squares on eq.
6's field dynamics, dB/dt = -H_lambda(B) + theta*i with H_lambda(B) = sum_{i<=M} alpha_i B^i:
unknowns alpha_0..alpha_M (T/s per T^i) and theta (T/(A*s); the controller's v_hat = 1/theta).
Honest limits, stated: dB/dt is a finite difference  of the recorded Hall field after a moving
average of ``--smooth-s`` (forward difference per sample interval, with the last current command
logged before the interval's end), so Hall noise and receive-time jitter enter the residual
(``--time-base uniform`` removes the jitter where each message is one plant sample); i is the
*commanded* current (the amplifier's lag is not modelled); and the real H is a hysteresis operator,
which no single-valued polynomial matches on both branches of a loop. The fit residual (RMS, T/s,
and R^2) measures how much of dB/dt a degree-M polynomial explains; the regressors' condition
number says how well the parameters themselves are determined (B lags i, so they are nearly
collinear and a small residual can come with alpha, theta far off).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from mr_actuator_ros.analysis.alignment import window_mask, zoh
from mr_actuator_ros.analysis.bag_loading import AnalysisError, load_bag
from mr_actuator_ros.bag.reader import BagError
from mr_actuator_ros.config import ConfigError
from mr_actuator_ros.model import CLUTCHES, JOINTS, clutch_slip, load_plant_params
from mr_actuator_ros.tools.analyze import default_output

CURVES = ('datasheet', 'true')
TIME_BASES = ('stamp', 'log', 'uniform')
ALIGNS = ('stamp', 'log')
_END = np.iinfo(np.int64).max   # the replay's window has no end (no reference needed)


def _stats(est: np.ndarray, ref: np.ndarray) -> dict:
    ok = np.isfinite(est) & np.isfinite(ref)
    e, r = est[ok], ref[ok]
    if not e.size:
        return {'rmse_nm': None, 'bias_nm': None, 'gain': None, 'n_samples': 0}
    d = e - r
    gain = None
    if e.size > 1 and np.var(r) > 0:
        gain = float(np.polyfit(r, e, 1)[0])
    return {'rmse_nm': float(np.sqrt(np.mean(d ** 2))), 'bias_nm': float(np.mean(d)),
            'gain': gain, 'n_samples': int(e.size)}


def _times(stream, align: str):
    """Sorted (times, order) of a stream: header stamps (align 'stamp') or log times."""
    t = stream.stamp_ns if align == 'stamp' else stream.t_ns
    order = np.argsort(t, kind='stable')
    return t[order], order


def replay_estimator(data, p1_m3, p2_nm_s, curves, spring_torque_nm: float,
                     settle_s: float = 0.0, align: str = 'stamp') -> dict:
    """Eq. 6 on the recorded field and slip; comparison with the load cell (module docstring).

    ``p1_m3``, ``p2_nm_s``, ``curves``: per clutch (len 3). Window (log times): t0 + settle_s
    to the last setpoint (t0 = first setpoint; without setpoints the whole bag).
    ``align`` 'stamp': field, /joint_states and ground truth matched by header stamp (arm_sim
    stamps all three with one stamp per tick: exact); 'log': by log time (ZOH), which a loaded
    recorder skews (it receives topics in batches, not in publish order).
    """
    if align not in ALIGNS:
        raise ValueError(f'align: must be one of {ALIGNS}, got {align!r}')
    js = data.joint_states
    if js is None:
        raise AnalysisError(f'{data.path}: no /joint_states')
    for n in ('joint1', 'joint2', 'motor'):
        if n not in js.names:
            raise AnalysisError(f'{data.path}: /joint_states has no {n!r} (names {js.names})')
    missing = [c for c in CLUTCHES if c not in data.fields]
    if missing:
        raise AnalysisError(f'{data.path}: no field recorded for {", ".join(missing)}')
    t = js.t_ns
    t0 = data.t0_ns if data.setpoints else int(t[0])
    # the experiment's span: up to the last setpoint (as mr_arm analyze), else the whole bag
    t_end = max(int(sp.t_ns[-1]) for sp in data.setpoints.values()) if data.setpoints else _END
    win = window_mask(t, t0, settle_s, t_end)
    qd = np.stack([js.col('joint1', 'velocity'), js.col('joint2', 'velocity')], axis=1)
    slip = clutch_slip(js.col('motor', 'velocity'), qd)          # (N, 3) rad/s
    est = np.full((t.size, len(CLUTCHES)), np.nan)
    tq = js.stamp_ns if align == 'stamp' else t
    for k, c in enumerate(CLUTCHES):
        tf, of = _times(data.fields[c], align)
        b, valid = zoh(tf, data.fields[c].value[of], tq)
        tau = np.full(t.size, np.nan)
        tau[valid] = curves[k].tau_y(b[valid])
        est[:, k] = p1_m3[k] * tau + p2_nm_s[k] * slip[:, k]     # eq. 6
    joint_est = {'joint1': est[:, 0] - est[:, 1], 'joint2': est[:, 2] - spring_torque_nm}
    out = {'settle_s': settle_s, 'n_window': int(win.sum()), 'joints': {}, 'clutches': {}}
    for j in JOINTS:
        out['joints'][j] = _stats(joint_est[j][win], js.col(j, 'effort')[win])
    for k, c in enumerate(CLUTCHES):
        res = {}
        if data.truth is not None and f'{c}_clutch' in data.truth.names:
            # the estimate (at /joint_states times) held at the truth's log times: the arm
            # publishes /joint_states before the truth of the same tick
            tt, ot = _times(data.truth, align)
            tru = data.truth.col(f'{c}_clutch')[ot]
            oj = np.argsort(tq, kind='stable')
            mine, _ = zoh(tq[oj], est[oj, k], tt)
            tw = window_mask(data.truth.t_ns[ot], t0, settle_s, t_end)
            res = _stats(mine[tw], tru[tw])
            mt = float(np.nanmean(tru[tw])) if tw.any() else math.nan
            res['rel_bias'] = (res['bias_nm'] / mt if res['bias_nm'] is not None and mt
                               and math.isfinite(mt) else None)
        st = data.states.get(c)
        if st is not None and 'torque_estimate' in st.names:
            oj = np.argsort(tq, kind='stable')
            ts, os_ = _times(st, align)
            mine, _ = zoh(tq[oj], est[oj, k], ts)
            rec = st.col('torque_estimate', 'position')[os_]
            m = window_mask(st.t_ns[os_], t0, settle_s, t_end) & np.isfinite(rec) & \
                np.isfinite(mine)
            res['vs_recorded_estimate_rmse_nm'] = (
                float(np.sqrt(np.mean((mine[m] - rec[m]) ** 2))) if m.any() else None)
        out['clutches'][c] = res
    return out


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1:
        return x.copy()
    k = np.ones(n) / n
    pad = n // 2
    xp = np.concatenate([np.full(pad, x[0]), x, np.full(n - 1 - pad, x[-1])])
    return np.convolve(xp, k, mode='valid')


def fit_hysteresis_polynomial(t_ns: np.ndarray, b_t: np.ndarray, i_a: np.ndarray, degree: int,
                              smooth_n: int = 1, mask: np.ndarray | None = None,
                              time_base: str = 'stamp') -> dict:
    """Least squares of eq. 6/10: dB/dt = -sum_{i<=degree} alpha_i B^i + theta * i.

    ``t_ns`` log times, ``b_t`` field (T); ``i_a[k]`` the current (A) in force between sample k
    and k+1 (the last command logged before sample k+1: the controller answers field k with a
    command the plant applies until its next sample); ``smooth_n``-sample moving average of B,
    then a forward difference per interval regressed at the interval's midpoint B. Returns
    alpha (T/s per T^i), theta (T/(A*s)), v_hat = 1/theta (A*s/T), residual_rms_t_s,
    dbdt_rms_t_s, r2, n_samples, and
    ``cond``, the condition number of the (column-normalised) regressors: B and i move together
    (B follows i through a lag), so a small residual does not mean identified parameters.
    ``time_base`` 'stamp' / 'log': finite differences on the times given (``t_ns``: the caller
    passes header stamps or log times; receive-time jitter enters dB/dt with log times);
    'uniform': the samples taken as evenly spaced at the median log-time period (right when every
    message is one plant sample, wrong where samples were dropped).
    """
    if degree < 0:
        raise ValueError(f'--degree: must be >= 0, got {degree}')
    t = (np.asarray(t_ns, dtype=np.int64) - int(t_ns[0])) * 1e-9
    if time_base == 'uniform':      # one message per plant sample, at the median period
        period = float(np.median(np.diff(t))) if t.size > 1 else 1.0
        t = np.arange(t.size) * period
    elif time_base not in ('log', 'stamp'):
        raise ValueError(f'time_base: must be one of {TIME_BASES}, got {time_base!r}')
    keep = np.concatenate([[True], np.diff(t) > 0])        # equal log times: no derivative
    t, b, i = t[keep], np.asarray(b_t, float)[keep], np.asarray(i_a, float)[keep]
    m = np.ones(t.size, bool) if mask is None else np.asarray(mask)[keep]
    bs = _moving_average(b, smooth_n)
    # forward difference over each interval [t_k, t_k+1], regressed at its midpoint with the
    # current in force over the interval (i[k])
    dbdt = np.diff(bs) / np.diff(t)
    bm = 0.5 * (bs[1:] + bs[:-1])
    im = i[:-1]
    ok = m[:-1] & m[1:] & np.isfinite(dbdt) & np.isfinite(bm) & np.isfinite(im)
    n_unknown = degree + 2
    if ok.sum() < 2 * n_unknown:
        raise AnalysisError(f'--degree {degree}: only {int(ok.sum())} usable samples')
    x = np.column_stack([-bm[ok] ** p for p in range(degree + 1)] + [im[ok]])
    y = dbdt[ok]
    scale = np.linalg.norm(x, axis=0)
    scale[scale == 0] = 1.0
    cond = float(np.linalg.cond(x / scale))
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    resid = y - x @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    theta = float(coef[-1])
    return {'degree': degree, 'alpha': [float(a) for a in coef[:-1]], 'theta_t_per_a_s': theta,
            'v_hat_a_s_t': (1.0 / theta) if theta else None,
            'residual_rms_t_s': float(np.sqrt(np.mean(resid ** 2))),
            'dbdt_rms_t_s': float(np.sqrt(np.mean(y ** 2))),
            'r2': (1.0 - float(np.sum(resid ** 2)) / ss_tot) if ss_tot > 0 else None,
            'n_samples': int(ok.sum()), 'smooth_samples': int(smooth_n), 'cond': cond,
            'time_base': time_base}


def refit_polynomials(data, degree: int, smooth_s: float = 0.005, settle_s: float = 0.0,
                      time_base: str = 'stamp') -> dict:
    """Per clutch: :func:`fit_hysteresis_polynomial` on the recorded field and current command,
    beside the controller's last adapted alpha/v_hat (controller_state) when recorded."""
    out = {}
    t0 = data.t0_ns if data.setpoints else None
    for c in CLUTCHES:
        f, cur = data.fields.get(c), data.currents.get(c)
        if f is None or cur is None:
            out[c] = {'error': 'no field or current_command recorded'}
            continue
        # current in force between field samples k and k+1: the last command before k+1
        nxt = np.append(f.t_ns[1:], f.t_ns[-1] + 1)
        i_a, valid = zoh(cur.t_ns, cur.value, nxt - 1)    # Float64: log times only
        period = float(np.median(np.diff(f.t_ns))) * 1e-9 if f.t_ns.size > 1 else 1e-3
        n = max(1, int(round(smooth_s / period))) if period > 0 else 1
        mask = valid.copy()
        if t0 is not None:
            mask &= window_mask(f.t_ns, t0, settle_s, int(f.t_ns[-1]))
        tb = f.stamp_ns if time_base == 'stamp' and f.stamp_ns is not None else f.t_ns
        res = fit_hysteresis_polynomial(tb, f.value, i_a, degree, n, mask, time_base)
        st = data.states.get(c)
        if st is not None and 'v_hat' in st.names:
            names = sorted((k for k in st.names if k.startswith('alpha_')),
                           key=lambda k: int(k.split('_')[1]))
            vals = np.stack([st.col(k, 'position') for k in ['v_hat'] + names], axis=1)
            fin = np.all(np.isfinite(vals), axis=1)
            if fin.any():
                last = vals[np.nonzero(fin)[0][-1]]
                res['controller_final'] = {'v_hat_a_s_t': float(last[0]),
                                           'alpha': [float(a) for a in last[1:]]}
        out[c] = res
    return out


def _f(x, p=4):
    return f'{x:.{p}f}' if isinstance(x, float) else ('-' if x is None else str(x))


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='mr_arm replay', description=__doc__.split('\n')[0])
    ap.add_argument('bag', help='bag directory (or .mcap/.db3 file)')
    ap.add_argument('--namespace', default=None,
                    help="the arm's namespace, in a bag of several arms ('/arm2')")
    ap.add_argument('--curve', choices=CURVES, default='datasheet',
                    help="base yield-stress curve: the controllers' datasheet curve (default) or "
                         "the simulated plant's true fluid")
    ap.add_argument('--fluid-scale', type=float, default=1.0,
                    help='tau_y multiplied by F (FluidCurve.perturbed tau_scale)')
    ap.add_argument('--fluid-b-scale', type=float, default=1.0,
                    help='tau_y evaluated at G*B (FluidCurve.perturbed b_scale)')
    ap.add_argument('--degree', type=int, default=None,
                    help='also re-fit the eq. 10 polynomial H_lambda(B) of degree M per clutch')
    ap.add_argument('--smooth-s', type=float, default=0.005,
                    help='moving average of B before dB/dt for --degree, s (default 0.005)')
    ap.add_argument('--time-base', choices=TIME_BASES, default='stamp',
                    help='--degree: differentiate B on its header stamps (default), its log '
                         'times, or a uniform grid at the median period')
    ap.add_argument('--align', choices=ALIGNS, default='stamp',
                    help='match field, /joint_states, truth by header stamp (default) or log time')
    ap.add_argument('--settle-s', type=float, default=0.0,
                    help='samples before t0 + S excluded, s (default 0: the estimator of eq. 6 '
                         'has no adaptation transient)')
    ap.add_argument('--plant-config', default=None,
                    help='plant config (default config/plant.yaml)')
    ap.add_argument('--calibration', default=None, metavar='FILE',
                    help='the calibration the controller ran with (mr_arm calibrate --plant arm): '
                         'its curves instead of the datasheet curve, its Hall zeros subtracted')
    ap.add_argument('--out', default=None,
                    help='output directory (replay.json; default <BAG>_replay beside the bag)')
    ap.add_argument('--json', default=None,
                    help='write the report to this JSON file instead of OUT/replay.json')
    return ap


def _refusal(args) -> str:
    """Why the options do not make a replay ('' if they do)."""
    if args.calibration and (args.curve != 'datasheet' or args.fluid_scale != 1.0
                             or args.fluid_b_scale != 1.0):
        return ('--calibration replaces the curve: not with --curve true, --fluid-scale or '
                '--fluid-b-scale')
    for key in ('fluid_scale', 'fluid_b_scale'):
        v = getattr(args, key)
        if not (math.isfinite(v) and v > 0):
            return f'--{key.replace("_", "-")}: must be > 0, got {v}'
    return ''


def _curves(args, data, clutches) -> list:
    """The yield-stress curves to replay with: the calibration's (its Hall zeros subtracted from
    the bag's fields, as the controller read them), else the datasheet's or the true fluid's,
    perturbed."""
    if not args.calibration:
        base = [c.fluid_datasheet if args.curve == 'datasheet' else c.fluid_true
                for c in clutches]
        return [f.perturbed(args.fluid_scale, args.fluid_b_scale) for f in base]
    from ..analysis.bag_loading import Scalar
    from ..control.calibration import load_calibration
    cals = load_calibration(args.calibration, 'arm').for_clutches([c.name for c in clutches])
    for c, k in zip(clutches, cals):
        f = data.fields.get(c.name)
        if f is not None:
            data.fields[c.name] = Scalar(f.t_ns, f.value - k.hall_zero_t, f.stamp_ns)
    return [k.curve() for k in cals]


def _print_report(args, data, rep: dict) -> None:
    arm = f' (arm {data.namespace})' if data.namespace else ''
    print(f'{args.bag}{arm}: eq. 6 estimate with the {args.curve} curve x{args.fluid_scale:g} '
          f'(B x{args.fluid_b_scale:g}), {rep["n_window"]} samples after {args.settle_s:g} s')
    for j, s in rep['joints'].items():
        print(f'  {j}: estimate - load cell: RMSE {_f(s["rmse_nm"])} N*m, bias '
              f'{_f(s["bias_nm"])} N*m, gain {_f(s["gain"])}')
    for c, s in rep['clutches'].items():
        if s.get('rmse_nm') is not None:
            print(f'  {c}: estimate - true: RMSE {_f(s["rmse_nm"])} N*m, bias {_f(s["bias_nm"])}'
                  f' N*m ({_f(s["rel_bias"] * 100 if s["rel_bias"] is not None else None, 2)} %)')
        if s.get('vs_recorded_estimate_rmse_nm') is not None:
            print(f'  {c}: replay vs the controller\'s recorded estimate: RMSE '
                  f'{_f(s["vs_recorded_estimate_rmse_nm"])} N*m')
    for c, s in (rep.get('polynomial') or {}).items():
        if 'error' in s:
            print(f'  {c}: polynomial fit: {s["error"]}')
            continue
        print(f'  {c}: eq. 10 fit degree {s["degree"]}: residual {_f(s["residual_rms_t_s"])} T/s '
              f'of dB/dt RMS {_f(s["dbdt_rms_t_s"])} T/s (R^2 {_f(s["r2"])}), '
              f'cond {s["cond"]:.3g}, v_hat = 1/theta = {_f(s["v_hat_a_s_t"])} A*s/T, alpha = '
              + ', '.join(f'{a:.4g}' for a in s['alpha']))
        if 'controller_final' in s:
            cf = s['controller_final']
            print(f'      controller at the end: v_hat {_f(cf["v_hat_a_s_t"])} A*s/T, alpha = '
                  + ', '.join(f'{a:.4g}' for a in cf['alpha']))


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    refusal = _refusal(args)
    if refusal:
        print(f'mr_arm replay: {refusal}', file=sys.stderr)
        return 2
    try:
        params = load_plant_params(args.plant_config)
        data = load_bag(args.bag, args.namespace)
        cl = params.arm.clutches
        curves = _curves(args, data, cl)
        rep = replay_estimator(data, [c.p1_m3 for c in cl], [c.p2_nm_s for c in cl], curves,
                               params.arm.spring_torque_nm, args.settle_s, args.align)
        if args.degree is not None:
            rep['polynomial'] = refit_polynomials(data, args.degree, args.smooth_s, args.settle_s,
                                                  args.time_base)
    except (AnalysisError, BagError, ConfigError, ValueError) as exc:
        print(f'mr_arm replay: {exc}', file=sys.stderr)
        return 2
    rep.update(path=str(args.bag), namespace=data.namespace, align=args.align, curve=args.curve,
               fluid_scale=args.fluid_scale, fluid_b_scale=args.fluid_b_scale,
               calibration=args.calibration)
    _print_report(args, data, rep)
    if args.json:
        path = Path(args.json)
    else:
        out = Path(args.out) if args.out else default_output(args.bag, 'replay')
        out.mkdir(parents=True, exist_ok=True)
        path = out / 'replay.json'
    path.write_text(json.dumps(rep, indent=2) + '\n')
    print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
