"""Supervisor: the torque loops' safety limits, as a hardware interface's (ros2_control's limits).

Per arm, every control sample, it trips when

- a joint's load cell reads beyond that joint's capacity by ``capacity_margin`` (joint 1: the
  larger clutch capacity; joint 2: its clutch's), or a clutch's torque estimate (eq. 6) beyond
  its clutch's capacity by the same margin; or
- the tracking error (desired joint torque - load cell) shows a sustained oscillation: its RMS
  above ``oscillation_band_hz`` (2nd-order Butterworth high-pass), averaged over
  ``oscillation_window_s`` (exponential), above ``oscillation_rms_nm``.

A tripped arm stays tripped until :meth:`rearm`: the loops command 0 A on every clutch (the
passive state of an MR joint) and do not adapt. The thresholds come from measurements
(controller.yaml ``arm.supervisor``; docs/measurements.md "Supervisor").
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ..jit import njit


@dataclass(frozen=True)
class SupervisorParams:
    capacity_margin: float        # - : trip above (1 + margin) x capacity
    oscillation_band_hz: float    # Hz: high-pass corner of the error's oscillation band
    oscillation_window_s: float   # s : averaging time constant of the band's mean square
    oscillation_rms_nm: float     # N*m: trip above this band RMS


REASONS = ('', 'load cell beyond capacity', 'estimate beyond capacity', 'sustained oscillation')


@njit(cache=True)
def _supervise(des, lc, est, lc_limit, est_limit, b, a1, a2, g, rms_limit, state, ms, ms_peak,
               enabled, tripped, reason, which):
    """One sample for n arms. des, lc (n,2) N*m; est (n,3) N*m (NaN: none); state (n,2,4)
    biquad memory x1 x2 y1 y2; ms (n,2) band mean square. Sets tripped/reason/which (joint or
    clutch index) of arms that trip now; NaN inputs are skipped. Returns (arms that tripped now,
    arms tripped in all), so that the caller needs no reduction over ``tripped``."""
    n = des.shape[0]
    new = 0
    for p in range(n):
        was = tripped[p]
        for j in range(2):
            x = des[p, j] - lc[p, j]
            if not math.isfinite(x):
                continue
            s = state[p, j]
            y = b * (x - 2.0 * s[0] + s[1]) - a1 * s[2] - a2 * s[3]
            s[1] = s[0]
            s[0] = x
            s[3] = s[2]
            s[2] = y
            ms[p, j] += (y * y - ms[p, j]) * g
            if ms[p, j] > ms_peak[p, j]:
                ms_peak[p, j] = ms[p, j]
        if not enabled or tripped[p]:
            continue
        _check_limits(p, lc, est, lc_limit, est_limit, rms_limit, ms, tripped, reason, which)
        if tripped[p] and not was:
            new += 1
    total = 0
    for p in range(n):
        if tripped[p]:
            total += 1
    return new, total


@njit(cache=True, inline='always')
def _check_limits(p, lc, est, lc_limit, est_limit, rms_limit, ms, tripped, reason, which):
    """Arm p's limits (load cells, band RMS, estimates): trips it on the first one exceeded."""
    for j in range(2):
        if abs(lc[p, j]) > lc_limit[j]:
            tripped[p], reason[p], which[p] = True, 1, j
            return
        if ms[p, j] > rms_limit * rms_limit:
            tripped[p], reason[p], which[p] = True, 3, j
            return
    for c in range(3):
        if abs(est[p, c]) > est_limit[c]:
            tripped[p], reason[p], which[p] = True, 2, c
            return


class Supervisor:
    """Trips per arm (n arms); ``update`` once per control sample (see the module docstring)."""

    def __init__(self, params: SupervisorParams, clutch_capacity_nm, dt_s: float, n: int = 1):
        cap = np.asarray(clutch_capacity_nm, dtype=np.float64)
        if cap.shape != (3,) or not np.all(cap > 0):
            raise ValueError(f'clutch_capacity_nm: needs 3 positive capacities, got {cap!r}')
        if not (params.capacity_margin >= 0 and params.oscillation_band_hz > 0 and
                params.oscillation_window_s > 0 and params.oscillation_rms_nm > 0):
            raise ValueError('supervisor: margins, band, window and threshold '
                             f'must be > 0: {params}')
        if params.oscillation_band_hz >= 0.5 / dt_s:
            raise ValueError(f'supervisor: oscillation_band_hz {params.oscillation_band_hz} must '
                             f'be below the Nyquist frequency {0.5 / dt_s:g} Hz')
        self.params = params
        self.n = int(n)
        k = 1.0 + params.capacity_margin
        self.joint_capacity_nm = np.array([max(cap[0], cap[1]), cap[2]])
        self.lc_limit_nm = k * self.joint_capacity_nm
        self.est_limit_nm = k * cap
        w = math.tan(math.pi * params.oscillation_band_hz * dt_s)    # bilinear, pre-warped
        q = math.sqrt(2.0)
        a0 = 1.0 + q * w + w * w
        self._b, self._a1, self._a2 = (1.0 / a0, 2.0 * (w * w - 1.0) / a0,
                                       (1.0 - q * w + w * w) / a0)
        self._g = min(1.0, dt_s / params.oscillation_window_s)
        self._state = np.zeros((self.n, 2, 4))
        self.band_ms = np.zeros((self.n, 2))
        self.band_ms_peak = np.zeros((self.n, 2))     # since take_band_peak_nm
        self.tripped = np.zeros(self.n, dtype=np.bool_)
        self._reason = np.zeros(self.n, dtype=np.int64)
        self._which = np.zeros(self.n, dtype=np.int64)
        self.enabled = True
        self._nan3 = np.full((self.n, 3), np.nan)
        self.trips = 0
        self.n_tripped = 0                            # arms tripped, as of the last update

    def update(self, desired_nm, load_cell_nm, estimate_nm=None) -> np.ndarray:
        """One sample: desired joint torques and load cells (n,2), clutch estimates (n,3) or
        None. Returns the (n,) tripped flags (latched)."""
        est = self._nan3 if estimate_nm is None else np.asarray(estimate_nm, dtype=np.float64)
        self.counted(*_supervise(np.asarray(desired_nm, dtype=np.float64),
                                 np.asarray(load_cell_nm, dtype=np.float64), est,
                                 *self.kernel_args))
        return self.tripped

    @property
    def enabled(self) -> bool:
        """Whether the supervisor trips (off: the band RMS is still computed and reported)."""
        return self._enabled

    @enabled.setter
    def enabled(self, on: bool) -> None:
        self._enabled = bool(on)
        # _supervise's arguments after (desired, load cells, estimates)
        self.kernel_args = (self.lc_limit_nm, self.est_limit_nm, self._b, self._a1, self._a2,
                            self._g, self.params.oscillation_rms_nm, self._state,
                            self.band_ms, self.band_ms_peak, self._enabled, self.tripped,
                            self._reason, self._which)

    def counted(self, new: int, total: int) -> None:
        """Count what a _supervise call returned: ``new`` arms tripped now, ``total`` in all."""
        self.trips += new
        self.n_tripped = total

    def take_band_peak_nm(self) -> np.ndarray:
        """(n,2) the band RMS's peak since the last call, N*m (for a periodic report)."""
        out = np.sqrt(self.band_ms_peak)
        self.band_ms_peak[:] = self.band_ms
        return out

    def reason(self, p: int = 0) -> str:
        """Why arm p tripped, in words ('' if it did not)."""
        r, w = int(self._reason[p]), int(self._which[p])
        if not self.tripped[p]:
            return ''
        if r == 2:
            return (f'clutch {w} torque estimate beyond {self.est_limit_nm[w]:.1f} N*m '
                    f'({1 + self.params.capacity_margin:g} x capacity)')
        if r == 1:
            return (f'joint{w + 1} load cell beyond {self.lc_limit_nm[w]:.1f} N*m '
                    f'({1 + self.params.capacity_margin:g} x capacity)')
        return (f'joint{w + 1} sustained oscillation: error RMS above '
                f'{self.params.oscillation_band_hz:g} Hz over '
                f'{self.params.oscillation_window_s:g} s '
                f'beyond {self.params.oscillation_rms_nm:g} N*m')

    def rearm(self) -> None:
        """Clear the trips and the band's memory (the loops restart from rest)."""
        self.tripped[:] = False
        self.n_tripped = 0
        self._reason[:] = 0
        self._state[:] = 0.0
        self.band_ms[:] = 0.0
