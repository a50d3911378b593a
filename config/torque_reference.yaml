# torque_reference's parameters: a reference joint torque trajectory on
# /mr_arm/<joint>/torque_setpoint, as a user's own setpoint node would publish it. One declaration
# each (the format is in mr_actuator_ros/parameters.py); read_only defaults to true: start-up
# only. The trajectory's parameters are settable at run time: the trajectory is rebuilt, on the
# same time axis (t = 0 stays). config/arm_params.yaml is the params file generated from this.
torque_reference:
  joint:
    type: string
    default: joint1
    choices: [joint1, joint2]
    description: the setpoint topic /mr_arm/<joint>/torque_setpoint
  scenario:
    type: string
    default: ''
    read_only: false
    description: a scenario name of scenarios.yaml (its reference for joint); '' = the fields below
  type:
    type: string
    default: sinusoid
    choices: [sinusoid, multisine, steps, ramp, constant]
    read_only: false
    description: the trajectory's kind
  amplitude_nm:
    type: double
    default: 3.0
    unit: N*m
    range: [0.0, 100.0]
    read_only: false
    description: sinusoid amplitude, multisine sum of amplitudes (chosen here)
  offset_nm:
    type: double
    default: 0.0
    unit: N*m
    range: [-100.0, 100.0]
    read_only: false
    description: offset of sinusoid and multisine
  frequency_hz:
    type: double
    default: 1.0
    unit: Hz
    gt: 0.0
    range: [null, 500.0]
    read_only: false
    description: sinusoid frequency; the paper's Figs. 7-8 use 1 Hz and 5 Hz
  phase_rad:
    type: double
    default: 0.0
    unit: rad
    read_only: false
    description: sinusoid phase at t = 0
  f_min_hz:
    type: double
    default: 0.75
    unit: Hz
    gt: 0.0
    read_only: false
    description: multisine lowest frequency; the paper's 1-DOF multi-sine spans 0.75-5 Hz
  f_max_hz:
    type: double
    default: 5.0
    unit: Hz
    gt: 0.0
    read_only: false
    description: multisine highest frequency
  n_freq:
    type: integer
    default: 10
    range: [1, 1000]
    read_only: false
    description: multisine number of frequencies (10 in the paper)
  times_s:
    type: double_array
    default: [1.0]
    unit: s
    read_only: false
    description: steps, the step times
  levels_nm:
    type: double_array
    default: [0.0, 2.0]
    unit: N*m
    read_only: false
    description: steps, len(times_s) + 1 levels
  t0_s:
    type: double
    default: 0.0
    unit: s
    read_only: false
    description: ramp start time (t = 0 at the stream start)
  t1_s:
    type: double
    default: 1.0
    unit: s
    read_only: false
    description: ramp end time (t = 0 at the stream start)
  v0_nm:
    type: double
    default: 0.0
    unit: N*m
    read_only: false
    description: ramp value before t0_s
  v1_nm:
    type: double
    default: 1.0
    unit: N*m
    read_only: false
    description: ramp value after t1_s
  value_nm:
    type: double
    default: 0.0
    unit: N*m
    read_only: false
    description: the constant trajectory's value
  rate_hz:
    type: double
    default: 1000.0
    unit: Hz
    range: [1.0, 10000.0]
    description: publish rate (the controller's 1 kHz, followed sample by sample)
  duration_s:
    type: double
    default: 0.0
    unit: s
    range: [0.0, 1.0e6]
    read_only: false
    description: seconds of trajectory, then its end value is held; 0 = run until stopped
  start_after_calibration:
    type: bool
    default: false
    description: the trajectory's t = 0 after the torque_controller's calibrate_at_start (its duration at the procedure's defaults, 73.501 s); lockstep, the stream begins at that step; realtime, that long after the stream would have started
  lead_steps:
    type: integer
    default: 40
    range: [2, 100000]
    description: use_sim_time, stamped setpoints go out up to this many steps ahead of /clock, in batches of half of it, so the controller never waits for them (more than twice arm_sim's clock_divider)
  wait_for_subscribers:
    type: integer
    default: 1
    range: [0, 100]
    description: start the trajectory's clock (t = 0) once the setpoint topic has this many subscribers (0 = at once)
  thread_priority:
    type: integer
    default: 0
    range: [0, 99]
    description: SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default); on a real-time kernel 40, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
