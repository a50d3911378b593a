# The paper's experiments (section V) as offline/ROS scenarios. Every value: unit and source.
# Loaded and validated by mr_actuator_ros.experiments.scenarios.load_scenarios.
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
  plant: bench                    # - ; paper section V-A, 75 N*m clutch
  rate_hz: 250.0                  # Hz ; paper: "sampling frequency ... 250 Hz"
  duration_s: 12.0                # s ; chosen here: settle + the multi-sine's 4 s common period x 2
  settle_s: 4.0                   # s ; chosen here
  delay_samples: 0               # - ; the paper's platform (dSPACE DS1103 / NI 6229 computes and writes within the sample; header)
  reference:                      # clutch torque (N*m), Fig. 6
    type: multisine
    amplitude_nm: 30.0            # N*m ; sum of the 10 component amplitudes (3 N*m each), chosen here: peak-to-peak ~40 N*m of the 75 N*m capacity
    offset_nm: 35.0               # N*m ; chosen here: keeps the single clutch engaged (min ~15 N*m) and below capacity (max ~55 N*m)
    f_min_hz: 0.75                # Hz ; paper: 10 frequencies uniformly between 0.75 and 5 Hz
    f_max_hz: 5.0                 # Hz ; paper
    n_freq: 10                    # - ; paper
