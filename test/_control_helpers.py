"""Shared helpers of test_control_*.py: a small local fluid curve with the FluidCurve interface."""
import numpy as np


class TableCurve:
    """tau_y on a small ascending |B| grid, linear interpolation (the FluidCurve interface)."""

    def __init__(self, b, tau, dtau):
        self._b = np.asarray(b, float)
        self._tau = np.asarray(tau, float)
        self._dtau = np.asarray(dtau, float)

    def tau_y(self, b):
        return np.interp(np.abs(b), self._b, self._tau)

    def dtau_db(self, b):
        return np.interp(np.abs(b), self._b, self._dtau)

    def table(self):
        return self._b.copy(), self._tau.copy(), self._dtau.copy()


def linear_curve():
    """tau_y = 40 kPa/T * |B| up to 1 T, then 10 kPa/T (saturating)."""
    return TableCurve([0.0, 1.0, 2.0], [0.0, 40e3, 50e3], [40e3, 40e3, 10e3])


def carlson_like_curve():
    """A smooth saturating tau_y(B) = 48 kPa * tanh(1.6 B) on a fine grid."""
    b = np.linspace(0.0, 3.0, 601)
    return TableCurve(b, 48e3 * np.tanh(1.6 * b), 48e3 * 1.6 / np.cosh(1.6 * b) ** 2)
