"""Reference torque trajectories with exact derivatives (paper section V).

Each trajectory is callable: ``traj(t_s) -> (value_nm, derivative_nm_s)`` for a float or ndarray
of times. Steps have derivative 0 away from the jump (the SetpointPrefilter turns the jump into a
smooth transition when the samples are streamed through it).

- Sinusoid(amplitude_nm, offset_nm, frequency_hz, phase_rad=0)   (Figs. 7-8: 1 Hz and 5 Hz)
- MultiSine(amplitude_nm, offset_nm, f_min_hz=0.75, f_max_hz=5, n_freq=10): the paper's 1-DOF
  multi-sine, 10 frequencies spread evenly over 0.75-5 Hz (Fig. 6), each component of amplitude
  amplitude_nm / n_freq, Schroeder phases (low crest factor; the paper does not give phases).
- Steps(times_s, levels_nm): piecewise constant, level[k] from times[k] on (level[0] before).
- Ramp(t0_s, t1_s, v0_nm, v1_nm): linear from v0 to v1 over [t0, t1], constant outside.
- Constant(value_nm).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def _t(t):
    return np.asarray(t, dtype=np.float64)


def _out(t, v, d):
    if np.ndim(t) == 0:
        return float(v), float(d)
    return v, d


@dataclass(frozen=True)
class Constant:
    value_nm: float = 0.0

    def __call__(self, t_s):
        t = _t(t_s)
        return _out(t_s, np.full(t.shape, self.value_nm), np.zeros(t.shape))

    @property
    def amplitude_nm(self):
        return 0.0


@dataclass(frozen=True)
class Sinusoid:
    amplitude_nm: float
    offset_nm: float
    frequency_hz: float
    phase_rad: float = 0.0

    def __call__(self, t_s):
        t = _t(t_s)
        w = 2.0 * math.pi * self.frequency_hz
        arg = w * t + self.phase_rad
        return _out(t_s, self.offset_nm + self.amplitude_nm * np.sin(arg),
                    self.amplitude_nm * w * np.cos(arg))


@dataclass(frozen=True)
class MultiSine:
    amplitude_nm: float            # sum of the component amplitudes
    offset_nm: float
    f_min_hz: float = 0.75
    f_max_hz: float = 5.0
    n_freq: int = 10

    def __post_init__(self):
        if self.n_freq < 1 or not (0 < self.f_min_hz <= self.f_max_hz):
            raise ValueError('MultiSine: need n_freq >= 1 and 0 < f_min_hz <= f_max_hz')

    @property
    def frequencies_hz(self) -> np.ndarray:
        return np.linspace(self.f_min_hz, self.f_max_hz, self.n_freq)

    @property
    def phases_rad(self) -> np.ndarray:
        k = np.arange(1, self.n_freq + 1)
        return -math.pi * k * (k - 1) / self.n_freq           # Schroeder phases

    def __call__(self, t_s):
        t = _t(t_s)
        a = self.amplitude_nm / self.n_freq
        v = np.full(t.shape, self.offset_nm)
        d = np.zeros(t.shape)
        for f, ph in zip(self.frequencies_hz, self.phases_rad):
            w = 2.0 * math.pi * f
            v = v + a * np.sin(w * t + ph)
            d = d + a * w * np.cos(w * t + ph)
        return _out(t_s, v, d)


@dataclass(frozen=True)
class Steps:
    times_s: tuple
    levels_nm: tuple               # len(times) + 1 levels

    def __post_init__(self):
        if len(self.levels_nm) != len(self.times_s) + 1:
            raise ValueError('Steps: need len(levels_nm) == len(times_s) + 1')
        if any(b <= a for a, b in zip(self.times_s, self.times_s[1:])):
            raise ValueError('Steps: times_s must increase')

    def __call__(self, t_s):
        t = _t(t_s)
        idx = np.searchsorted(np.asarray(self.times_s, float), t, side='right')
        v = np.asarray(self.levels_nm, float)[idx]
        return _out(t_s, v, np.zeros(t.shape))


@dataclass(frozen=True)
class Ramp:
    t0_s: float
    t1_s: float
    v0_nm: float
    v1_nm: float

    def __post_init__(self):
        if not self.t1_s > self.t0_s:
            raise ValueError('Ramp: t1_s must be > t0_s')

    def __call__(self, t_s):
        t = _t(t_s)
        slope = (self.v1_nm - self.v0_nm) / (self.t1_s - self.t0_s)
        inside = (t >= self.t0_s) & (t < self.t1_s)
        v = np.where(t < self.t0_s, self.v0_nm,
                     np.where(t >= self.t1_s, self.v1_nm, self.v0_nm + slope * (t - self.t0_s)))
        d = np.where(inside, slope, 0.0)
        return _out(t_s, v, d)


def from_config(sec):
    """A trajectory from a validated config Section with key ``type`` (see scenarios.yaml)."""
    kind = sec.choice('type', ('sinusoid', 'multisine', 'steps', 'ramp', 'constant'))
    if kind == 'sinusoid':
        return Sinusoid(sec.positive('amplitude_nm'), sec.number('offset_nm'),
                        sec.positive('frequency_hz'), sec.number('phase_rad', 0.0))
    if kind == 'multisine':
        return MultiSine(sec.positive('amplitude_nm'), sec.number('offset_nm'),
                         sec.positive('f_min_hz'), sec.positive('f_max_hz'),
                         sec.integer('n_freq', ge=1))
    if kind == 'steps':
        times = sec.raw('times_s')
        levels = sec.raw('levels_nm')
        if not isinstance(times, list) or not isinstance(levels, list):
            raise sec.error('times_s', 'times_s and levels_nm must be lists')
        return Steps(tuple(float(x) for x in times), tuple(float(x) for x in levels))
    if kind == 'ramp':
        return Ramp(sec.number('t0_s'), sec.number('t1_s'), sec.number('v0_nm'),
                    sec.number('v1_nm'))
    return Constant(sec.number('value_nm'))
