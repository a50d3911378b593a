"""The 2-DOF MR-clutch arm (paper section V) as a simulated plant, batched over n arms.

Joint 1: two antagonistic clutches (joint1_pos, joint1_neg) whose input shafts counter-rotate,
driven by one motor under velocity control (constant speed, an ideal stiff speed loop);
joint 2: one clutch (joint2) against a constant-force spring (constant torque). Joint torques:
``tau_1 = T_pos - T_neg``, ``tau_2 = T_j2 - T_spring`` (T_c of eq. 5 in each clutch's frame).

Modes: 'blocked' (outputs held at their initial angles against load cells, the paper's
isometric experiments: each clutch slips at the motor speed) and 'free' (planar two-link arm

    M(q) qdd + C(q, qd) qd + G(q) = tau - b qd + tau_limits

with joint stops as stiff spring-dampers; gravity in the plane, default 0 = horizontal plane).
In free mode the load cells stand for series joint-torque sensors and read tau. In blocked mode
the load cells are the stiff springs that hold the outputs (model/mount.py): the outputs ring on
them (M(q_held) d'' + C d' + K d = tau) and each load cell reads its spring torque K d, not tau.
"""
from __future__ import annotations

import numpy as np

from .arm_dynamics import kinetic_energy_j, pack_mech
from .clutch import CLUTCH_DIR, CLUTCH_JOINT, CLUTCHES
from .mount import arm_held_inertia
from .plant import PlantBase


class ArmPlant(PlantBase):
    """The simulated 2-DOF arm, n independent copies stepped together.

    ``ArmPlant(params.arm, n=1, seed=0, mode='blocked'|'free')``; ``step(current_cmd_a (n,3))``
    advances ``dt_s``; ``measure()``, ``truth()``; ``t`` in s. Lane groups (PlantBase):
    ``ArmPlant([arm_a, arm_b], n=24, seed=[sa, sb])`` is 48 arms, lanes 0-23 ``arm_a``'s with
    the seed ``sa``; the groups share the geometry, spring, start angles and sample rate.
    """

    def __init__(self, params, n: int = 1, seed=0, mode: str = 'blocked'):
        groups = self._groups(params, n, seed)
        self.params = groups[0][0]
        for p, _, _ in groups:
            if len(p.clutches) != len(CLUTCHES):
                raise ValueError(f'ArmParams must have {len(CLUTCHES)} clutches')
        mech = self._shared(groups, 'the arm geometry', pack_mech)
        spring = self._shared(groups, 'spring_torque_nm', lambda p: p.spring_torque_nm)
        q0 = self._shared(groups, 'initial_joint_pos_rad', lambda p: p.initial_joint_pos_rad)
        self._setup(groups, lambda p: p.clutches, CLUTCH_JOINT, CLUTCH_DIR, [0.0, spring], q0,
                    mech, mode, self._held)

    def _held(self, q):
        return arm_held_inertia(self._mech, q[1])

    def kinetic_energy_j(self) -> np.ndarray:
        """(n,) kinetic energy of the links, J."""
        return kinetic_energy_j(self.params, self._q, self._qd)
