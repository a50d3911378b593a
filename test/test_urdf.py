"""The URDF of the arm and the bench (urdf/, model/urdf.py): the shipped files are plant.yaml's,
parsed by ROS's own URDF parser (urdf_parser_py). The joints are named as on /joint_states.
Forward kinematics from the URDF's joint origins match the plant's link geometry, and the mass
matrix from its links plus the stated actuator inertias is the plant's M(q): in the shipped
horizontal plane and, with gravity, in the vertical plane (z up) the URDF then describes."""
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from urdf_parser_py.urdf import URDF

from mr_actuator_ros import interface
from mr_actuator_ros.model.urdf import arm_urdf
from mr_actuator_ros.model import load_plant_params
from mr_actuator_ros.model.arm_dynamics import arm_accel, mass_matrix, pack_mech
from mr_actuator_ros.tools import urdf as urdf_tool

ROOT = Path(__file__).resolve().parents[1]


def _robot(name: str) -> URDF:
    return URDF.from_xml_string((ROOT / 'urdf' / name).read_bytes())


def _rot(axis, q: float) -> np.ndarray:
    """4x4 rotation by q about the unit ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + math.sin(q) * kx + (1 - math.cos(q)) * kx @ kx
    return t


def _arms():
    """(plant arm, its URDF parsed, world axes of the arm's plane (x, y)): the shipped file, and
    the same arm with gravity (a vertical plane)."""
    arm = load_plant_params().arm
    vertical = dataclasses.replace(arm, gravity_m_s2=9.81)
    return [(arm, _robot('mr_arm.urdf'), (0, 1)),
            (vertical, URDF.from_xml_string(arm_urdf(vertical).encode()), (0, 2))]


ARMS = _arms()
PLANES = ['horizontal', 'vertical']


def _origin(joint_or_inertial) -> np.ndarray:
    o = joint_or_inertial.origin
    assert o.rpy == [0.0, 0.0, 0.0]              # the arm is planar: no rotated frames
    t = np.eye(4)
    t[:3, 3] = o.xyz
    return t


def _pose(robot: URDF, link: str, q: dict) -> np.ndarray:
    """The link frame in base_link, from the URDF's joint chain at the angles ``q``."""
    chain = robot.get_chain('base_link', link, links=False)
    t = np.eye(4)
    for name in chain:
        j = robot.joint_map[name]
        t = t @ _origin(j)
        if j.type in ('revolute', 'continuous'):
            t = t @ _rot(j.axis, q.get(name, 0.0))
    return t


def test_the_shipped_files_are_plant_yaml_s():
    assert urdf_tool.main(['--check']) == 0
    arm = load_plant_params().arm
    text = (ROOT / 'urdf' / 'mr_arm.urdf').read_text()
    stated = re.search(r'joint1 ([0-9.e-]+), joint2 ([0-9.e-]+)', text)
    assert tuple(float(x) for x in stated.groups()) == tuple(arm.actuator_inertia_kg_m2)


def test_the_joints_are_the_joint_states_names_with_the_plant_s_limits():
    arm = load_plant_params().arm
    robot = _robot('mr_arm.urdf')
    moving = {j.name: j for j in robot.joints if j.type != 'fixed'}
    assert set(moving) == set(interface.JOINT_STATE_NAMES), moving
    for name, (lo, hi), b in zip(('joint1', 'joint2'), arm.joint_limits_rad,
                                 arm.joint_damping_nm_s):
        j = moving[name]
        assert j.type == 'revolute' and (j.limit.lower, j.limit.upper) == (lo, hi), name
        assert j.dynamics.damping == b, name
    assert moving['motor'].type == 'continuous'
    bench = _robot('mr_bench.urdf')
    assert {j.name for j in bench.joints} == {'joint1', 'motor'}
    out = bench.link_map['output'].inertial.inertia
    assert out.izz == load_plant_params().bench.output_inertia_kg_m2


@pytest.mark.parametrize('plane', range(2), ids=PLANES)
@pytest.mark.parametrize('q', [(0.0, 0.0), (0.4, -1.1), (-1.2, 1.7), (1.5, 2.0)])
def test_forward_kinematics_match_the_plant_s_links(q, plane):
    arm, robot, (ax, ay) = ARMS[plane]
    l1, l2 = arm.length_m
    c1, c2 = arm.com_m
    angles = {'joint1': q[0], 'joint2': q[1]}

    def at(link, offset=None):
        t = _pose(robot, link, angles)
        if offset is not None:
            t = t @ _origin(offset)
        return t[[ax, ay], 3]
    elbow = np.array([l1 * math.cos(q[0]), l1 * math.sin(q[0])])
    tip = elbow + l2 * np.array([math.cos(q[0] + q[1]), math.sin(q[0] + q[1])])
    assert np.allclose(at('link2'), elbow, atol=1e-12)
    assert np.allclose(at('tool0'), tip, atol=1e-12)
    for link, com, qa in (('link1', c1, q[0]), ('link2', c2, q[0] + q[1])):
        base = np.zeros(2) if link == 'link1' else elbow
        assert np.allclose(at(link, robot.link_map[link].inertial),
                           base + com * np.array([math.cos(qa), math.sin(qa)]), atol=1e-12)
    if arm.gravity_m_s2:                 # a positive angle lifts link 1 against gravity (z up)
        assert (at('link2')[1] > 0) == (q[0] > 0)


@pytest.mark.parametrize('plane', range(2), ids=PLANES)
@pytest.mark.parametrize('q2', [-2.0, -0.7, 0.0, 0.5, 1.9])
def test_the_mass_matrix_from_the_urdf_is_the_plant_s(q2, plane):
    """M(q) of a planar chain from the URDF's masses, centres and inertia about the joint axis
    (the kinetic energy of each link: m |v_com|^2 + I w^2), plus the stated actuator inertias
    on the diagonal."""
    arm, robot, _ = ARMS[plane]
    l1 = robot.joint_map['joint2'].origin.xyz[0]
    axis = np.abs(robot.joint_map['joint1'].axis)
    m = np.zeros((2, 2))
    for k, link in enumerate(('link1', 'link2')):
        ine = robot.link_map[link].inertial
        c = ine.origin.xyz[0]
        i_axis = float(axis @ np.array([ine.inertia.ixx, ine.inertia.iyy, ine.inertia.izz]))
        # Jacobian of the centre (in link 1's frame at q1 = 0) and of the link's angle
        if k == 0:
            jv = np.array([[0.0, 0.0], [c, 0.0]])
            jw = np.array([1.0, 0.0])
        else:
            jv = np.array([[-c * math.sin(q2), -c * math.sin(q2)],
                           [l1 + c * math.cos(q2), c * math.cos(q2)]])
            jw = np.array([1.0, 1.0])
        m += ine.mass * jv.T @ jv + i_axis * np.outer(jw, jw)
    m += np.diag(arm.actuator_inertia_kg_m2)
    m11, m12, m22, _ = mass_matrix(q2, pack_mech(arm))
    assert np.allclose(m, [[m11, m12], [m12, m22]], rtol=1e-12, atol=0), (m, m11, m12, m22)


@pytest.mark.parametrize('q', [(0.3, -0.4), (-1.0, 1.2), (1.2, 0.9)])
def test_gravity_in_the_vertical_urdf_is_the_plant_s(q):
    """The gravity torques from the vertical URDF's potential energy (sum of m g z of each
    centre, z up; central differences) equal the plant's G(q) (M qdd = -G at rest, no torque,
    inside the stops)."""
    arm, robot, _ = ARMS[1]
    g = arm.gravity_m_s2

    def potential(qq):
        angles = {'joint1': qq[0], 'joint2': qq[1]}
        return sum(robot.link_map[k].inertial.mass * g
                   * (_pose(robot, k, angles) @ _origin(robot.link_map[k].inertial))[2, 3]
                   for k in ('link1', 'link2'))
    h = 1e-6
    grad = [(potential(np.add(q, d)) - potential(np.subtract(q, d))) / (2 * h)
            for d in ((h, 0.0), (0.0, h))]
    mech = pack_mech(arm)
    a1, a2 = arm_accel(q[0], q[1], 0.0, 0.0, 0.0, 0.0, mech)
    m11, m12, m22, _ = mass_matrix(q[1], mech)
    plant_g = -np.array([[m11, m12], [m12, m22]]) @ np.array([a1, a2])
    assert np.allclose(grad, plant_g, rtol=1e-6, atol=1e-8), (grad, plant_g)
