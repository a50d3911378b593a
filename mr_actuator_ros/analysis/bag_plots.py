"""PNG figures from analysed bags, like the paper's Figs. 7-8 (Yadmellat & Kermani section V-B):
desired and measured joint torque (full run and a zoomed window) and the tracking error, one row
per bag; and the adapted parameters v_hat, alpha_hat_i (eq. 15-16) over time. matplotlib Agg."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def tracking_figure(path, runs: list, joint: str = 'joint1', zoom_s: float = 1.0, title: str = ''):
    """``runs``: list of (label, BagAnalysis). Row per run: desired vs load cell (and true torque)
    over the run with the settle window shaded; the last ``zoom_s`` seconds; the error
    desired - load cell. Returns the path written."""
    plt = _plt()
    runs = [(lab, a) for lab, a in runs if joint in a.joints]
    if not runs:
        raise ValueError(f'tracking_figure: no run has {joint}')
    fig, axes = plt.subplots(len(runs), 3, figsize=(15, 3.2 * len(runs)), squeeze=False,
                             gridspec_kw={'width_ratios': [2.2, 1, 1.6]})
    for row, (label, a) in enumerate(runs):
        jt = a.joints[joint]
        t, d, y = jt.t_s, jt.desired_nm, jt.measured_nm
        ok = np.isfinite(d)
        t_end = t[ok][-1] if ok.any() else t[-1]
        zm = ok & (t >= t_end - zoom_s) & (t <= t_end)
        for col, mask in ((0, ok), (1, zm)):
            ax = axes[row, col]
            ax.plot(t[mask], d[mask], 'k--', lw=1.0, label='desired')
            ax.plot(t[mask], y[mask], lw=0.8, label='load cell')
            if jt.true_nm is not None and col == 1:
                tm = (jt.true_t_s >= t_end - zoom_s) & (jt.true_t_s <= t_end)
                ax.plot(jt.true_t_s[tm], jt.true_nm[tm], lw=0.6, alpha=0.7, label='true')
            ax.set_xlabel('time since reference start (s)')
            ax.set_ylabel('torque (N*m)')
            ax.grid(True, lw=0.3)
        axes[row, 0].axvspan(0.0, a.settle_s, color='0.9', zorder=0, label='settle (excluded)')
        rm = f'{jt.rmse_nm:.4f}' if jt.rmse_nm is not None else '-'
        axes[row, 0].set_title(f'{title or a.scenario}: {label} ({a.controller}), '
                               f'RMSE {rm} N*m')
        axes[row, 0].legend(loc='upper right', fontsize=7)
        axes[row, 1].set_title(f'zoom: last {zoom_s:g} s')
        ax = axes[row, 2]
        ax.plot(t[ok], d[ok] - y[ok], lw=0.6)
        ax.axvspan(0.0, a.settle_s, color='0.9', zorder=0)
        ax.set_title('error: desired - load cell')
        ax.set_xlabel('time since reference start (s)')
        ax.set_ylabel('N*m')
        ax.grid(True, lw=0.3)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)


def parameters_figure(path, params: dict, title: str = ''):
    """``params``: {clutch: (t_s, v_hat (N,), alpha (N, m+1))}: v_hat (eq. 15) above, alpha_hat_i
    (eq. 16) below, one column per clutch. Returns the path written."""
    plt = _plt()
    names = list(params)
    if not names:
        raise ValueError('parameters_figure: no controller_state recorded')
    fig, axes = plt.subplots(2, len(names), figsize=(4.8 * len(names), 5.5), squeeze=False,
                             sharex=True)
    for c, name in enumerate(names):
        t, v, alpha = params[name]
        axes[0, c].plot(t, v, lw=0.8)
        axes[0, c].set_title(f'{title} {name}: v_hat (A*s/T)')
        axes[0, c].grid(True, lw=0.3)
        for i in range(alpha.shape[1]):
            axes[1, c].plot(t, alpha[:, i], lw=0.8, label=f'alpha_{i}')
        axes[1, c].set_title('alpha_hat_i (T/s per T^i)')
        axes[1, c].set_xlabel('time since reference start (s)')
        axes[1, c].grid(True, lw=0.3)
        if alpha.shape[1]:
            axes[1, c].legend(fontsize=7)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return Path(path)
