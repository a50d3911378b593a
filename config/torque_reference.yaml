# torque_reference: publishes a reference joint torque trajectory on /mr_arm/<joint>/torque_setpoint,
# as a user's own setpoint node would (ROS 2 params-file format).
torque_reference:
  ros__parameters:
    joint: joint1            # joint1 | joint2: the setpoint topic /mr_arm/<joint>/torque_setpoint
    scenario: ''             # a scenario name of scenarios.yaml (its reference); '' = the fields below
    type: sinusoid           # sinusoid | multisine | steps | ramp | constant
    amplitude_nm: 3.0        # N*m: sinusoid amplitude / multisine sum of amplitudes (chosen here)
    offset_nm: 0.0           # N*m
    frequency_hz: 1.0        # Hz (sinusoid): the paper's Figs. 7-8 use 1 Hz and 5 Hz
    phase_rad: 0.0           # rad (sinusoid)
    f_min_hz: 0.75           # Hz (multisine): the paper's 1-DOF multi-sine spans 0.75-5 Hz
    f_max_hz: 5.0            # Hz (multisine)
    n_freq: 10               # - (multisine): 10 frequencies in the paper
    times_s: [1.0]           # s (steps): step times
    levels_nm: [0.0, 2.0]    # N*m (steps): len(times_s) + 1 levels
    t0_s: 0.0                # s (ramp)
    t1_s: 1.0                # s (ramp)
    v0_nm: 0.0               # N*m (ramp)
    v1_nm: 1.0               # N*m (ramp)
    value_nm: 0.0            # N*m (constant)
    rate_hz: 1000.0          # publish rate, Hz (the controller's 1 kHz: followed sample by sample)
    duration_s: 0.0          # s of trajectory, then the end value is held; 0 = run until stopped
    lead_steps: 20           # use_sim_time: stamped setpoints go out up to this many steps ahead of /clock, in batches of half of it (-), so the controller never waits for them
    wait_for_subscribers: 1  # start the trajectory's clock (t = 0) once the setpoint has this many subscribers (0 = at once)
    thread_priority: 0      # SCHED_FIFO priority of all the node's threads, 1..99 (0 = time-shared, the default here: on this 2-core VM SCHED_FIFO measured worse, README); on a real-time kernel use 40, as ros2_control's thread_priority; refused without CAP_SYS_NICE -> time-shared + warning
