# Tuned PID gains of the baseline (paper section V: "optimized to obtain the best result").
# Written by `mr_arm tune-pid`; the comparison `--controller pid` uses these by default.
# Produced by: mr_arm tune-pid --scenario all --batch 48 --rounds 4
# Each: minimum load-cell torque RMSE (after the scenario settle window) found by the
# batched random search + box refinement of mr_actuator_ros.experiments.tuning.

1dof_multisine:
  kp_a_per_nm: 0.0757022        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 20.3473      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 1.17974e-05      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.162209            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 240               # - ; gain sets tried (informational)
2dof_sine_1hz:
  kp_a_per_nm: 0.0311069        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 176.585      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 0.000750841      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0267639            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 240               # - ; gain sets tried (informational)
2dof_sine_5hz:
  kp_a_per_nm: 0.583326        # A/(N*m) ; proportional (tuned, see header)
  ki_a_per_nm_s: 404.808      # A/(N*m*s) ; integral (tuned)
  kd_a_s_per_nm: 7.29308e-05      # A*s/(N*m) ; derivative (tuned)
  rmse_nm: 0.0386538            # N*m ; RMSE of these gains in the search (informational)
  evaluated: 240               # - ; gain sets tried (informational)
