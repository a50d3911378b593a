# Tuned PID gains of the baseline (paper section V: "optimized to obtain the best result").
# Written by `mr_arm tune-pid`; the comparison `--controller pid` uses these by default.
# Produced by: mr_arm tune-pid --scenario all --batch 96 --rounds 6
# Each: minimum load-cell torque RMSE (after the scenario settle window) found by the
# batched random search + box refinement of mr_actuator_ros.experiments.tuning.

1dof_multisine:
  kp_a_per_nm: 0.0128693        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 29.1963      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000504737      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.143491            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
2dof_sine_1hz:
  kp_a_per_nm: 5.1454e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 34.4962      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 4.50566e-09      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0576522            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
2dof_sine_5hz:
  kp_a_per_nm: 7.19952e-05        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 38.6701      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 2.41214e-05      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.227944            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 672               # - ; gain sets tried (informational)
