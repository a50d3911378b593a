"""mr_actuator_ros: adaptive hysteresis-compensating torque control for MR-clutch robot arms.

Architecture (a pure core and a thin shell):

- ``model``       the simulated hardware (plant): amplifier, magnetic circuit with rate-dependent
                  Jiles-Atherton hysteresis, MR fluid, clutch torque, sensors, 2-DOF arm,
                  1-DOF bench.
- ``control``     the controllers (adaptive, paper section IV; PID baseline), joint-torque
                  allocation and reference trajectories.
- ``experiments`` the offline closed loop, scenarios, PID tuning, characterisation.
- ``bag``         rosbag2-compatible MCAP writing, reading and repair.
- ``analysis``    metrics and plots from runs and bags.
- ``nodes``       the rclpy shells (the only modules that import rclpy).

Units are SI throughout (REP-103).
"""
__version__ = '0.1.0'
