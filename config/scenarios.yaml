# The paper's experiments (section V) as offline/ROS scenarios. Every value: unit and source.
# Loaded and validated by mr_actuator_ros.scenarios.load_scenarios.
# plant: which simulated hardware (config/plant.yaml): arm = 2-DOF arm (joint 1 torque control,
# 1 kHz), bench = the 75 N*m 1-DOF bench (250 Hz). rate_hz must equal 1/dt_s of that plant.
# delay_samples: the loop's actuation delay. A command computed from the samples at t_k acts
# on the plant from t_(k+d). d = 0: the paper's platforms (a dSPACE DS1103 / NI USB-6229 loop
# samples, computes and writes its outputs within the same period, tens of us). The ROS
# deployment has d = 1: arm_sim publishes the sample at t_k, torque_controller answers within
# the period, arm_sim applies it from its next tick t_(k+1) (and d = 2 when an answer misses
# that tick). `--deployment ros` of the offline tools runs that loop (d = 1, the gains of
# config/torque_controller.yaml and the `ros:` PID gains), so offline and ROS runs compare.

2dof_sine_1hz:
  plant: arm                      # - ; paper section V-B, 2-DOF planar manipulator
  rate_hz: 1000.0                 # Hz ; paper: "sampling frequency ... 1 kHz"
  duration_s: 10.0                # s ; chosen here: settle + 6 periods
  settle_s: 4.0                   # s ; adaptation transient excluded from the RMSE of BOTH controllers (chosen here)
  delay_samples: 0               # - ; the paper's platform (dSPACE DS1103 / NI 6229 computes and writes within the sample; header)
  reference:                      # joint-1 torque (N*m), Fig. 7
    type: sinusoid
    amplitude_nm: 6.0             # N*m ; chosen here: ~40 % of a joint-1 clutch's ~15 N*m capacity (plant.yaml), leaving room for the bias and the PID's overshoot; the paper does not give it
    offset_nm: 0.0                # N*m ; chosen here: symmetric, both clutches of the pair work
    frequency_hz: 1.0             # Hz ; paper Fig. 7
  joint2_reference:               # joint-2 torque (N*m): held at 0 (clutch balances the spring)
    type: constant
    value_nm: 0.0                 # N*m ; chosen here (the paper controls joint 1 only)

2dof_sine_5hz:
  plant: arm                      # - ; paper section V-B
  rate_hz: 1000.0                 # Hz ; paper
  duration_s: 8.0                 # s ; chosen here: settle + 20 periods
  settle_s: 4.0                   # s ; as 2dof_sine_1hz (chosen here)
  delay_samples: 0               # - ; the paper's platform (dSPACE DS1103 / NI 6229 computes and writes within the sample; header)
  reference:
    type: sinusoid
    amplitude_nm: 6.0             # N*m ; as 2dof_sine_1hz (chosen here)
    offset_nm: 0.0                # N*m ; chosen here
    frequency_hz: 5.0             # Hz ; paper Fig. 8
  joint2_reference:
    type: constant
    value_nm: 0.0                 # N*m ; chosen here

1dof_multisine:
  # The paper's reading: "The sampling frequency for gathering experimental data is set to
  # 250 Hz" (section V-A) is the rate of the data, not of the loop; the paper gives no control
  # rate. Here the loop runs at 1 kHz, as on the arm, and the data (and the RMSE) at 250 Hz.
  plant: bench                    # - ; paper section V-A, 75 N*m clutch
  rate_hz: 1000.0                 # Hz ; control and plant sample rate (chosen here: the arm's 1 kHz; the paper gives none)
  log_rate_hz: 250.0              # Hz ; paper: "sampling frequency for gathering experimental data ... 250 Hz"
  controller: bench               # - ; controller.yaml section (the bench's 1 kHz gains)
  duration_s: 12.0                # s ; chosen here: settle + 8 s (the multi-sine's common period is 36 s: 17/36 Hz spacing)
  settle_s: 4.0                   # s ; chosen here
  delay_samples: 0               # - ; the paper's platform (dSPACE DS1103 / NI 6229 computes and writes within the sample; header)
  reference: &bench_multisine     # clutch torque (N*m), Fig. 6
    type: multisine
    amplitude_nm: 30.0            # N*m ; sum of the 10 component amplitudes (3 N*m each), chosen here; with Schroeder phases the torque spans 35 +- 13 N*m (22-48 N*m) of the 75 N*m capacity
    offset_nm: 35.0               # N*m ; chosen here: keeps the single clutch engaged and below capacity
    f_min_hz: 0.75                # Hz ; paper: 10 frequencies uniformly between 0.75 and 5 Hz
    f_max_hz: 5.0                 # Hz ; paper
    n_freq: 10                    # - ; paper

1dof_multisine_250hz:
  # The loop itself at the paper's 250 Hz (a*dt = 1 caps the adaptive gain there).
  plant: bench                    # - ; paper section V-A
  rate_hz: 250.0                  # Hz ; control = data rate (paper's 250 Hz taken as the control rate)
  controller: bench_250hz         # - ; controller.yaml section (gains for 250 Hz)
  duration_s: 12.0                # s ; as 1dof_multisine
  settle_s: 4.0                   # s ; as 1dof_multisine
  delay_samples: 0               # - ; as 1dof_multisine
  reference: *bench_multisine     # - ; as 1dof_multisine

2dof_free_swing:
  # The arm free (no load cells holding the outputs), in its horizontal plane: not one of the
  # paper's experiments, something to watch (a 3D view of /joint_states in Foxglove or RViz).
  # Each joint follows a slow swing through an impedance law of its own angle and velocity
  # (control/impedance.py): an open-loop torque on a free link integrates every tracking error
  # into drift until a stop. The torque loops track the law's setpoints as any others.
  plant: arm                      # - ; the 2-DOF arm (section V-B) with its outputs free
  plant_mode: free                # - ; arm_sim mode:=free (calibration needs the outputs blocked: calibrate first, or calibration:=none)
  rate_hz: 1000.0                 # Hz ; as 2dof_sine_1hz
  duration_s: 12.0                # s ; chosen here: settle + 5 periods
  settle_s: 2.0                   # s ; chosen here: the first swing from rest is excluded
  delay_samples: 0                # - ; as 2dof_sine_1hz
  reference:                      # joint-1 torque setpoint, N*m, from joint 1's own state
    type: impedance
    stiffness_nm_rad: 8.0         # N*m/rad ; chosen here: ~1.8 Hz on joint 1's ~0.06 kg*m^2 (joint 2 free), above the 0.5 Hz swing
    damping_nm_s_rad: 0.6         # N*m*s/rad ; chosen here: damping ratio ~0.4
    center_rad: 0.0               # rad ; chosen here: the middle of joint 1's travel (+-1.5 rad stops, plant.yaml)
    amplitude_rad: 0.6            # rad ; chosen here: the arm swings +-0.72 rad (offline), well inside the stops
    frequency_hz: 0.5             # Hz ; chosen here
  joint2_reference:               # joint-2 torque setpoint (clutch minus spring), N*m
    type: impedance
    stiffness_nm_rad: 2.0         # N*m/rad ; chosen here: ~2 Hz on link 2's 0.0127 kg*m^2
    damping_nm_s_rad: 0.15        # N*m*s/rad ; chosen here: damping ratio ~0.5
    center_rad: 0.5               # rad ; the start angle (plant.yaml initial_joint_pos_rad)
    amplitude_rad: 0.3            # rad ; chosen here: swings 0.07-0.9 rad (offline), inside the +-2 rad stops
    frequency_hz: 0.5             # Hz ; with joint 1
