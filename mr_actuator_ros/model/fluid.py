"""MR fluid yield stress tau_y(B) (paper section III-B, eq. 3-5) from Carlson's empirical fits.

Carlson (J.D. Carlson, LORD Corp.), field intensity H_f in the fluid (A/m),
iron volume fraction phi:

    tau_y(H_f) = C * 271700 * phi**1.5239 * tanh(6.33e-6 * H_f)          [Pa]
    B(H_f)     = 1.91 * phi**1.133 * (1 - exp(-10.97 * mu0 * H_f)) + mu0 * H_f   [T]

Both are monotone in H_f, so tau_y(B) is obtained parametrically and tabulated on a uniform B
grid (with d tau_y/dB = (d tau/dH_f)/(dB/dH_f), analytic). The curve is even in B: every
function takes |B|.

A ``FluidCurve`` can differ from Carlson's fit in shape and be perturbed, as a real fluid differs
from the fit and a batch from the data sheet:

    tau_true(B) = tau_scale * g(H_f) * tau_carlson(H_f),  H_f = H_f(b_scale * |B|)

with ``g`` the ``shape``: a factor linear in H_f between given points and constant outside them
(e.g. the data sheet's measured points over Carlson's fit, see config/plant.yaml).
"""
from __future__ import annotations

import numpy as np
from ..jit import njit

MU0 = 4e-7 * np.pi  # H/m

_B_MAX_T = 3.0      # tabulated range of |B| (beyond: linear extrapolation, slope ~0)
_N_GRID = 1201      # 2.5 mT spacing


def carlson_b_t(h_a_m, phi):
    """Carlson's B(H_f) of an MR fluid, T (H_f in A/m)."""
    h = np.asarray(h_a_m, dtype=float)
    return 1.91 * phi ** 1.133 * (1.0 - np.exp(-10.97 * MU0 * h)) + MU0 * h


def carlson_tau_pa(h_a_m, phi, c=1.0):
    """Carlson's yield stress tau_y(H_f) of an MR fluid, Pa (H_f in A/m)."""
    h = np.asarray(h_a_m, dtype=float)
    return c * 271700.0 * phi ** 1.5239 * np.tanh(6.33e-6 * h)


class FluidCurve:
    """Yield stress of an MR fluid as a function of the gap flux density |B|.

    ``tau_y(b_t)`` (Pa), ``dtau_db(b_t)`` (Pa/T, d tau_y/d|B| >= 0): floats or arrays.
    ``table()`` gives (b_grid_t, tau_grid_pa, dtau_grid_pa_t) for numba kernels
    (see :func:`fluid_eval`).
    """

    def __init__(self, volume_fraction: float, carlson_c: float = 1.0, tau_scale: float = 1.0,
                 b_scale: float = 1.0, name: str = 'fluid', shape=None):
        if not (0.0 < volume_fraction < 1.0):
            raise ValueError('FluidCurve: volume_fraction must be in (0, 1), '
                             f'got {volume_fraction}')
        for key, v in (('carlson_c', carlson_c), ('tau_scale', tau_scale), ('b_scale', b_scale)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f'FluidCurve: {key} must be > 0, got {v}')
        self.volume_fraction = float(volume_fraction)
        self.carlson_c = float(carlson_c)
        self.tau_scale = float(tau_scale)
        self.b_scale = float(b_scale)
        self.name = str(name)
        self.shape = None
        if shape is not None:
            sh, sg = (tuple(float(x) for x in v) for v in shape)
            if len(sh) != len(sg) or not sh or any(b <= a for a, b in zip(sh, sh[1:])) \
                    or not all(np.isfinite(sh + sg)) or min(sg) <= 0:
                raise ValueError(f'FluidCurve: shape must be (ascending H_f points A/m, factors '
                                 f'> 0) of one length, got {shape!r}')
            self.shape = (sh, sg)
        phi = self.volume_fraction
        # dense parametric curve in H_f, then resampled on a uniform B grid
        h = np.linspace(0.0, (_B_MAX_T * 1.2) / MU0, 200001)
        b = carlson_b_t(h, phi)
        tau = carlson_tau_pa(h, phi, self.carlson_c)
        dtau_dh = self.carlson_c * 271700.0 * phi ** 1.5239 * 6.33e-6 / np.cosh(6.33e-6 * h) ** 2
        if self.shape is not None:
            tau = tau * np.interp(h, *self.shape)
            dtau_dh = np.gradient(tau, h)
            if np.any(np.diff(tau) < 0):
                raise ValueError(f'FluidCurve: shape {shape!r} makes tau_y decrease in H_f')
        db_dh = 1.91 * phi ** 1.133 * 10.97 * MU0 * np.exp(-10.97 * MU0 * h) + MU0
        grid = np.linspace(0.0, _B_MAX_T, _N_GRID)
        bs = grid * self.b_scale
        self._b = grid
        self._tau = self.tau_scale * np.interp(bs, b, tau)
        self._dtau = self.tau_scale * self.b_scale * np.interp(bs, b, dtau_dh / db_dh)

    def tau_y(self, b_t):
        """Yield stress tau_y(|B|), Pa."""
        return _lookup(np.abs(np.asarray(b_t, dtype=float)), self._b, self._tau, self._dtau)[0]

    def dtau_db(self, b_t):
        """d tau_y / d|B|, Pa/T (>= 0)."""
        return _lookup(np.abs(np.asarray(b_t, dtype=float)), self._b, self._tau, self._dtau)[1]

    def table(self):
        """(b_grid_t, tau_grid_pa, dtau_grid_pa_t): uniform ascending B >= 0 grid, float64
        copies."""
        return self._b.copy(), self._tau.copy(), self._dtau.copy()

    def scaled(self, factor: float) -> FluidCurve:
        """The same curve with the yield stress multiplied by ``factor``."""
        return FluidCurve(self.volume_fraction, self.carlson_c, self.tau_scale * factor,
                          self.b_scale, f'{self.name}*{factor:g}', self.shape)

    def perturbed(self, tau_scale: float = 1.0, b_scale: float = 1.0,
                  shape=None) -> FluidCurve:
        """tau'(B) = tau_scale * tau(b_scale * B): a fluid differing from this one; ``shape``
        replaces this one's shape factor (default: kept)."""
        return FluidCurve(self.volume_fraction, self.carlson_c, self.tau_scale * tau_scale,
                          self.b_scale * b_scale, f'{self.name}~',
                          self.shape if shape is None else shape)

    def __repr__(self):
        return (f'FluidCurve({self.name!r}, phi={self.volume_fraction:g}, C={self.carlson_c:g}, '
                f'tau_scale={self.tau_scale:g}, b_scale={self.b_scale:g}'
                + (f', shape={self.shape}' if self.shape else '') + ')')


def shape_through_points(volume_fraction: float, carlson_c: float, h_a_m, tau_pa):
    """The shape factor (H_f points, factors) that takes Carlson's fit through measured
    yield stresses ``tau_pa`` at field intensities ``h_a_m`` (e.g. a data sheet's points)."""
    h = np.asarray(h_a_m, dtype=float)
    g = np.asarray(tau_pa, dtype=float) / carlson_tau_pa(h, volume_fraction, carlson_c)
    return tuple(h.tolist()), tuple(g.tolist())


def _lookup(ab, grid, tau, dtau):
    scalar = ab.ndim == 0
    ab1 = np.atleast_1d(ab).ravel()
    t = np.empty_like(ab1)
    d = np.empty_like(ab1)
    _eval_many(ab1, grid, tau, dtau, t, d)
    if scalar:
        return float(t[0]), float(d[0])
    return t.reshape(ab.shape), d.reshape(ab.shape)


@njit(cache=True)
def _eval_many(b, grid, tau, dtau, out_t, out_d):
    for i in range(b.size):
        out_t[i], out_d[i] = fluid_eval(b[i], grid, tau, dtau)


@njit(cache=True)
def fluid_eval(b, b_grid, tau_grid, dtau_grid):
    """(tau_y(|b|), d tau_y/d|b|) by linear interpolation on a UNIFORM ascending grid from 0.

    Beyond the grid end: linear extrapolation with the last slope (the fluid is saturated).
    """
    ab = abs(b)
    n = b_grid.size
    step = b_grid[1] - b_grid[0]
    x = (ab - b_grid[0]) / step
    if x <= 0.0:
        return tau_grid[0], dtau_grid[0]
    k = int(x)
    if k >= n - 1:
        return tau_grid[n - 1] + dtau_grid[n - 1] * (ab - b_grid[n - 1]), dtau_grid[n - 1]
    f = x - k
    return (tau_grid[k] + f * (tau_grid[k + 1] - tau_grid[k]),
            dtau_grid[k] + f * (dtau_grid[k + 1] - dtau_grid[k]))


@njit(cache=True, inline='always')
def fluid_tau_row(b, b0, inv_step, tau_tab, row):
    """tau_y(|b|) from row ``row`` of a 2-D table on a uniform grid (b0, 1/step); kernel helper."""
    ab = abs(b)
    n = tau_tab.shape[1]
    x = (ab - b0) * inv_step
    if x <= 0.0:
        return tau_tab[row, 0]
    k = int(x)
    if k >= n - 1:
        slope = (tau_tab[row, n - 1] - tau_tab[row, n - 2]) * inv_step
        return tau_tab[row, n - 1] + slope * (ab - b0 - (n - 1) / inv_step)
    f = x - k
    return tau_tab[row, k] + f * (tau_tab[row, k + 1] - tau_tab[row, k])
