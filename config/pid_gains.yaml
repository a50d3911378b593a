# Tuned PID gains of the baseline (paper section V: "optimized to obtain the best result").
# Written by `mr_arm tune-pid`; the comparison `--controller pid` uses these by default.
# Each entry: minimum load-cell torque RMSE (after the scenario settle window) found by
# the batched random search + box refinement of mr_actuator_ros.experiments.tuning,
# and the command that produced it. `<scenario>`: the paper deployment (no actuation
# delay); `ros:<scenario>`: the ROS deployment (experiments/deployment.py), used by the
# torque_controller node.

1dof_multisine:
  command: "mr_arm tune-pid --scenario all --batch 96 --rounds 6"   # - ; how these gains were produced
  kp_a_per_nm: 0.0126896        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 57.1947      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000385713      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0877714            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
1dof_multisine_250hz:
  command: "mr_arm tune-pid --scenario all --batch 96 --rounds 6"   # - ; how these gains were produced
  kp_a_per_nm: 0.0128693        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 29.1963      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000504737      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.141933            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
2dof_free_swing:
  command: "mr_arm tune-pid --scenario 2dof_free_swing --batch 96 --rounds 6"   # - ; how these gains were produced
  kp_a_per_nm: 0.000148974        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 67.433      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000473278      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0233576            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
2dof_sine_1hz:
  command: "mr_arm tune-pid --scenario all --batch 96 --rounds 6"   # - ; how these gains were produced
  kp_a_per_nm: 3.80726e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 33.784      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 3.82504e-09      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0575315            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
2dof_sine_5hz:
  command: "mr_arm tune-pid --scenario all --batch 96 --rounds 6"   # - ; how these gains were produced
  kp_a_per_nm: 8.53121e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 38.3973      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 1.33016e-07      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.229244            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
ros:2dof_free_swing:
  command: "mr_arm tune-pid --scenario 2dof_free_swing --batch 96 --rounds 6 --deployment ros"   # - ; how these gains were produced
  kp_a_per_nm: 0.000186745        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 64.7703      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000524739      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0235016            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
ros:2dof_sine_1hz:
  command: "mr_arm tune-pid --scenario 2dof_sine_1hz --scenario 2dof_sine_5hz --batch 96 --rounds 6 --deployment ros"   # - ; how these gains were produced
  kp_a_per_nm: 4.91958e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 34.0329      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 9.54283e-09      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0520774            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
ros:2dof_sine_5hz:
  command: "mr_arm tune-pid --scenario 2dof_sine_1hz --scenario 2dof_sine_5hz --batch 96 --rounds 6 --deployment ros"   # - ; how these gains were produced
  kp_a_per_nm: 8.2925e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 39.3477      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 7.39707e-08      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.222478            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
