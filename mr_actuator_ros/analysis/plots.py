"""Figures like the paper's Figs. 6-8 (desired vs actual torque, full run and a zoomed window) and
the adapted parameters (v_hat, alpha_hat of eq. 15-16) over time. PNG via matplotlib (Agg)."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def tracking_figure(path, t_s, desired_nm, series: dict, title: str, zoom_s: tuple | None = None,
                    settle_s: float | None = None):
    """Desired and actual torque per controller: left full run, right zoomed (like Figs. 6-8).

    ``series``: {label: actual torque (N,)}. Returns the path written.
    """
    plt = _plt()
    t = np.asarray(t_s)
    if zoom_s is None:
        zoom_s = (max(t[-1] - 1.0, t[0]), t[-1])
    fig, axes = plt.subplots(len(series), 2, figsize=(12, 3.0 * len(series)), squeeze=False,
                             gridspec_kw={'width_ratios': [2, 1]})
    zm = (t >= zoom_s[0]) & (t <= zoom_s[1])
    for row, (label, y) in enumerate(series.items()):
        for col, mask in enumerate((slice(None), zm)):
            ax = axes[row, col]
            ax.plot(t[mask], np.asarray(desired_nm)[mask], 'k--', lw=1.0, label='desired')
            ax.plot(t[mask], np.asarray(y)[mask], lw=0.8, label=label)
            if settle_s and col == 0:
                ax.axvspan(t[0], t[0] + settle_s, color='0.9', zorder=0, label='settle (excluded)')
            ax.set_xlabel('time (s)')
            ax.set_ylabel('torque (N*m)')
            ax.grid(True, lw=0.3)
            if col == 0:
                ax.set_title(f'{title}: {label}')
                ax.legend(loc='upper right', fontsize=7)
            else:
                ax.set_title('zoom')
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def parameters_figure(path, t_s, v_hat, alpha, clutch_names, title: str):
    """v_hat (M, nc) and alpha (M, nc, m+1) over time, one column per clutch."""
    plt = _plt()
    v_hat = np.asarray(v_hat)
    alpha = np.asarray(alpha)
    nc = v_hat.shape[1]
    fig, axes = plt.subplots(2, nc, figsize=(4.5 * nc, 5.5), squeeze=False, sharex=True)
    for c in range(nc):
        axes[0, c].plot(t_s, v_hat[:, c])
        axes[0, c].set_title(f'{clutch_names[c]}: v_hat = 1/theta_hat (eq. 15)')
        axes[0, c].set_ylabel('A*s/T')
        for k in range(alpha.shape[2]):
            axes[1, c].plot(t_s, alpha[:, c, k], label=f'alpha_{k}')
        axes[1, c].set_title('alpha_hat_i (eq. 16)')
        axes[1, c].set_ylabel('T/s per T^i')
        axes[1, c].set_xlabel('time (s)')
        axes[1, c].legend(fontsize=7)
        for r in range(2):
            axes[r, c].grid(True, lw=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
