# The four nodes' parameters in the ROS 2 params-file format
# (`--ros-args --params-file`, or a launch file's params file). Generated from the
# declarations in config/<node>.yaml by `mr_arm params --write`; a test checks it.
# /**/<node>: the node of that name in any namespace (a namespaced arm too).
/**/arm_sim:
  ros__parameters:
    plant_config: ''  # path of the plant parameter YAML; '' = the shipped config/plant.yaml
    mode: blocked  # one of: blocked, free; blocked, the outputs held against load cells (paper sec. V); free, the arm moves
    # motor_speed_rad_s: <resolved>  # >= -1000 and <= 1000 rad/s; settable at run time; clutch input (motor) speed; default plant.yaml's arm.motor_speed_rad_s
    seed: 0  # >= 0; seed of the sensor noise; the plant is deterministic for a seed
    timing: realtime  # one of: realtime, lockstep; realtime steps on the wall clock, as hardware; lockstep owns /clock (simulated time) and waits for every clutch's command of each step (docs/usage.md "Simulated time")
    real_time_factor: 0.0  # >= 0 and <= 100; lockstep, 0 = as fast as the loop goes; 1 = no faster than the wall clock
    lockstep_timeout_s: 2.0  # > 0 and <= 3600 s; lockstep, wall-clock time without a joint's commands of a step before that joint's clutches go to 0 A (ERROR) and the simulation steps on
    wait_for_subscribers: 1  # >= 0 and <= 100; lockstep, step 0 goes out once mr_arm/sensors has this many subscribers (the controller; 2 with a recorder; a reference that reads the samples adds itself)
    wait_for_recorders: 0  # >= 0 and <= 100; lockstep, step 0 also waits until /joint_states and the ground truth have this many subscribers (a bag_recorder, which picks them up by discovery a little after mr_arm/sensors, would miss their head)
    wait_for_clock_subscribers: 0  # >= 0 and <= 100; lockstep, ... and /clock this many (every node on simulated time, controller, recorder, each torque_reference)
    wait_for_setpoint_streams: 0  # >= 0 and <= 2; lockstep, ... and the stamped setpoint streams of this many joints begun (a sample of each on mr_arm/torque_setpoint; a torque_reference starts once its subscribers, this node's among them, are matched); 0 = none awaited
    end_time_s: 0.0  # >= 0 and <= 1e+06 s; lockstep, stop stepping at this simulated time; 0 = run on
    rate_hz: 1000.0  # >= 1 and <= 10000 Hz; step and publish rate (the paper's 2-DOF experiment, 1 kHz)
    command_timeout_s: 0.1  # > 0 and <= 10 s; settable at run time; realtime, time without a current command on any clutch of a joint before every clutch of that joint goes to 0 A
    max_catch_up_steps: 5  # >= 1 and <= 1000; realtime, steps the plant may take in one tick to stay on wall-clock time
    publish_ground_truth: true  # settable at run time; publish /mr_arm/ground_truth/effort (simulation-only truth) every step
    publish_joint_states: true  # publish /joint_states (every joint_states_divider steps); false leaves it to a joint_state_broadcaster of a ros2_control system on robot_state_topic
    robot_state_topic: ''  # also publish joint1 and joint2 (position rad, velocity rad/s, effort = load-cell N*m) every step on this topic, for a topic-based ros2_control system (topic_based_ros2_control joint_states_topic, e.g. mr_arm/robot_joint_states); '' = not published
    publish_robot_description: true  # publish the URDF of the arm simulated (model/urdf.py, from plant_config) on robot_description as robot_state_publisher does (std_msgs/String, reliable, transient local); false when a robot_state_publisher publishes it
    failed_hall_sensors: []  # settable at run time; fault injection, the clutches (joint1_pos, joint1_neg, joint2) whose Hall sensor reads NaN in mr_arm/sensors while listed, as a failed sensor would
    joint_states_divider: 10  # >= 1 and <= 100000; settable at run time; publish /joint_states every this many steps (10 = 100 Hz at 1 kHz; the controller reads mr_arm/sensors every step)
    clock_divider: 10  # >= 1 and <= 1000; lockstep, publish /clock every this many steps (the loop steps on the samples' stamps; every reader of /clock pays for each one); torque_reference's lead_steps must exceed twice this
    thread_priority: 0  # >= 0 and <= 99; SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default; SCHED_FIFO measured worse on this 2-core VM, docs/measurements.md); on a real-time kernel 60, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
/**/torque_controller:
  ros__parameters:
    mode: adaptive  # one of: adaptive, pid; settable at run time; adaptive (paper sec. IV, no torque sensor) or pid (load-cell feedback); switching restarts the loops from their priors
    control_rate_hz: 1000.0  # >= 1 and <= 10000 Hz; control sample rate; the paper's 2-DOF experiment ran its loops at 1 kHz
    max_catch_up_steps: 1  # >= 1 and <= 100; realtime, control samples a late timer callback may take; 1 = one sample on the newest data, more = the missed ones first (measured worse, docs/measurements.md)
    field_timeout_s: 0.1  # > 0 and <= 10 s; settable at run time; realtime, a field sample older than this is stale; every clutch of its joint then commands 0 A, ERROR on /diagnostics
    setpoint_timeout_s: 0.0  # >= 0 and <= 3600 s; settable at run time; no setpoint for this long sends the joint setpoint back to 0 N*m; 0 = hold the last
    state_publish_divider: 10  # >= 1 and <= 1000; settable at run time; publish controller_state every N control samples (10 = 100 Hz at 1 kHz)
    plant_config: ''  # plant.yaml path ('' = shipped); clutch geometry p1, p2 and the datasheet fluid curve
    controller_config: ''  # controller.yaml path ('' = shipped)
    pid_gains_file: ''  # pid_gains.yaml path ('' = shipped; written by `mr_arm tune-pid`)
    calibration_file: ''  # settable at run time; calibration YAML of `mr_arm calibrate --plant arm` or of the ~/calibrate action ('' = none, the datasheet curve and raw Hall readings); set at run time, the loops restart on it from their priors (the action sets it to the file it wrote)
    calibrate_at_start: false  # calibrate at the first control sample (the ~/calibrate action's procedure at its defaults, 73.5 s), then run the loops on the result; refused (loops uncalibrated, ERROR) for the action's reasons
    calibration_output: ''  # the file calibrate_at_start writes ('' = $ROS_HOME/mr_actuator_ros/calibration_<UTC time>.yaml; never overwritten)
    await_setpoint_streams: 0  # >= 0 and <= 2; lockstep, the loops wait for the stamped setpoint streams of this many joints (joint1, then joint2) from their first sample on, step 0 or, with calibrate_at_start, the first after the calibration (torque_reference start_after_calibration begins there); an impedance reference, which answers each sample, needs it
    outputs: arm_sim  # one of: arm_sim, blocked, free; settable at run time; whether the joint outputs are blocked on their load cells, which the ~/calibrate action requires; arm_sim = as arm_sim reports its mode on /diagnostics, blocked or free = as the lab sets it (hardware)
    pid_scenario: 2dof_sine_1hz  # the scenario whose tuned PID gains (pid_gains.yaml) the PID gains default to; a key with ':' (ros:...) is taken as it is
    # deployment: <resolved>  # one of: paper, ros; the loop the gains' defaults are made for (control/deployment.py); paper (the paper's platform, lockstep and offline), ros (ROS on wall clocks, robust to their jitter); default paper with use_sim_time, else ros
    sim_watchdog_timeout_s: 2.0  # > 0 and <= 3600 s; use_sim_time, wall-clock time without samples from the simulation before ERROR and 0 A on every clutch
    supervisor: true  # settable at run time; trip every loop to 0 A (ERROR, re-armed by ~/rearm or ~/reset_adaptation) on a load cell or estimate beyond the joint's capacity or a sustained oscillation (control/supervisor.py)
    # a_per_s: <resolved>  # > 0 and <= 100000 1/s; settable at run time; eq. 12 error gain a; default the deployment's (controller.yaml arm.adaptive for paper, arm.realtime_gains for ros)
    # nu: <resolved>  # >= 0 and <= 1000; settable at run time; eq. 15 adaptation gain nu (units in controller.yaml); default the deployment's, as a_per_s
    # kappa: <resolved>  # >= 0 and <= 1e+07; settable at run time; eq. 16 adaptation gain kappa (units in controller.yaml); default the deployment's, as a_per_s
    # kp_a_per_nm: <resolved>  # >= 0 and <= 100 A/(N*m); settable at run time; PID proportional gain; default pid_gains.yaml's <pid_scenario> (paper) or ros:<pid_scenario> (deployment ros)
    # ki_a_per_nm_s: <resolved>  # >= 0 and <= 100000 A/(N*m*s); settable at run time; PID integral gain; default as kp_a_per_nm
    # kd_a_s_per_nm: <resolved>  # >= 0 and <= 1 A*s/(N*m); settable at run time; PID derivative gain; default as kp_a_per_nm
    thread_priority: 0  # >= 0 and <= 99; SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default; SCHED_FIFO measured worse on this 2-core VM, docs/measurements.md); on a real-time kernel 50, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
/**/torque_reference:
  ros__parameters:
    joint: joint1  # one of: joint1, joint2; the setpoint topic /mr_arm/<joint>/torque_setpoint
    scenario: ''  # settable at run time; a scenario name of scenarios.yaml (its reference for joint); '' = the fields below
    type: sinusoid  # one of: sinusoid, multisine, steps, ramp, constant; settable at run time; the trajectory's kind
    amplitude_nm: 3.0  # >= 0 and <= 100 N*m; settable at run time; sinusoid amplitude, multisine sum of amplitudes (chosen here)
    offset_nm: 0.0  # >= -100 and <= 100 N*m; settable at run time; offset of sinusoid and multisine
    frequency_hz: 1.0  # > 0 and <= 500 Hz; settable at run time; sinusoid frequency; the paper's Figs. 7-8 use 1 Hz and 5 Hz
    phase_rad: 0.0  # rad; settable at run time; sinusoid phase at t = 0
    f_min_hz: 0.75  # > 0 Hz; settable at run time; multisine lowest frequency; the paper's 1-DOF multi-sine spans 0.75-5 Hz
    f_max_hz: 5.0  # > 0 Hz; settable at run time; multisine highest frequency
    n_freq: 10  # >= 1 and <= 1000; settable at run time; multisine number of frequencies (10 in the paper)
    times_s: [1.0]  # s; settable at run time; steps, the step times
    levels_nm: [0.0, 2.0]  # N*m; settable at run time; steps, len(times_s) + 1 levels
    t0_s: 0.0  # s; settable at run time; ramp start time (t = 0 at the stream start)
    t1_s: 1.0  # s; settable at run time; ramp end time (t = 0 at the stream start)
    v0_nm: 0.0  # N*m; settable at run time; ramp value before t0_s
    v1_nm: 1.0  # N*m; settable at run time; ramp value after t1_s
    value_nm: 0.0  # N*m; settable at run time; the constant trajectory's value
    rate_hz: 1000.0  # >= 1 and <= 10000 Hz; publish rate (the controller's 1 kHz, followed sample by sample)
    duration_s: 0.0  # >= 0 and <= 1e+06 s; settable at run time; seconds of trajectory, then its end value is held; 0 = run until stopped
    start_after_calibration: false  # the trajectory's t = 0 after the torque_controller's calibrate_at_start (its duration at the procedure's defaults, 73.501 s); lockstep, the stream begins at that step; realtime, that long after the stream would have started
    lead_steps: 40  # >= 2 and <= 100000; use_sim_time, stamped setpoints go out up to this many steps ahead of /clock, in batches of half of it, so the controller never waits for them (more than twice arm_sim's clock_divider)
    wait_for_subscribers: 1  # >= 0 and <= 100; start the trajectory's clock (t = 0) once the setpoint topic has this many subscribers (0 = at once)
    thread_priority: 0  # >= 0 and <= 99; SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default); on a real-time kernel 40, as ros2_control; refused without CAP_SYS_NICE (time-shared, a warning)
/**/bag_recorder:
  ros__parameters:
    output: ''  # bag directory to create; '' = rosbag2_<date>-<time> in the working directory, as ros2 bag record
    topics: [mr_arm, joint_states, diagnostics, robot_description]  # topic names or prefixes to record (a selects a/b), relative ones resolved in the node's namespace; topics that appear later are picked up by discovery
    scenario: ''  # the scenario name of scenarios.yaml the run follows, written to the bag's custom_data; `mr_arm analyze` then takes its settle window
    compression: none  # one of: none, zstd; MCAP chunk compression
    max_bag_size_bytes: 0  # >= 0 B; split into a new file past this size; 0 = off
    max_bag_duration_s: 0.0  # >= 0 s; split into a new file past this duration; 0 = off
    chunk_duration_s: 1.0  # > 0 and <= 10 s; a chunk is closed (and the file flushed) at least this often; a killed recorder loses at most this much
    discovery_period_s: 0.5  # > 0 and <= 60 s; period of topic discovery
    qos_depth: 10000  # >= 1 and <= 100000; history depth of every subscription (10 s at 1 kHz; a lockstep run at 3x real time fills 1000 in 0.3 s, and a reader full before the recorder's first take loses the run's head unseen); allocated only as messages wait
    executor: poll  # one of: poll, single, events; poll takes every pending message of every topic each poll_period_s in one batch (the default, the cheapest measured); single / events are rclpy's executors
    poll_period_s: 0.002  # > 0 and <= 0.1 s; poll executor period
    custom_data: []  # KEY=VALUE pairs written to the bag's metadata custom_data
    thread_priority: 0  # >= 0 and <= 99; SCHED_FIFO priority of all the node's threads, 1..99; 0 = time-shared (the default)
    dds_thread_priority: 0  # >= 0 and <= 99; SCHED_FIFO priority of the middleware's threads only, when above thread_priority; 0 = time-shared (the default)
