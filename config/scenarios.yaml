# The paper's experiments (section V) as offline/ROS scenarios. Every value: unit and source.
# Loaded and validated by mr_actuator_ros.experiments.scenarios.load_scenarios.
# plant: which simulated hardware (config/plant.yaml): arm = 2-DOF arm (joint 1 torque control,
# 1 kHz), bench = the 75 N*m 1-DOF bench (250 Hz). rate_hz must equal 1/dt_s of that plant.

2dof_sine_1hz:
  plant: arm                      # - ; paper section V-B, 2-DOF planar manipulator
  rate_hz: 1000.0                 # Hz ; paper: "sampling frequency ... 1 kHz"
  duration_s: 10.0                # s ; chosen here: settle + 6 periods
  settle_s: 4.0                   # s ; adaptation transient excluded from the RMSE of BOTH controllers (chosen here)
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
  reference:                      # clutch torque (N*m), Fig. 6
    type: multisine
    amplitude_nm: 30.0            # N*m ; sum of the 10 component amplitudes (3 N*m each), chosen here: peak-to-peak ~40 N*m of the 75 N*m capacity
    offset_nm: 35.0               # N*m ; chosen here: keeps the single clutch engaged (min ~15 N*m) and below capacity (max ~55 N*m)
    f_min_hz: 0.75                # Hz ; paper: 10 frequencies uniformly between 0.75 and 5 Hz
    f_max_hz: 5.0                 # Hz ; paper
    n_freq: 10                    # - ; paper
