"""The arm's topics: names, and the layout of the combined messages (one per direction per step).

All combined messages are ``sensor_msgs/JointState``. Names are relative (a namespace moves them).

- ``mr_arm/sensors`` (arm_sim -> controller, every step): a stamped named array, one entry per
  name of :data:`SENSOR_NAMES`, the value in ``position``: joint and motor positions (rad) and
  velocities (rad/s), the load cells (N*m) and each clutch's Hall reading of its gap flux
  density (T). Everything the controller reads from the hardware in one sample.
- ``mr_arm/current_command`` (controller -> arm_sim, every step): ``name`` = clutches,
  ``effort`` = coil current command, A (the clutch's actuation input, as topic_based_ros2_control
  carries an effort command); the stamp is the sample the command answers.
- ``mr_arm/torque_setpoint`` (torque_reference or a user -> controller): ``name`` = joints,
  ``effort`` = desired joint torque, N*m, at ``header.stamp`` (simulated time in lockstep).
- ``mr_arm/joint_command`` (a topic-based ros2_control system or a user -> controller): the
  same layout as the setpoint, held: applies from the controller's next sample until the next
  one (the stamp is not a step; topic_based_ros2_control's ``joint_commands_topic``).
- arm_sim's ``robot_state_topic`` (off by default; every step): ``name`` = joints, position rad,
  velocity rad/s, effort = load-cell torque N*m (its ``joint_states_topic``).
- ``mr_arm/controller_state`` (controller, every ``state_publish_divider`` samples): a named
  array, ``<clutch>/<quantity>`` for each clutch and :data:`STATE_QUANTITIES`, then
  ``joints/<joint>/torque_desired``, value in ``position``.

The per-clutch ``mr_arm/clutch/<c>/current_command`` and per-joint
``mr_arm/<joint>/torque_setpoint`` (std_msgs/Float64) stay as inputs for ``ros2 topic pub`` by
hand; nothing publishes on them.
"""
from __future__ import annotations

from .model import CLUTCHES

JOINTS = ('joint1', 'joint2')
SENSORS = 'mr_arm/sensors'
CURRENT_COMMAND = 'mr_arm/current_command'
TORQUE_SETPOINT = 'mr_arm/torque_setpoint'
JOINT_COMMAND = 'mr_arm/joint_command'
CONTROLLER_STATE = 'mr_arm/controller_state'
JOINT_STATES = 'joint_states'
JOINT_STATE_NAMES = ('joint1', 'joint2', 'motor')   # /joint_states, and the URDF's joints
GROUND_TRUTH = 'mr_arm/ground_truth/effort'

SENSOR_NAMES = (('joint1_position', 'joint2_position', 'motor_position',
                 'joint1_velocity', 'joint2_velocity', 'motor_velocity',
                 'joint1_load_cell', 'joint2_load_cell')
                + tuple(f'{c}_field' for c in CLUTCHES))
# indices into SENSOR_NAMES
VELOCITY = slice(3, 6)
LOAD_CELL = slice(6, 8)
FIELD = slice(8, 8 + len(CLUTCHES))

STATE_QUANTITIES = ('torque_desired', 'torque_estimate', 'error', 'current_command', 'v_hat')


def state_names(n_alpha: int) -> list[str]:
    """controller_state's names: per clutch the quantities, then alpha_0..alpha_{n_alpha-1};
    then per joint ``joints/<joint>/torque_desired`` (the joint torque the loops track, N*m;
    ``joints/`` keeps it apart from the clutch named joint2)."""
    q = list(STATE_QUANTITIES) + [f'alpha_{i}' for i in range(n_alpha)]
    joints = [f'joints/{j}/torque_desired' for j in JOINTS]
    return [f'{c}/{x}' for c in CLUTCHES for x in q] + joints


def clutch_command_topic(clutch: str) -> str:
    return f'mr_arm/clutch/{clutch}/current_command'


def joint_setpoint_topic(joint: str) -> str:
    return f'mr_arm/{joint}/torque_setpoint'
