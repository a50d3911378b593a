"""Shared helpers of the core tests: small local fluid curves with the FluidCurve interface, and
one sample of the arm's closed loop offline."""
import numpy as np

from mr_actuator_ros.model import clutch_slip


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


def control_sample(loop, plant, setpoint_nm, *, hold=None, load_cell: bool = True):
    """One sample of the torque_controller's loop (ArmTorqueLoop) on an offline ArmPlant: read
    the sensors, compute the (n,3) currents (A) from the (n,2) joint setpoints (N*m), step the
    plant with them. ``load_cell=False`` withholds the load cells (the supervisor's input).
    Returns (the measurement the loop read, a copy of the currents)."""
    m = plant.measure()
    i = loop.step(setpoint_nm, m.field_t, clutch_slip(m.motor_vel_rad_s, m.joint_vel_rad_s),
                  m.load_cell_nm if load_cell else None, hold=hold).copy()
    plant.step(i)
    return m, i
