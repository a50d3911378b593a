"""Characterisation of one clutch: current sweeps showing its rate-dependent hysteresis (eq. 2).

One clutch of the plant, output blocked (the motor turning, so the clutch slips at the motor
speed), is driven by a bipolar sinusoidal current command ``i = i_max * sin(2*pi*f*t)``
(``i_max`` = the amplifier's current limit) for a few cycles from the demagnetised state;
the last cycle (a closed loop: the first contains the virgin curve) is analysed:

- ``remanent_field_t``: B when the coil current returns to 0 from positive saturation;
- ``remanent_torque_nm``: the transmitted torque there (0 A: what a passive clutch still
  carries);
- ``coercive_current_a``: |i| where B crosses 0 (mean of the two branches);
- ``loop_area``: area of the current-to-torque loop, A*N*m. As tau_y is even in B the bipolar
  torque loop is a butterfly; its two wings (i >= 0, i < 0) are enclosed in opposite senses, so
  ``loop_area`` is the sum of the two wings' absolute areas (each wing is the unipolar loop
  0 -> i_max -> 0 that a controller of this clutch sees);
- ``field_loop_area``: area of the current-to-field loop, A*T;
- ``peak_torque_nm``: the largest transmitted torque T_c (eq. 5) over the cycle.

The coil current used is the true amplifier output (as measured with a shunt in a lab).
"""
from __future__ import annotations

import numpy as np

from ..model import CLUTCHES, ArmPlant, BenchPlant

CLUTCH_CHOICES = CLUTCHES + ('bench',)
DEFAULT_FREQS_HZ = (0.1, 1.0, 2.0, 5.0)


def make_plant(params, clutch: str, seed: int = 0):
    """(plant, column index, ClutchParams) for ``clutch`` in CLUTCH_CHOICES, blocked mode."""
    if clutch == 'bench':
        return BenchPlant(params.bench, n=1, seed=seed), 0, params.bench.clutch
    if clutch not in CLUTCHES:
        raise ValueError(f'unknown clutch {clutch!r}; choose one of {list(CLUTCH_CHOICES)}')
    k = CLUTCHES.index(clutch)
    return ArmPlant(params.arm, n=1, seed=seed, mode='blocked'), k, params.arm.clutches[k]


def sweep(params, clutch: str = 'joint1_pos', freq_hz: float = 1.0, cycles: int = 3,
          amplitude_a: float | None = None, seed: int = 0) -> dict:
    """Drive one clutch with a bipolar sinusoidal current; arrays of every sample.

    Returns dict of 1-D arrays: t_s, command_a, current_a, field_t (true B), hall_t (Hall
    reading), torque_nm (T_c), and ``cycle`` (index of the cycle each sample belongs to).
    """
    if not freq_hz > 0:
        raise ValueError(f'freq_hz must be > 0, got {freq_hz}')
    plant, k, cp = make_plant(params, clutch, seed)
    amp = cp.current_limit_a if amplitude_a is None else float(amplitude_a)
    dt = plant.dt_s
    n_steps = int(round(cycles / freq_hz / dt))
    t = np.arange(1, n_steps + 1) * dt
    cmd_all = amp * np.sin(2 * np.pi * freq_hz * (t - dt))  # command held over each sample
    out = {key: np.empty(n_steps) for key in ('current_a', 'field_t', 'hall_t', 'torque_nm')}
    cmd = np.zeros((1, plant.nc))
    for s in range(n_steps):
        cmd[0, k] = cmd_all[s]
        plant.step(cmd)
        tr = plant.truth()
        out['current_a'][s] = tr.coil_current_a[0, k]
        out['field_t'][s] = tr.field_t[0, k]
        out['torque_nm'][s] = tr.clutch_torque_nm[0, k]
        out['hall_t'][s] = plant.measure().field_t[0, k]
    out['t_s'] = t
    out['command_a'] = cmd_all
    out['cycle'] = np.minimum(((t - dt) * freq_hz + 1e-9).astype(int), cycles - 1)
    out['freq_hz'] = float(freq_hz)
    out['clutch'] = clutch
    out['capacity_nm'] = cp.capacity_nm
    return out


def _crossings(x, direction):
    """Fractional indices where x crosses 0 going down (direction -1) or up (+1)."""
    if direction < 0:
        idx = np.where((x[:-1] > 0) & (x[1:] <= 0))[0]
    else:
        idx = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    return idx + x[idx] / (x[idx] - x[idx + 1])


def _at(y, fidx):
    i = np.floor(fidx).astype(int)
    f = fidx - i
    return y[i] + f * (y[np.minimum(i + 1, y.size - 1)] - y[i])


def shoelace(x, y) -> float:
    """Signed area of the closed polygon (x, y) (closed by its last->first chord)."""
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def loop_metrics(current_a, field_t, torque_nm) -> dict:
    """Metrics of one closed bipolar cycle (see module docstring)."""
    i = np.asarray(current_a, float)
    b = np.asarray(field_t, float)
    tq = np.asarray(torque_nm, float)
    down = _crossings(i, -1)
    if down.size == 0:
        raise ValueError('loop_metrics: the current never returns to 0 from positive values')
    br = float(_at(b, down[0]))
    bz = np.concatenate([_crossings(b, -1), _crossings(b, 1)])
    hc = float(np.mean(np.abs(_at(i, bz)))) if bz.size else float('nan')
    pos = i >= 0
    area = 0.0
    for mask in (pos, ~pos):
        if mask.sum() >= 3:
            area += abs(shoelace(i[mask], tq[mask]))
    return dict(remanent_field_t=br, remanent_torque_nm=float(_at(tq, down[0])),
                coercive_current_a=hc, loop_area=area,
                field_loop_area=abs(shoelace(i, b)), peak_torque_nm=float(tq.max()))


def last_cycle(sw: dict, key: str) -> np.ndarray:
    """Samples of ``key`` in the last cycle of a sweep."""
    return sw[key][sw['cycle'] == sw['cycle'].max()]


def characterize(params, clutch: str = 'joint1_pos', freqs_hz=DEFAULT_FREQS_HZ, cycles: int = 3,
                 seed: int = 0):
    """Sweep each frequency; returns (results: list of dicts for the JSON, sweeps: list)."""
    results, sweeps = [], []
    for f in freqs_hz:
        sw = sweep(params, clutch, f, cycles, seed=seed)
        m = loop_metrics(last_cycle(sw, 'current_a'), last_cycle(sw, 'field_t'),
                         last_cycle(sw, 'torque_nm'))
        results.append(dict(freq_hz=float(f), **m, clutch=clutch,
                            capacity_nm=float(sw['capacity_nm'])))
        sweeps.append(sw)
    return results, sweeps


def plot_loops(sweeps, path, title: str = ''):
    """Current-to-field and current-to-torque loops per frequency (last cycle) to a PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for sw in sweeps:
        lab = f"{sw['freq_hz']:g} Hz"
        i, b, tq = (np.append(x, x[0]) for x in (last_cycle(sw, 'current_a'),
                                                    last_cycle(sw, 'field_t'),
                                                    last_cycle(sw, 'torque_nm')))
        ax1.plot(i, b, label=lab, lw=1.2)
        ax2.plot(i, tq, label=lab, lw=1.2)
    ax1.set_xlabel('coil current i (A)')
    ax1.set_ylabel('gap flux density B (T)')
    ax1.set_title('current -> field (eq. 1-2, Jiles-Atherton)')
    ax2.set_xlabel('coil current i (A)')
    ax2.set_ylabel('transmitted torque T (N m)')
    ax2.set_title('current -> torque (eq. 5)')
    if sweeps:
        ax2.axhline(sweeps[0]['capacity_nm'], color='k', ls=':', lw=0.8, label='capacity')
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color='k', lw=0.5)
        ax.axvline(0, color='k', lw=0.5)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
