"""Blocked (isometric) mode: the joint outputs held by their load cells, which are stiff springs.

The paper's experiments hold the output still against a load cell (section V) and point at "the
stiff force sensors" as a fundamental problem (section VI). A load cell is a spring: the output
inertia on it is a lightly damped mass-spring mode, and the load cell reads its own deflection
force, not the clutch torque. Per arm, with deflections d (rad) of the joints from the held
angles:

    M(q_held) d'' + C d' + K d = tau,   K = diag(k_lc * lever^2),   load cell reads K d,

tau = clutch torques minus the spring (tau_1 = T_pos - T_neg, tau_2 = T_j2 - T_spring,
model/arm.py). M is the arm's mass matrix at the held angles (model/arm_dynamics.mass_matrix; its
diagonal is joint 1 = the whole arm about joint 1 with joint 2 held, joint 2 = link 2 + its
actuator), C gives every mode the damping ratio zeta (modal damping, C = M Phi diag(2 zeta w_i)
Phi' M with the mass-normalised modes Phi). The bench: one output inertia J on k_t.

The substep update is the EXACT discretisation of this linear system for a torque held over the
substep (zero-order hold): x+ = Ad x + Bd tau, x = (d, d'), from the matrix exponential of
[[A, B], [0, 0]] h. No stability limit, no frequency warping at any substep.
"""
from __future__ import annotations

import math

import numpy as np

from .arm_dynamics import mass_matrix


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential (scaling and squaring, Taylor series to machine precision)."""
    a = np.asarray(a, dtype=float)
    nrm = float(np.max(np.sum(np.abs(a), axis=1))) if a.size else 0.0
    s = max(0, int(math.ceil(math.log2(nrm))) + 1) if nrm > 0.5 else 0
    x = a / (2.0 ** s)
    out = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 30):
        term = term @ x / k
        out = out + term
        if np.max(np.abs(term)) < 1e-18 * max(1.0, np.max(np.abs(out))):
            break
    for _ in range(s):
        out = out @ out
    return out


def modal_damping(m: np.ndarray, k: np.ndarray, zeta: float):
    """(C, omega_rad_s, Phi): damping matrix giving every mode the ratio ``zeta``, the natural
    frequencies (ascending) and the mass-normalised mode shapes (Phi' M Phi = I)."""
    ll = np.linalg.cholesky(m)
    li = np.linalg.inv(ll)
    kt = li @ k @ li.T
    w2, v = np.linalg.eigh(0.5 * (kt + kt.T))
    w = np.sqrt(np.maximum(w2, 0.0))
    phi = li.T @ v
    c = m @ phi @ np.diag(2.0 * zeta * w) @ phi.T @ m
    return 0.5 * (c + c.T), w, phi


def discretise(m: np.ndarray, c: np.ndarray, k: np.ndarray, h_s: float):
    """(Ad (2nj,2nj), Bd (2nj,nj)): exact ZOH discretisation of M d'' + C d' + K d = tau."""
    nj = m.shape[0]
    mi = np.linalg.inv(m)
    big = np.zeros((3 * nj, 3 * nj))
    big[:nj, nj:2 * nj] = np.eye(nj)
    big[nj:2 * nj, :nj] = -mi @ k
    big[nj:2 * nj, nj:2 * nj] = -mi @ c
    big[nj:2 * nj, 2 * nj:] = mi
    e = expm(big * h_s)
    return (np.ascontiguousarray(e[:2 * nj, :2 * nj]), np.ascontiguousarray(e[:2 * nj, 2 * nj:]))


class BlockedMount:
    """The held outputs of one plant type: mass matrix, stiffness, damping, discretisation.

    ``inertia`` (nj,nj) kg*m^2, ``stiffness_nm_rad`` k_t (same for every joint), ``zeta``.
    """

    def __init__(self, inertia, stiffness_nm_rad: float, zeta: float, substep_s: float):
        self.m = np.atleast_2d(np.asarray(inertia, dtype=float))
        nj = self.m.shape[0]
        self.k = np.eye(nj) * float(stiffness_nm_rad)
        self.zeta = float(zeta)
        self.c, self.omega_rad_s, self.modes = modal_damping(self.m, self.k, self.zeta)
        self.ad, self.bd = discretise(self.m, self.c, self.k, substep_s)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies of the held outputs, Hz (ascending)."""
        return self.omega_rad_s / (2.0 * math.pi)


def arm_held_inertia(mech: np.ndarray, q2_held_rad: float) -> np.ndarray:
    """Mass matrix (2,2) of the arm at the held joint-2 angle (actuator inertias included)."""
    m11, m12, m22, _ = mass_matrix(float(q2_held_rad), mech)
    return np.array([[m11, m12], [m12, m22]])
