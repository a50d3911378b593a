"""arm_composed: the simulated arm's arm_sim and torque_controller as two nodes of one process, on
one executor (experiments/composition.py).

Each node keeps its name, namespace, parameters, topics, services, action and /diagnostics (with
``composition: composed``), as when it runs alone; the loop's topics stay on DDS, so any tool
(and bag_recorder, in its own process) sees them. arm_sim hands each step's samples to the
controller, and the controller its command back, by a call (nodes.common.StepLink, as a
simulator calls its controller in its step): neither subscribes to the other's topic, so a third
publisher on mr_arm/sensors or the combined mr_arm/current_command is not heard (the per-clutch
Float64 commands are). In realtime each node keeps its own timer. docs/interfaces.md has the
figures.

Parameters: a params file's node sections, as for separate nodes; a bare ``-p name:=value``
reaches both nodes, so a name both declare (``mode``, ``plant_config``, ``max_catch_up_steps``)
is given per node as ``arm_sim.mode:=free`` / ``torque_controller.mode:=pid``. The controller's
clock follows arm_sim's ``timing``: simulated time (``use_sim_time``) in lockstep, the wall
clock in realtime. One ``thread_priority`` for the process (the higher of the two). Remaps with
a node prefix (``-r arm_sim:__node:=sim``) reach one node, ``-r __ns:=/arm2`` both.

    ros2 run mr_actuator_ros arm_composed --ros-args --params-file config/arm_params.yaml
    ros2 run mr_actuator_ros arm_composed --ros-args -p arm_sim.timing:=lockstep \\
        -p torque_controller.mode:=pid
"""
from __future__ import annotations

from rclpy.parameter import Parameter

from mr_actuator_ros.experiments.composition import ROLES
from mr_actuator_ros.nodes.arm_sim import ArmSim
from mr_actuator_ros.nodes.common import StepLink, run_nodes
from mr_actuator_ros.nodes.torque_controller import TorqueController
from mr_actuator_ros.parameters import declarations

# the parameters both nodes declare: in one process each needs its node's prefix
SHARED = sorted(set(declarations('arm_sim')) & set(declarations('torque_controller')))


def _simulator() -> ArmSim:
    """arm_sim on the wall clock: in lockstep it is /clock's source, which it must not follow."""
    node = ArmSim(link=StepLink(), parameter_overrides=[Parameter('use_sim_time', value=False)])
    node.composition = 'composed'
    return node


def _controller(sim: ArmSim) -> TorqueController:
    """The controller on arm_sim's clock: simulated time in lockstep, else the wall clock."""
    node = TorqueController(link=sim.link,
                            parameter_overrides=[Parameter('use_sim_time', value=sim.lockstep)])
    node.composition = 'composed'
    return node


def _hint(message: str) -> str:
    shared = [n for n in SHARED if f' {n}' in message or f'{n}:' in message]
    if not shared:
        return ''
    n = shared[0]
    return (f' (arm_composed hosts {" and ".join(ROLES)}, which both declare {n}: give it per '
            f'node, as {ROLES[0]}.{n}:=... or {ROLES[1]}.{n}:=..., or in a params file\'s node '
            'sections)')


def main(args=None) -> int:
    return run_nodes([_simulator, _controller], args, hint=_hint)


if __name__ == '__main__':
    raise SystemExit(main())
