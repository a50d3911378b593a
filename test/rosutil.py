"""Test helpers for ROS tests: a fresh domain, an in-process probe node, installed executables.

Each test gets its own ROS domain (``ProcessSet`` picks one; the probe's rclpy context is
initialised with the same id), discovery limited to localhost, and every process it starts is ended
by its pid.
"""
from __future__ import annotations

import os
import time

import pytest

import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.node import Node  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from mr_actuator_ros.experiments.processes import (ProcessSet, executable,  # noqa: E402
                                                   pick_domain_id, ros_env)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TEST_PYTHONPATH = os.pathsep.join([ROOT, os.path.join(ROOT, 'test'),
                                   os.environ.get('PYTHONPATH', '')])


def isolated_env(_offset: int = 0) -> dict:
    """Environment for processes a test starts itself: a fresh random ROS domain, localhost
    discovery, unbuffered output, the source tree and the tests' own scripts (``python -m``)
    importable."""
    return ros_env(pick_domain_id(), {'PYTHONPATH': TEST_PYTHONPATH})


def installed() -> bool:
    try:
        executable('arm_sim')
        return True
    except Exception:  # noqa: BLE001
        return False


needs_install = pytest.mark.skipif(
    not installed() and not os.environ.get('CI'),
    reason='package not built: run `make test` (colcon install + AMENT_PREFIX_PATH)')


class RosProbe:
    """A node in the test process on the ProcessSet's domain, collecting messages per topic."""

    def __init__(self, procs: ProcessSet):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.ctx = rclpy.Context()
        self.ctx.init(domain_id=procs.domain_id)
        self.node = Node('test_probe', context=self.ctx)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.msgs: dict[str, list] = {}
        self.subs: dict = {}
        self.times: dict[str, list] = {}

    def collect(self, msg_type, topic: str, depth: int = 100, raw: bool = False,
                lossy: bool = False):
        """Keep the messages of ``topic`` (serialized bytes with ``raw``: cheaper at 1 kHz).

        ``lossy``: best effort, keeping the newest ``depth``. A Python probe behind a loaded host
        takes a 1 kHz stream slower than it comes; a reliable, deep queue then delivers samples
        ever later (seconds), and makes the publisher repair for it. Lossy, it keeps up with a
        bounded lag and misses samples instead, for checks that judge windows, not counts.
        """
        self.msgs[topic] = []
        self.times[topic] = []

        def cb(msg):
            self.msgs[topic].append(msg)
            self.times[topic].append(time.monotonic())
        qos = QoSProfile(depth=depth,
                         reliability=ReliabilityPolicy.BEST_EFFORT) if lossy else depth
        self.subs[topic] = self.node.create_subscription(msg_type, topic, cb, qos, raw=raw)
        return self.msgs[topic]

    def uncollect(self, topic: str):
        """Stop collecting ``topic`` (a probe taking several 1 kHz topics falls behind)."""
        self.node.destroy_subscription(self.subs.pop(topic))

    def publisher(self, msg_type, topic: str):
        return self.node.create_publisher(msg_type, topic, 10)

    def spin_for(self, seconds: float):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def spin_until(self, predicate, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.01)
        return bool(predicate())

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.ctx.shutdown()


def status_values(st) -> dict:
    """A DiagnosticStatus's key/value pairs as a dict (text values, as published)."""
    return {kv.key: kv.value for kv in st.values}


def latest_status(diags, name):
    """The newest DiagnosticStatus called ``name`` in a list of DiagnosticArray, or None."""
    for arr in reversed(diags):
        for st in arr.status:
            if st.name == name:
                return st
    return None


@pytest.fixture
def ros(tmp_path):
    """(ProcessSet, RosProbe) on a fresh domain; everything ended afterwards."""
    procs = ProcessSet(log_dir=tmp_path / 'logs')
    procs.env['PYTHONPATH'] = TEST_PYTHONPATH
    probe = RosProbe(procs)
    try:
        yield procs, probe
    finally:
        procs.close()
        probe.close()


def joint_sample(raw: bytes):
    """One mr_arm/sensors message (interface.SENSOR_NAMES) shaped as cdr.joint_state gives a
    /joint_states one: (stamp_s, ['joint1', 'joint2', 'motor'], positions, velocities, efforts =
    the load cells, NaN for the motor)."""
    from mr_actuator_ros import cdr
    stamp, names, pos, _, _ = cdr.joint_state(raw)
    v = dict(zip(names, pos))
    joints = ('joint1', 'joint2', 'motor')
    return (stamp, list(joints), [v[f'{j}_position'] for j in joints],
            [v[f'{j}_velocity'] for j in joints],
            [v['joint1_load_cell'], v['joint2_load_cell'], float('nan')])


def clutch_currents(raw: bytes) -> dict:
    """One mr_arm/current_command message: {clutch: A}."""
    from mr_actuator_ros import cdr
    _, names, _, _, eff = cdr.joint_state(raw)
    return dict(zip(names, eff))


def clutch_states(raw: bytes):
    """One mr_arm/controller_state message: (stamp_s, {clutch: {quantity: value}}); the joints'
    entries (``joints/<joint>/torque_desired``) under ``'joints'``."""
    from mr_actuator_ros import cdr
    stamp, names, pos, _, _ = cdr.joint_state(raw)
    out = {}
    for n, v in zip(names, pos):
        c, q = n.split('/', 1)
        out.setdefault(c, {})[q] = v
    return stamp, out


def recorder_received(diags, topic: str) -> int:
    """How many messages of ``topic`` bag_recorder has received, by its newest /diagnostics
    (published on the wall clock, so also after a lockstep run's end); -1 before any."""
    for arr in reversed(diags):
        for st in arr.status:
            if st.name.startswith('bag_recorder'):
                v = status_values(st).get(topic)
                return int(v.split()[0].split('=')[1]) if v else 0
    return -1


def aggregator_groups(status_name: str, analyzers: dict) -> list:
    """The analyzers of a diagnostic_aggregator params file (``analyzers.ros__parameters``)
    whose GenericAnalyzer rules match ``status_name``: its name among ``expected`` or ``name``,
    a ``startswith`` prefix, a ``contains`` part or a ``regex`` (full match), as
    generic_analyzer.cpp's match()."""
    import re
    out = []
    for key, a in analyzers.items():
        if not isinstance(a, dict) or a.get('type') != 'diagnostic_aggregator/GenericAnalyzer':
            continue
        if (status_name in a.get('expected', []) + a.get('name', [])
                or any(status_name.startswith(s) for s in a.get('startswith', []))
                or any(s in status_name for s in a.get('contains', []))
                or any(re.fullmatch(r, status_name) for r in a.get('regex', []))):
            out.append(key)
    return out
