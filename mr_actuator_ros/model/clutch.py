"""Clutch slip and transmitted torque (paper eq. 5), and the per-clutch parameter packing.

Each clutch transmits torque in the direction of its slip, in its OWN frame
(docs/interfaces.md: torques in the clutch's frame): slip
``w_c = motor_speed - dir_c * joint_vel[j_c]`` with dir = (+1, -1, +1),
j = (0, 0, 1) for (joint1_pos, joint1_neg, joint2): the antagonistic pair's input shafts
counter-rotate. Eq. 5 with a smooth sign near zero slip:

    T_c = p1 * tau_y(B) * tanh(w_c / w0) + p2 * w_c,
    p1 = 4*N*pi*(R2^3 - R1^3)/3,   p2 = N*pi*eta*(R2^4 - R1^4)/l_f.
"""
from __future__ import annotations

import math

import numpy as np
from ..jit import njit

CLUTCHES = ('joint1_pos', 'joint1_neg', 'joint2')
JOINTS = ('joint1', 'joint2')
CLUTCH_DIR = np.array([1.0, -1.0, 1.0])   # input direction of each clutch in its joint's frame
CLUTCH_JOINT = np.array([0, 0, 1], dtype=np.int64)

# columns of the packed per-clutch parameter array used by the kernels
P_H_PER_A, P_I_LIM, P_AMP_BW, P_MS, P_A, P_K, P_C, P_ALPHA, P_LAMBDA, P_P1, P_P2, P_W0 = range(12)
N_CPAR = 12


def p1_m3(n_disks: int, r_outer_m: float, r_inner_m: float) -> float:
    """Eq. 5 yield-stress factor p1 = 4*N*pi*(R2^3 - R1^3)/3, m^3."""
    return 4.0 * n_disks * math.pi * (r_outer_m ** 3 - r_inner_m ** 3) / 3.0


def p2_nm_s(n_disks: int, r_outer_m: float, r_inner_m: float, gap_m: float,
            viscosity_pa_s: float) -> float:
    """Eq. 5 viscous factor p2 = N*pi*eta*(R2^4 - R1^4)/l_f, N*m*s/rad."""
    return n_disks * math.pi * viscosity_pa_s * (r_outer_m ** 4 - r_inner_m ** 4) / gap_m


def clutch_slip(motor_vel_rad_s, joint_vel_rad_s) -> np.ndarray:
    """Slip speeds (n, 3) of (joint1_pos, joint1_neg, joint2), rad/s, each in its clutch's frame.

    ``motor_vel_rad_s``: scalar or (n,); ``joint_vel_rad_s``: (2,) or (n, 2).
    """
    qd = np.atleast_2d(np.asarray(joint_vel_rad_s, dtype=float))
    if qd.shape[-1] != 2:
        raise ValueError(f'clutch_slip: joint_vel_rad_s must have 2 columns, got shape {qd.shape}')
    wm = np.asarray(motor_vel_rad_s, dtype=float).reshape(-1, 1)
    return wm - CLUTCH_DIR[None, :] * qd[:, CLUTCH_JOINT]


@njit(cache=True, inline="always", fastmath=True)
def clutch_torque(tau_y_pa, slip_rad_s, p1, p2, w0):
    """Eq. 5 with a smooth sign: p1*tau_y*tanh(w/w0) + p2*w (N*m, signed like the slip)."""
    x = slip_rad_s / w0
    if x > 20.0:       # tanh(20) = 1 - 8e-18
        sg = 1.0
    elif x < -20.0:
        sg = -1.0
    else:
        sg = math.tanh(x)
    return p1 * tau_y_pa * sg + p2 * slip_rad_s


def pack_clutch(cp) -> np.ndarray:
    """Packed float64 parameter row of a ClutchParams for the kernels (see P_* columns)."""
    row = np.empty(N_CPAR)
    row[P_H_PER_A] = cp.n_turns / cp.path_length_m
    row[P_I_LIM] = cp.current_limit_a
    row[P_AMP_BW] = cp.amp_bandwidth_hz
    row[P_MS] = cp.ms_a_m
    row[P_A] = cp.a_a_m
    row[P_K] = cp.k_a_m
    row[P_C] = cp.c_rev
    row[P_ALPHA] = cp.alpha_eff
    row[P_LAMBDA] = cp.lambda_eq2
    row[P_P1] = cp.p1_m3
    row[P_P2] = cp.p2_nm_s
    row[P_W0] = cp.smooth_slip_rad_s
    return row


@njit(cache=True, inline='always', fastmath=True)
def clutch_dtorque_dslip(tau_y_pa, slip_rad_s, p1, p2, w0):
    """d T_c / d w of eq. 5 with the smooth sign: p1*tau_y*(1 - tanh^2(w/w0))/w0 + p2 >= 0."""
    x = slip_rad_s / w0
    if x > 20.0 or x < -20.0:
        return p2
    sg = math.tanh(x)
    return p1 * tau_y_pa * (1.0 - sg * sg) / w0 + p2
