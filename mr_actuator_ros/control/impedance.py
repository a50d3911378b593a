"""A joint impedance law: the torque setpoint of a moving (free-mode) arm from its own joint state.

``tau = K (q_d(t) - q) - D qdot`` (N*m), with the target angle q_d(t) = centre + amplitude *
sin(2 pi f t) (rad). Not in the paper, whose experiments hold the outputs on load cells: it gives
the free arm something bounded to do (an open-loop torque on a free inertia integrates every
tracking error into drift until a stop). The torque loops track tau as any other setpoint; the
law reads the angles and velocities of the same sample the loops read, so in lockstep it is part
of the step (offline: experiments/offline.py; over ROS: torque_reference on mr_arm/sensors).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class JointImpedance:
    stiffness_nm_rad: float         # K, N*m/rad
    damping_nm_s_rad: float         # D, N*m*s/rad
    center_rad: float               # the target's centre, rad
    amplitude_rad: float            # the target's amplitude, rad
    frequency_hz: float             # the target's frequency, Hz

    def __post_init__(self):
        for name in ('stiffness_nm_rad', 'damping_nm_s_rad', 'amplitude_rad'):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f'JointImpedance: {name} must be finite and >= 0, got {v}')
        if not math.isfinite(self.center_rad):
            raise ValueError(f'JointImpedance: center_rad must be finite, got {self.center_rad}')
        if not (math.isfinite(self.frequency_hz) and self.frequency_hz > 0):
            raise ValueError(f'JointImpedance: frequency_hz must be > 0, got {self.frequency_hz}')

    def target_rad(self, t_s: float) -> float:
        return self.center_rad + self.amplitude_rad * math.sin(2.0 * math.pi * self.frequency_hz
                                                               * t_s)

    def torque_nm(self, t_s: float, q_rad: float, qd_rad_s: float) -> float:
        """The setpoint at time t_s (s) for the joint at q_rad (rad), qd_rad_s (rad/s)."""
        return (self.stiffness_nm_rad * (self.target_rad(t_s) - q_rad)
                - self.damping_nm_s_rad * qd_rad_s)

    @property
    def amplitude_nm(self) -> float:
        """The torque amplitude that holds the target with the arm still: K * amplitude."""
        return self.stiffness_nm_rad * self.amplitude_rad
