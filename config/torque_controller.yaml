# torque_controller's parameters: one declaration each (type, default, unit, range, read-only,
# description; the format is in mr_actuator_ros/parameters.py). read_only defaults to true:
# start-up only. The controllers' structure and priors are in controller.yaml; geometry and the
# datasheet fluid curve (all the controller knows of the clutch) in plant.yaml; tuned PID gains in
# pid_gains.yaml. config/arm_params.yaml is the params file generated from this.
torque_controller:
  mode:
    type: string
    default: adaptive
    choices: [adaptive, pid]
    read_only: false
    description: adaptive (paper sec. IV, no torque sensor) or pid (load-cell feedback); switching restarts the loops from their priors
  control_rate_hz:
    type: double
    default: 1000.0
    unit: Hz
    range: [1.0, 10000.0]
    description: control sample rate; the paper's 2-DOF experiment ran its loops at 1 kHz
  max_catch_up_steps:
    type: integer
    default: 1
    range: [1, 100]
    description: realtime, control samples a late timer callback may take; 1 = one sample on the newest data, more = the missed ones first (measured worse, docs/measurements.md)
  field_timeout_s:
    type: double
    default: 0.1
    unit: s
    gt: 0.0
    range: [null, 10.0]
    read_only: false
    description: realtime, a field sample older than this is stale; every clutch of its joint then commands 0 A, ERROR on /diagnostics
  setpoint_timeout_s:
    type: double
    default: 0.0
    unit: s
    range: [0.0, 3600.0]
    read_only: false
    description: no setpoint for this long sends the joint setpoint back to 0 N*m; 0 = hold the last
  state_publish_divider:
    type: integer
    default: 10
    range: [1, 1000]
    read_only: false
    description: publish controller_state every N control samples (10 = 100 Hz at 1 kHz)
  plant_config:
    type: string
    default: ''
    description: plant.yaml path ('' = shipped); clutch geometry p1, p2 and the datasheet fluid curve
  controller_config:
    type: string
    default: ''
    description: controller.yaml path ('' = shipped)
  pid_gains_file:
    type: string
    default: ''
    description: pid_gains.yaml path ('' = shipped; written by `mr_arm tune-pid`)
  calibration_file:
    type: string
    default: ''
    read_only: false
    description: calibration YAML of `mr_arm calibrate --plant arm` or of the ~/calibrate action ('' = none, the datasheet curve and raw Hall readings); set at run time, the loops restart on it from their priors (the action sets it to the file it wrote)
  calibrate_at_start:
    type: bool
    default: false
    description: calibrate at the first control sample (the ~/calibrate action's procedure at its defaults, 73.5 s), then run the loops on the result; refused (loops uncalibrated, ERROR) for the action's reasons
  calibration_output:
    type: string
    default: ''
    description: the file calibrate_at_start writes ('' = $ROS_HOME/mr_actuator_ros/calibration_<UTC time>.yaml; never overwritten)
  await_setpoint_streams:
    type: integer
    default: 0
    range: [0, 2]
    description: lockstep, the loops wait for the stamped setpoint streams of this many joints (joint1, then joint2) from their first sample on, step 0 or, with calibrate_at_start, the first after the calibration (torque_reference start_after_calibration begins there); an impedance reference, which answers each sample, needs it
  outputs:
    type: string
    default: arm_sim
    choices: [arm_sim, blocked, free]
    read_only: false
    description: whether the joint outputs are blocked on their load cells, which the ~/calibrate action requires; arm_sim = as arm_sim reports its mode on /diagnostics, blocked or free = as the lab sets it (hardware)
  pid_scenario:
    type: string
    default: 2dof_sine_1hz
    description: the scenario whose tuned PID gains (pid_gains.yaml) the PID gains default to; a key with ':' (ros:...) is taken as it is
  deployment:
    type: string
    default: null
    choices: [paper, ros]
    description: the loop the gains' defaults are made for (control/deployment.py); paper (the paper's platform, lockstep and offline), ros (ROS on wall clocks, robust to their jitter); default paper with use_sim_time, else ros
  sim_watchdog_timeout_s:
    type: double
    default: 2.0
    unit: s
    gt: 0.0
    range: [null, 3600.0]
    description: use_sim_time, wall-clock time without samples from the simulation before ERROR and 0 A on every clutch
  supervisor:
    type: bool
    default: true
    read_only: false
    description: trip every loop to 0 A (ERROR, re-armed by ~/rearm or ~/reset_adaptation) on a load cell or estimate beyond the joint's capacity or a sustained oscillation (control/supervisor.py)
  a_per_s:
    type: double
    default: null
    unit: 1/s
    gt: 0.0
    range: [null, 1.0e5]
    read_only: false
    description: eq. 12 error gain a; default the deployment's (controller.yaml arm.adaptive for paper, arm.realtime_gains for ros)
  nu:
    type: double
    default: null
    range: [0.0, 1.0e3]
    read_only: false
    description: eq. 15 adaptation gain nu (units in controller.yaml); default the deployment's, as a_per_s
  kappa:
    type: double
    default: null
    range: [0.0, 1.0e7]
    read_only: false
    description: eq. 16 adaptation gain kappa (units in controller.yaml); default the deployment's, as a_per_s
  kp_a_per_nm:
    type: double
    default: null
    unit: A/(N*m)
    range: [0.0, 100.0]
    read_only: false
    description: PID proportional gain; default pid_gains.yaml's <pid_scenario> (paper) or ros:<pid_scenario> (deployment ros)
  ki_a_per_nm_s:
    type: double
    default: null
    unit: A/(N*m*s)
    range: [0.0, 1.0e5]
    read_only: false
    description: PID integral gain; default as kp_a_per_nm
  kd_a_s_per_nm:
    type: double
    default: null
    unit: A*s/(N*m)
    range: [0.0, 1.0]
    read_only: false
    description: PID derivative gain; default as kp_a_per_nm
  thread_priority:
    type: integer
    default: 0
    range: [0, 99]
    description: SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default; SCHED_FIFO measured worse on this 2-core VM, docs/measurements.md); on a real-time kernel 50, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
