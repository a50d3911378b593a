"""The 2-DOF arm's rigid-body dynamics (paper section V's planar two-link arm): mass matrix,
accelerations with joint stops, kinetic energy. numba-compiled, used by the plant's kernel
(model/kernel.py) and the blocked mount (model/mount.py).

    M(q) qdd + C(q, qd) qd + G(q) = tau - b qd + tau_limits

with joint stops as stiff spring-dampers; gravity in the plane, default 0 = horizontal plane.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import njit

# mech layout
M_M1, M_M2, M_L1, M_LC1, M_LC2, M_I1, M_I2, M_IA1, M_IA2, M_G, M_B1, M_B2, \
    M_LO1, M_HI1, M_LO2, M_HI2, M_KLIM, M_BLIM = range(18)


def pack_mech(ap) -> np.ndarray:
    """Packed float64 arm parameters for the kernels."""
    (lo1, hi1), (lo2, hi2) = ap.joint_limits_rad
    return np.array([ap.mass_kg[0], ap.mass_kg[1], ap.length_m[0], ap.com_m[0], ap.com_m[1],
                     ap.inertia_kg_m2[0], ap.inertia_kg_m2[1], ap.actuator_inertia_kg_m2[0],
                     ap.actuator_inertia_kg_m2[1], ap.gravity_m_s2, ap.joint_damping_nm_s[0],
                     ap.joint_damping_nm_s[1], lo1, hi1, lo2, hi2, ap.limit_stiffness_nm_rad,
                     ap.limit_damping_nm_s], dtype=np.float64)


@njit(cache=True, inline="always", fastmath=True)
def mass_matrix(q2, mech):
    """(M11, M12, M22, h) of the planar two-link arm; h = m2*l1*lc2*sin(q2)."""
    m2 = mech[1]
    l1 = mech[2]
    lc2 = mech[4]
    c2 = math.cos(q2)
    m11 = (mech[0] * mech[3] ** 2 + mech[5] + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2)
           + mech[6] + mech[7])
    m12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + mech[6]
    m22 = m2 * lc2 * lc2 + mech[6] + mech[8]
    return m11, m12, m22, m2 * l1 * lc2 * math.sin(q2)


@njit(cache=True, inline="always", fastmath=True)
def _stop(q, qd, lo, hi, k, b):
    if q < lo:
        return k * (lo - q) - b * qd
    if q > hi:
        return k * (hi - q) - b * qd
    return 0.0


@njit(cache=True, fastmath=True)
def arm_accel(q1, q2, qd1, qd2, tau1, tau2, mech, e1=0.0, e2=0.0):
    """Joint accelerations under actuator torques tau (N*m), damping, stops and gravity.

    ``e1, e2`` (kg*m^2): dt * (velocity derivative of the actuator's resisting torque) added to
    the mass matrix diagonal, i.e. a linearly implicit Euler step for stiff clutch damping
    (0 gives the explicit accelerations).
    """
    m11, m12, m22, h = mass_matrix(q2, mech)
    m11 += e1
    m22 += e2
    g = mech[9]
    g1 = 0.0
    g2 = 0.0
    if g != 0.0:
        c12 = math.cos(q1 + q2)
        g1 = ((mech[0] * mech[3] + mech[1] * mech[2]) * g * math.cos(q1)
              + mech[1] * mech[4] * g * c12)
        g2 = mech[1] * mech[4] * g * c12
    r1 = (tau1 - mech[10] * qd1 + _stop(q1, qd1, mech[12], mech[13], mech[16], mech[17])
          + h * qd2 * (2.0 * qd1 + qd2) - g1)
    r2 = (tau2 - mech[11] * qd2 + _stop(q2, qd2, mech[14], mech[15], mech[16], mech[17])
          - h * qd1 * qd1 - g2)
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


def kinetic_energy_j(ap, q, qd) -> np.ndarray:
    """Kinetic energy 0.5*qd'M(q)qd of arms (n,), J; q, qd (n,2)."""
    mech = pack_mech(ap)
    q = np.atleast_2d(q)
    qd = np.atleast_2d(qd)
    out = np.empty(q.shape[0])
    for p in range(q.shape[0]):
        m11, m12, m22, _ = mass_matrix(q[p, 1], mech)
        out[p] = 0.5 * (m11 * qd[p, 0] ** 2 + 2 * m12 * qd[p, 0] * qd[p, 1] + m22 * qd[p, 1] ** 2)
    return out
