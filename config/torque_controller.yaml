# torque_controller: one torque loop per MR clutch at control_rate_hz (ROS 2 params-file format).
# The controllers' structure and priors are in controller.yaml; geometry and the datasheet fluid
# curve (all the controller knows of the clutch) in plant.yaml; tuned PID gains in pid_gains.yaml.
torque_controller:
  ros__parameters:
    mode: adaptive              # adaptive (paper sec. IV, no torque sensor) | pid (load-cell feedback)
    control_rate_hz: 1000.0     # Hz: the paper's 2-DOF experiment ran its loops at 1 kHz
    max_catch_up_steps: 1       # control samples a late timer callback may take (-): 1 = none, the late callback computes one sample on the newest data; >1: the missed samples first (setpoint interpolated, sensors held), then the newest (measured here in a noisy minute: with 5, 2 of 4 tracking runs ringed to 7.7 N*m, the catch-up acting on stale sensors; with 1, 0.15-0.61 N*m)
    field_timeout_s: 0.1        # s: a field sample older than this is stale -> that loop commands 0 A, ERROR (measured here: the host stalls the processes for 20-50 ms in noisy minutes; at 0.02 s the loops tripped ~16 times in 8 s, each trip a torque collapse of up to 6 N*m)
    setpoint_timeout_s: 0.0     # s: no setpoint for this long -> joint setpoint back to 0 N*m; 0 = hold the last
    plant_config: ''            # plant.yaml path ('' = shipped): clutch geometry p1, p2 and the datasheet fluid curve
    controller_config: ''       # controller.yaml path ('' = shipped)
    pid_gains_file: ''          # pid_gains.yaml path ('' = shipped; written by `mr_arm tune-pid`)
    pid_scenario: ros:2dof_sine_1hz  # which tuned gain set of pid_gains.yaml the PID starts with (ros: = tuned for this deployment's loop)
    state_publish_divider: 10   # publish controller_state every N control ticks (-): 10 = 100 Hz (1 = every tick costs ~5 % of a core more; README)
    # Gains settable at run time (`ros2 param set`); a negative gain or a NaN is refused.
    # -1.0 = take the value from controller.yaml / pid_gains.yaml.
    # This deployment's loop (experiments/deployment.py): no actuation delay in plant time while
    # an answer reaches arm_sim within the period, one (rarely two) samples when it misses the
    # tick, and the setpoint seen ~0.5 ms ahead -- on a quiet machine. On this 2-core VM the
    # host preempts the guest for milliseconds at a time (a bare 1 kHz sleep loop: 0.2-9 % of
    # ticks > 1 ms late, up to 12 ms), so the gains must hold with several samples of delay.
    # Offline scan, constant delay 0 / 6 / 10 samples, RMSE N*m (1 Hz | 5 Hz):
    #   700/300 (the quiet-machine choice): 0.055 8.2 7.7 | 0.20 11.2 12.5  -- over ROS it
    #           diverged (3.4, 5.3 N*m) in 2 of 4 runs of the tracking test here;
    #   600/150: 0.087 0.099 0.12 | 0.29 0.74 15.6 (diverged over ROS once in 4);
    #   600/100: 0.121 0.135 0.146 | 0.30 0.75 9.8  (over ROS 0.115-0.51, never diverged in 13);
    #   600/60:  0.18 0.20 0.22 | 0.31 0.75 1.12.
    # controller.yaml's a = 1500/s, kappa = 3000 (the paper's platform) go unstable with one
    # sample of delay. Chosen: 600/100, the best nominal figures of the pairs that held over ROS.
    a_per_s: 600.0              # 1/s, eq. 12 error gain a (see above)
    nu: -1.0                    # eq. 15 adaptation gain nu (units in controller.yaml)
    kappa: 100.0                # eq. 16 adaptation gain kappa (units in controller.yaml; see above)
    kp_a_per_nm: -1.0           # A/(N*m), PID proportional gain
    ki_a_per_nm_s: -1.0         # A/(N*m*s), PID integral gain
    kd_a_s_per_nm: -1.0         # A*s/(N*m), PID derivative gain
    thread_priority: 0      # SCHED_FIFO priority of all the node's threads, 1..99 (0 = time-shared, the default here: on this 2-core VM SCHED_FIFO measured worse, README); on a real-time kernel use 50, as ros2_control's thread_priority; refused without CAP_SYS_NICE -> time-shared + warning
