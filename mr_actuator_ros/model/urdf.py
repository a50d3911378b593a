"""URDF descriptions of the simulated hardware, generated from its parameters (config/plant.yaml).

The arm (paper section V): a planar two-link arm with joint angles 0 along x. With
``gravity_m_s2`` 0 (the shipped horizontal plane) it turns about z in the x-y plane; otherwise
the plane is vertical, x-z with z up, and the joints turn about -y, so that a positive angle
lifts the link against gravity as in model/arm_dynamics.py. The joints are named as on
/joint_states: ``joint1``, ``joint2`` and ``motor``, the clutches' input shaft, which turns at
``motor_speed_rad_s``. Each link carries its mass, its centre of mass on the link's x axis
(``com_m``) and its inertia about that centre (``inertia_kg_m2``, about the joint axis; a planar
arm needs no other component). Joint limits are the mechanical stops (``joint_limits_rad``).
Efforts are the clutch's rated torque, 75 N*m.

The inertia of each actuator, reflected to its joint (``actuator_inertia_kg_m2``), is not in the
URDF. A rotor on the ground that drives a joint through a transmission has no URDF field
(MuJoCo calls it armature). The arm's mass matrix M(q) (model/arm_dynamics.py) is the links'
inertias plus that diagonal. The file states the values in a comment, and the tests check M(q)
against them.

The bench: one clutch output, on a load cell (``joint1``, blocked), and its ``motor``.
"""
from __future__ import annotations

from .params import ArmParams, BenchParams

RATED_TORQUE_NM = 75.0          # the clutch's rated torque (config/plant.yaml clutches)
LINK_WIDTH_M = 0.04             # the links' visual and collision boxes, m (drawing only)
MOTOR_SPEED_LIMIT_RAD_S = 100.0


def _f(x: float) -> str:
    return format(float(x), '.9g')


def _inertial(mass_kg: float, com_x_m: float, izz_kg_m2: float) -> str:
    # only the component about the joint axis (z, or y in a vertical plane) is the dynamics';
    # the link is a slender box along x, so iyy = izz and a small ixx (a physical tensor)
    ixx = mass_kg * LINK_WIDTH_M ** 2 / 6.0
    iyy = izz_kg_m2
    return (f'    <inertial>\n      <origin xyz="{_f(com_x_m)} 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{_f(mass_kg)}"/>\n'
            f'      <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(iyy)}" iyz="0" '
            f'izz="{_f(izz_kg_m2)}"/>\n    </inertial>\n')


def _box(length_m: float, colour: str, centred: bool = False) -> str:
    """A box along x from the link's origin (``centred``: about it)."""
    geom = f'<box size="{_f(length_m)} {_f(LINK_WIDTH_M)} {_f(LINK_WIDTH_M)}"/>'
    origin = f'<origin xyz="{_f(0.0 if centred else length_m / 2)} 0 0" rpy="0 0 0"/>'
    return (f'    <visual>\n      {origin}\n      <geometry>{geom}</geometry>\n'
            f'      <material name="{colour}"/>\n    </visual>\n'
            f'    <collision>\n      {origin}\n      <geometry>{geom}</geometry>\n'
            f'    </collision>\n')


def _joint(name: str, kind: str, parent: str, child: str, x_m: float, z_m: float = 0.0,
           limits: tuple | None = None, effort_nm: float = RATED_TORQUE_NM,
           velocity_rad_s: float = MOTOR_SPEED_LIMIT_RAD_S, damping: float = 0.0,
           axis: str = '0 0 1') -> str:
    lim = f' lower="{_f(limits[0])}" upper="{_f(limits[1])}"' if limits else ''
    return (f'  <joint name="{name}" type="{kind}">\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <origin xyz="{_f(x_m)} 0 {_f(z_m)}" rpy="0 0 0"/>\n'
            f'    <axis xyz="{axis}"/>\n'
            f'    <limit effort="{_f(effort_nm)}" velocity="{_f(velocity_rad_s)}"{lim}/>\n'
            f'    <dynamics damping="{_f(damping)}" friction="0"/>\n  </joint>\n')


_MATERIALS = ('  <material name="grey"><color rgba="0.6 0.6 0.6 1"/></material>\n'
              '  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>\n'
              '  <material name="orange"><color rgba="0.9 0.5 0.1 1"/></material>\n')


def arm_urdf(arm: ArmParams, name: str = 'mr_arm') -> str:
    """The 2-DOF arm as URDF text (see the module docstring)."""
    l1, l2 = arm.length_m
    c1, c2 = arm.com_m
    m1, m2 = arm.mass_kg
    i1, i2 = arm.inertia_kg_m2
    a1, a2 = arm.actuator_inertia_kg_m2
    b1, b2 = arm.joint_damping_nm_s
    lim1, lim2 = arm.joint_limits_rad
    axis = '0 0 1' if arm.gravity_m_s2 == 0 else '0 -1 0'      # horizontal or vertical plane
    return (
        '<?xml version="1.0"?>\n'
        '<!-- generated from config/plant.yaml (arm) by mr_arm urdf: do not edit -->\n'
        f'<!-- actuator inertia reflected to each joint (not a URDF field), kg*m^2: '
        f'joint1 {_f(a1)}, joint2 {_f(a2)} -->\n'
        f'<robot name="{name}">\n' + _MATERIALS +
        '  <link name="base_link">\n' + _box(0.1, 'grey', centred=True) + '  </link>\n'
        '  <link name="motor_shaft"/>\n'
        + _joint('motor', 'continuous', 'base_link', 'motor_shaft', 0.0, -0.05,
                 effort_nm=RATED_TORQUE_NM * 3)
        + '  <link name="link1">\n' + _inertial(m1, c1, i1) + _box(l1, 'blue') + '  </link>\n'
        + _joint('joint1', 'revolute', 'base_link', 'link1', 0.0, 0.0, lim1, damping=b1,
                 axis=axis)
        + '  <link name="link2">\n' + _inertial(m2, c2, i2) + _box(l2, 'orange')
        + '  </link>\n'
        + _joint('joint2', 'revolute', 'link1', 'link2', l1, 0.0, lim2, damping=b2, axis=axis)
        + '  <link name="tool0"/>\n'
        + f'  <joint name="tool0_fixed" type="fixed">\n    <parent link="link2"/>\n'
        f'    <child link="tool0"/>\n    <origin xyz="{_f(l2)} 0 0" rpy="0 0 0"/>\n'
        '  </joint>\n</robot>\n')


def bench_urdf(bench: BenchParams, name: str = 'mr_bench') -> str:
    """The 1-DOF bench as URDF text: the clutch output (its inertia about the axis as izz) on
    ``joint1``, held at 0 by the load cell, and the ``motor`` input shaft."""
    lever = 0.15                        # the drawn lever only (plant.yaml load_cell_lever_m)
    return (
        '<?xml version="1.0"?>\n'
        '<!-- generated from config/plant.yaml (bench) by mr_arm urdf: do not edit -->\n'
        f'<robot name="{name}">\n' + _MATERIALS +
        '  <link name="base_link">\n' + _box(0.1, 'grey', centred=True) + '  </link>\n'
        '  <link name="motor_shaft"/>\n'
        + _joint('motor', 'continuous', 'base_link', 'motor_shaft', 0.0, -0.05)
        + '  <link name="output">\n'
        # its mass is no model parameter (the output is held; only its inertia counts): 1 g
        + _inertial(1e-3, 0.0, bench.output_inertia_kg_m2) + _box(lever, 'blue')
        + '  </link>\n'
        + _joint('joint1', 'revolute', 'base_link', 'output', 0.0, 0.0, (0.0, 0.0))
        + '</robot>\n')
