# arm_sim's parameters: the simulated hardware of the paper's 2-DOF antagonistic MR-clutch arm.
# One declaration each (type, default, unit, range, read-only, description; the format is in
# mr_actuator_ros/parameters.py); read_only defaults to true: start-up only. The physics
# (clutches, fluid, hysteresis, sensors) lives in plant.yaml, with units and sources.
# config/arm_params.yaml is the params file generated from this.
arm_sim:
  plant_config:
    type: string
    default: ''
    description: path of the plant parameter YAML; '' = the shipped config/plant.yaml
  mode:
    type: string
    default: blocked
    choices: [blocked, free]
    description: blocked, the outputs held against load cells (paper sec. V); free, the arm moves
  motor_speed_rad_s:
    type: double
    default: null
    unit: rad/s
    range: [-1000.0, 1000.0]
    read_only: false
    description: clutch input (motor) speed; default plant.yaml's arm.motor_speed_rad_s
  seed:
    type: integer
    default: 0
    range: [0, null]
    description: seed of the sensor noise; the plant is deterministic for a seed
  timing:
    type: string
    default: realtime
    choices: [realtime, lockstep]
    description: realtime steps on the wall clock, as hardware; lockstep owns /clock (simulated time) and waits for every clutch's command of each step (docs/usage.md "Simulated time")
  real_time_factor:
    type: double
    default: 0.0
    range: [0.0, 100.0]
    description: lockstep, 0 = as fast as the loop goes; 1 = no faster than the wall clock
  lockstep_timeout_s:
    type: double
    default: 2.0
    unit: s
    gt: 0.0
    range: [null, 3600.0]
    description: lockstep, wall-clock time without a joint's commands of a step before that joint's clutches go to 0 A (ERROR) and the simulation steps on
  wait_for_subscribers:
    type: integer
    default: 1
    range: [0, 100]
    description: lockstep, step 0 goes out once mr_arm/sensors has this many subscribers (the controller; 2 with a recorder; a reference that reads the samples adds itself)
  wait_for_recorders:
    type: integer
    default: 0
    range: [0, 100]
    description: lockstep, step 0 also waits until /joint_states and the ground truth have this many subscribers (a bag_recorder, which picks them up by discovery a little after mr_arm/sensors, would miss their head)
  wait_for_clock_subscribers:
    type: integer
    default: 0
    range: [0, 100]
    description: lockstep, ... and /clock this many (every node on simulated time, controller, recorder, each torque_reference)
  wait_for_setpoint_streams:
    type: integer
    default: 0
    range: [0, 2]
    description: lockstep, ... and the stamped setpoint streams of this many joints begun (a sample of each on mr_arm/torque_setpoint; a torque_reference starts once its subscribers, this node's among them, are matched); 0 = none awaited
  end_time_s:
    type: double
    default: 0.0
    unit: s
    range: [0.0, 1.0e6]
    description: lockstep, stop stepping at this simulated time; 0 = run on
  rate_hz:
    type: double
    default: 1000.0
    unit: Hz
    range: [1.0, 10000.0]
    description: step and publish rate (the paper's 2-DOF experiment, 1 kHz)
  command_timeout_s:
    type: double
    default: 0.1
    unit: s
    gt: 0.0
    range: [null, 10.0]
    read_only: false
    description: realtime, time without a current command on any clutch of a joint before every clutch of that joint goes to 0 A
  max_catch_up_steps:
    type: integer
    default: 5
    range: [1, 1000]
    description: realtime, steps the plant may take in one tick to stay on wall-clock time
  publish_ground_truth:
    type: bool
    default: true
    read_only: false
    description: publish /mr_arm/ground_truth/effort (simulation-only truth) every step
  publish_joint_states:
    type: bool
    default: true
    description: publish /joint_states (every joint_states_divider steps); false leaves it to a joint_state_broadcaster of a ros2_control system on robot_state_topic
  robot_state_topic:
    type: string
    default: ''
    description: also publish joint1 and joint2 (position rad, velocity rad/s, effort = load-cell N*m) every step on this topic, for a topic-based ros2_control system (topic_based_ros2_control joint_states_topic, e.g. mr_arm/robot_joint_states); '' = not published
  publish_robot_description:
    type: bool
    default: true
    description: publish the URDF of the arm simulated (model/urdf.py, from plant_config) on robot_description as robot_state_publisher does (std_msgs/String, reliable, transient local); false when a robot_state_publisher publishes it
  failed_hall_sensors:
    type: string_array
    default: []
    read_only: false
    description: fault injection, the clutches (joint1_pos, joint1_neg, joint2) whose Hall sensor reads NaN in mr_arm/sensors while listed, as a failed sensor would
  joint_states_divider:
    type: integer
    default: 10
    range: [1, 100000]
    read_only: false
    description: publish /joint_states every this many steps (10 = 100 Hz at 1 kHz; the controller reads mr_arm/sensors every step)
  clock_divider:
    type: integer
    default: 10
    range: [1, 1000]
    description: lockstep, publish /clock every this many steps (the loop steps on the samples' stamps; every reader of /clock pays for each one); torque_reference's lead_steps must exceed twice this
  thread_priority:
    type: integer
    default: 0
    range: [0, 99]
    description: SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default; SCHED_FIFO measured worse on this 2-core VM, docs/measurements.md); on a real-time kernel 60, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
