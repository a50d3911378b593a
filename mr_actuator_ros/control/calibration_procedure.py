"""The clutch calibration as a procedure one control step at a time (``mr_arm calibrate``'s).

With the outputs blocked on their load cells, for each clutch in turn (the others at 0 A):

1. ``demagnetise`` every clutch: a decaying alternating current, ``demag_s`` long at
   ``demag_hz``, from the current limit to 0;
2. ``zero``: at 0 A, the mean Hall reading over ``zero_s`` is the clutch's Hall zero, the mean
   load-cell reading the joint's baseline torque (viscous drag, the spring of joint 2);
3. ``ramp`` the clutch's current slowly from 0 to its limit and back (``ramp_s``), recording its
   zeroed Hall reading and the load cell's change from the baseline;
4. ``fit`` its yield-stress curve (control/calibration.fit_curve): the yield stress of each
   sample is the torque change over the geometry factor p1 (eq. 5), both ramp branches averaged.

Each clutch's figures, from its samples only: the fit's RMS torque residual over the ramp's field
range (``fit_residual_nm``) and, given an operating torque, the field where the fitted curve
gives it (``op_field_t``) and the RMS residual of the samples within ``OP_BAND_T`` of that field
(``op_residual_nm``).

The procedure sees only what a controller sees (Hall and load-cell samples) and is told what
the controllers are told (p1, the current limit, the clutch's joint and direction). It is driven
the same way offline (experiments/calibrate.py, on the plant) and over topics: ``command()``
gives the coil currents of the next step, ``observe()`` takes the sample that step produced.
"""
from __future__ import annotations

import math

import numpy as np

from .calibration import Calibration, ClutchCalibration, fit_curve

DEFAULTS = {'demag_s': 4.0, 'demag_hz': 5.0, 'zero_s': 0.5, 'ramp_s': 20.0}
PHASES = ('demagnetise', 'zero', 'ramp')
OP_TORQUE_NM = {'arm': 3.0, 'bench': 35.0}    # the scenarios' mean desired clutch torque, N*m
OP_BAND_T = 0.02     # the samples within this of the operating field give its residual, T


def operating_point(b_t, tau_pa, grid_t, table_pa, p1_m3: float, op_torque_nm: float) -> dict:
    """The field |B| (T) where the fitted table gives the yield torque p1 * tau_y =
    ``op_torque_nm`` (eq. 5), and the RMS torque residual (N*m) of the samples within OP_BAND_T
    of it (NaN if none)."""
    b_op = float(np.interp(op_torque_nm / p1_m3, table_pa, grid_t))
    b = np.abs(np.asarray(b_t, dtype=float))
    near = np.abs(b - b_op) <= OP_BAND_T
    err = p1_m3 * (np.asarray(tau_pa, dtype=float)[near] - np.interp(b[near], grid_t, table_pa))
    return {'op_torque_nm': float(op_torque_nm), 'op_field_t': b_op,
            'op_residual_nm': float(np.sqrt(np.mean(err ** 2))) if err.size else math.nan}


def check_settings(settings: dict) -> dict:
    """DEFAULTS updated by ``settings``; ValueError naming an unknown or non-positive one."""
    cfg = {**DEFAULTS, **settings}
    unknown = set(cfg) - set(DEFAULTS)
    if unknown:
        raise ValueError(f'calibrate: unknown settings {sorted(unknown)}')
    for k, v in cfg.items():
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f'calibrate: {k} must be > 0, got {v!r}')
    return cfg


def procedure_steps(n_clutches: int, dt_s: float, **settings) -> int:
    """The control samples the procedure commands (its ``total_steps``), from its settings."""
    cfg = check_settings(settings)
    per_clutch = int(round(cfg['demag_s'] / dt_s)) + int(round(cfg['zero_s'] / dt_s)) + \
        2 * int(round(cfg['ramp_s'] / 2 / dt_s))
    return n_clutches * per_clutch


def demag_schedule(limits_a, dt_s: float, seconds: float, hz: float) -> np.ndarray:
    """(steps, nc): every clutch driven by limit * (1 - t/T) * sin(2 pi f t), A."""
    t = np.arange(int(round(seconds / dt_s))) * dt_s
    env = np.clip(1.0 - t / seconds, 0.0, 1.0)
    return np.outer(env * np.sin(2 * np.pi * hz * t), np.asarray(limits_a, dtype=float))


class CalibrationProcedure:
    """The module's procedure over ``clutches`` (each with ``name``, ``current_limit_a``,
    ``p1_m3``, ``fluid_datasheet``), clutch k acting on joint ``clutch_joint[k]`` in direction
    ``clutch_dir[k]``, at ``dt_s`` per step.

    Per step: ``command()`` -> currents (A, one per clutch), then ``observe(hall_t,
    load_cell_nm)`` with the sample that command produced, until ``done``; then ``result()``.
    ``phase``, ``clutch`` and ``fraction_done`` say where it is (feedback). ``op_torque_nm``:
    the operating torque of the figures (N*m; None: none)."""

    def __init__(self, clutches, clutch_joint, clutch_dir, dt_s: float, plant: str = 'arm',
                 op_torque_nm: float | None = None, **settings):
        self.cfg = check_settings(settings)
        self.op_torque_nm = op_torque_nm
        self.clutches = list(clutches)
        self.cjoint, self.cdir = np.asarray(clutch_joint), np.asarray(clutch_dir, dtype=float)
        self.dt_s, self.plant = float(dt_s), plant
        nc = len(self.clutches)
        limits = [c.current_limit_a for c in self.clutches]
        demag = demag_schedule(limits, dt_s, self.cfg['demag_s'], self.cfg['demag_hz'])
        zero = np.zeros((int(round(self.cfg['zero_s'] / dt_s)), nc))
        self.half = int(round(self.cfg['ramp_s'] / 2 / dt_s))
        self.segments = []                  # (clutch index, phase, (steps, nc) currents, A)
        for k, c in enumerate(self.clutches):
            ramp = np.zeros((2 * self.half, nc))
            ramp[:, k] = np.concatenate([np.linspace(0.0, c.current_limit_a, self.half),
                                         np.linspace(c.current_limit_a, 0.0, self.half)])
            self.segments += [(k, 'demagnetise', demag), (k, 'zero', zero), (k, 'ramp', ramp)]
        self.total_steps = sum(len(s[2]) for s in self.segments)
        self.steps = 0                      # commands observed
        self._seg, self._i = 0, 0
        self._hall, self._lc = [], []        # the current segment's samples
        self._zero = self._base = 0.0
        self.fitted: dict[str, ClutchCalibration] = {}

    @property
    def done(self) -> bool:
        return self._seg >= len(self.segments)

    @property
    def phase(self) -> str:
        return 'done' if self.done else self.segments[self._seg][1]

    @property
    def clutch(self) -> str:
        return '' if self.done else self.clutches[self.segments[self._seg][0]].name

    @property
    def fraction_done(self) -> float:
        return self.steps / self.total_steps

    def command(self) -> np.ndarray:
        """The coil currents (A) of the next step."""
        if self.done:
            raise RuntimeError('calibration: done, no more commands')
        return self.segments[self._seg][2][self._i]

    def observe(self, hall_t, load_cell_nm) -> None:
        """The sample (each clutch's Hall reading, T; each joint's load cell, N*m) that the last
        command produced."""
        k, phase, sched = self.segments[self._seg]
        if phase != 'demagnetise':
            self._hall.append(float(hall_t[k]))
            self._lc.append(float(load_cell_nm[self.cjoint[k]]))
        self._i += 1
        self.steps += 1
        if self._i == len(sched):
            self._end_segment(k, phase)
            self._seg, self._i = self._seg + 1, 0
            self._hall, self._lc = [], []

    def _end_segment(self, k: int, phase: str) -> None:
        if phase == 'zero':
            self._zero, self._base = float(np.mean(self._hall)), float(np.mean(self._lc))
        elif phase == 'ramp':
            c = self.clutches[k]
            b = np.asarray(self._hall) - self._zero
            tau = self.cdir[k] * (np.asarray(self._lc) - self._base) / c.p1_m3   # yield stress, Pa
            rising = np.arange(2 * self.half) < self.half
            grid, table, bmax, resid = fit_curve(b, tau, rising, c.fluid_datasheet)
            figures = {'fit_residual_nm': resid * c.p1_m3, 'ramp_samples': int(2 * self.half)}
            if self.op_torque_nm is not None:
                figures.update(operating_point(b, tau, grid, table, c.p1_m3, self.op_torque_nm))
            self.fitted[c.name] = ClutchCalibration(c.name, self._zero, grid, table, bmax, figures)

    def result(self, **procedure) -> Calibration:
        """The Calibration (``procedure``: what else to record of how it ran, e.g. the seed)."""
        if not self.done:
            raise RuntimeError(f'calibration: not done ({self.phase} of {self.clutch})')
        info = {'plant': self.plant, **procedure, 'dt_s': self.dt_s,
                **{k: float(v) for k, v in self.cfg.items()},
                'steps': 'demagnetise, zero at 0 A, ramp 0 -> limit -> 0 per clutch'}
        return Calibration(self.plant, dict(self.fitted), info)
