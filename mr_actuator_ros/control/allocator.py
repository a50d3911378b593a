"""JointTorqueAllocator: desired joint torques -> desired clutch torque magnitudes (chosen here).

Clutch order CLUTCHES = (joint1_pos, joint1_neg, joint2); tau_1 = T_pos - T_neg,
tau_2 = T_j2 - T_spring.

Joint 1 (antagonistic pair), smooth with exact derivatives:

    s(tau)  = (tau + sqrt(tau^2 + 4 b^2)) / 2           (s(tau) - s(-tau) = tau, s > 0, C-infinity)
    T_pos   = T_floor + s(tau_1),    T_neg = T_floor + s(-tau_1)
    dT_pos  = (1 + tau_1/r) / 2 * dtau_1,   dT_neg = -(1 - tau_1/r) / 2 * dtau_1,
              r = sqrt(tau_1^2 + 4 b^2)

so T_pos - T_neg = tau_1 exactly, both clutches stay >= T_floor (engaged above their remanent and
viscous torque) and at tau_1 = 0 each carries T_floor + b (the bias).

Joint 2 (clutch against the constant-force spring): T_j2 = tau_2 + T_spring, dT_j2 = dtau_2.
A request below what the clutch can give (T_j2 < joint2_floor_nm, i.e. tau_2 more negative than
the spring allows) or above its capacity is clipped (derivative 0) and reported in ``clipped``.
Joint-1 requests beyond a clutch's capacity are clipped and reported the same way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from ..jit import njit


def _lanes(x, n):
    """``x`` as the kernel's (n,) float64 lanes (a float: the same for every lane)."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,):
        return x
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 0:
        return np.full(n, float(a))
    a = a.reshape(-1)
    if a.shape[0] != n:
        raise ValueError(f'joint torque input: expected {n} values, got {a.shape[0]}')
    return a


@njit(cache=True)
def _alloc_kernel(t1, d1, t2, d2, floor1, bias, floor2, spring, cap, out, dout, clip):
    for j in range(t1.shape[0]):
        root = np.sqrt(t1[j] * t1[j] + 4.0 * bias * bias)
        out[j, 0] = floor1 + 0.5 * (t1[j] + root)
        out[j, 1] = floor1 + 0.5 * (root - t1[j])
        dout[j, 0] = 0.5 * (1.0 + t1[j] / root) * d1[j]
        dout[j, 1] = -0.5 * (1.0 - t1[j] / root) * d1[j]
        out[j, 2] = t2[j] + spring
        dout[j, 2] = d2[j]
        for c in range(3):
            clip[j, c] = False
        if out[j, 2] < floor2:
            out[j, 2] = floor2
            dout[j, 2] = 0.0
            clip[j, 2] = True
        for c in range(3):
            if out[j, c] > cap[c]:
                out[j, c] = cap[c]
                dout[j, c] = 0.0
                clip[j, c] = True


@dataclass(frozen=True)
class AllocatorParams:
    joint1_floor_nm: float = 1.5        # N*m ; minimum torque of each joint-1 clutch
    joint1_bias_nm: float = 0.5         # N*m ; b of s(tau): extra torque of both at tau_1 = 0
    joint2_floor_nm: float = 1.5        # N*m ; minimum torque the joint-2 clutch is asked for


class JointTorqueAllocator:
    """Joint torques of n arms -> (n, 3) clutch torque magnitudes and derivatives."""

    def __init__(self, params: AllocatorParams, spring_torque_nm: float, capacity_nm, n: int = 1):
        cap = np.asarray(capacity_nm, dtype=np.float64)
        if cap.shape != (3,) or not np.all(np.isfinite(cap)) or np.any(cap <= 0):
            raise ValueError('capacity_nm: needs 3 positive clutch capacities (N*m), '
                             f'got {capacity_nm!r}')
        if params.joint1_bias_nm <= 0:
            raise ValueError('allocator.joint1_bias_nm: must be > 0 '
                             '(the split is smooth only then)')
        if params.joint1_floor_nm < 0 or params.joint2_floor_nm < 0:
            raise ValueError('allocator floors must be >= 0')
        if not np.isfinite(spring_torque_nm):
            raise ValueError('spring_torque_nm: must be finite')
        self.params = params
        self.spring_torque_nm = float(spring_torque_nm)
        self.capacity_nm = cap
        self.n = int(n)
        self.torque_nm = np.zeros((n, 3))
        self.torque_dot_nm_s = np.zeros((n, 3))
        self.clipped = np.zeros((n, 3), dtype=bool)
        # _alloc_kernel's arguments after the joint torques (its outputs, in place)
        self.kernel_args = (params.joint1_floor_nm, params.joint1_bias_nm,
                            params.joint2_floor_nm, self.spring_torque_nm, self.capacity_nm,
                            self.torque_nm, self.torque_dot_nm_s, self.clipped)

    def allocate(self, tau1_nm, dtau1_nm_s, tau2_nm=0.0, dtau2_nm_s=0.0):
        """Returns (torque_nm (n,3), torque_dot_nm_s (n,3), clipped (n,3) bool) (reused
        buffers)."""
        n = self.n
        _alloc_kernel(_lanes(tau1_nm, n), _lanes(dtau1_nm_s, n), _lanes(tau2_nm, n),
                      _lanes(dtau2_nm_s, n), *self.kernel_args)
        return self.torque_nm, self.torque_dot_nm_s, self.clipped

    @staticmethod
    def clutch_measured_from_joint(torque_des_nm, joint_meas_nm, joint_des_nm, spring_torque_nm):
        """Per-clutch 'measured' torques for a PID that only has the joint load cells.

        Joint 1: the joint error e_1 = tau_1,d - tau_1,meas is shared by the pair, each clutch sees
        half of it with its own sign: T_pos,meas = T_pos,d - e_1/2, T_neg,meas = T_neg,d + e_1/2
        (so the pair's correction adds up to the joint error). Joint 2: T_j2 = tau_2,meas + spring.
        Inputs (n,3), (n,2), (n,2); returns (n,3).
        """
        td = np.asarray(torque_des_nm, dtype=np.float64)
        out = np.empty(td.shape)
        _measured_kernel(np.ascontiguousarray(td).reshape(-1, 3),
                         np.ascontiguousarray(joint_meas_nm, dtype=np.float64).reshape(-1, 2),
                         np.ascontiguousarray(joint_des_nm, dtype=np.float64).reshape(-1, 2),
                         float(spring_torque_nm), out.reshape(-1, 3))
        return out


@njit(cache=True)
def _measured_kernel(td, jm, jd, spring, out):
    """clutch_measured_from_joint of (n,3), (n,2), (n,2) into ``out`` (n,3)."""
    for j in range(td.shape[0]):
        e1 = jd[j, 0] - jm[j, 0]
        out[j, 0] = td[j, 0] - 0.5 * e1
        out[j, 1] = td[j, 1] + 0.5 * e1
        out[j, 2] = jm[j, 1] + spring
