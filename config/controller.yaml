# Torque controllers of mr_actuator_ros (paper section IV, eq. 6-16, and the PID baseline).
# Every value: unit and source; "chosen here" = this package's choice (the paper does not give
# a, nu, kappa, m, nor the priors). Loaded by mr_actuator_ros.control.load_controller_params.
# PID gains are tuned, not set here: config/pid_gains.yaml (written by `mr_arm tune-pid`).
#
# Priors (what both controllers are given about the magnetic circuit before any adaptation):
# nominal *design* values, deliberately imprecise: the coil's N/l_path = 600/0.08 A/m per A is
# known, the eddy-current lambda of eq. 2 is taken 20 % high (lambda_nom = 1.2 x design), and the
# hysteresis is modelled as the fluid gaps' reluctance only: H(B) = B * N_demag/mu0 (a straight
# line, no loop, no saturation). Hence v_hat0 = 1/theta_nom = lambda_nom * l_path / N and
# alpha0 = (0, N_demag/(mu0 * lambda_nom), 0, 0).

arm:                                 # the three clutches of the 2-DOF arm (joint1_pos, joint1_neg, joint2)
  adaptive:
    a_per_s: 1500.0                  # 1/s ; eq. 12 error gain a (chosen here by a scan on 2dof_sine_1hz/5hz, docs/measurements.md "Arm gain scan"; a*dt = 1.5 < 2 keeps e_k+1 ~ (1 - a*dt)*e_k stable)
    nu: 5.0e-8                       # A*s/(T*N^2*m^2) ; eq. 15 gain (chosen here: 1/theta adaptation bandwidth ~10 rad/s for u_c ~ 4e3 N*m/s; the scan as a_per_s)
    kappa: 3000.0                    # T^(2-2i)/(s^2*N^2*m^2) for alpha_i ; eq. 16 gain (chosen here by the same scan: sqrt(kappa)*p1*g ~ 1e3 rad/s)
    m: 1                             # - ; eq. 10-11 polynomial degree (chosen here by the same scan)
    v_hat0_a_s_t: 0.008              # A*s/T ; prior 1/theta = 1.2*50*0.08/600 (see header)
    alpha0: [0.0, 286.5]             # T/s per T^i ; prior: 0.0216/(mu0*60) = 286.5 1/s on B^1 (see header)
    theta_sign: +1                   # - ; sgn(theta) of eq. 15: +1 (current raises B), or 'step' to find it from a current step (paper footnote 2)
    probe_current_a: 0.5             # A ; step amplitude used when theta_sign: step (chosen here)
    probe_s: 0.02                    # s ; step duration used when theta_sign: step (chosen here: ~8 magnetic time constants)
    dtau_db_floor_frac: 0.02         # - ; delta/max(d tau_y/dB) of the regularised 1/g, g_r = sqrt(g^2 + delta^2) (chosen here)
    omega_dot_filter_hz: 20.0        # Hz ; cut-off of the filtered d(omega)/dt in eq. 12 (chosen here: encoder-rate noise)
    current_min_a: 0.0               # A ; lowest current command (chosen here: clutches run with B >= 0; the allocator floor sits above the remanent torque)
    saturation_adaptation: directional  # - ; freeze | directional: while the current saturates, keep only the adaptation that moves the command back inside (no wind-up; freeze can lock up with bad parameters)
    robust:                          # robust modification against drift under Hall noise (chosen here)
      enabled: true                  # - ; false = the paper's plain eq. 15/16
      projection: true               # - ; keep v_hat and alpha in the bounds below
      v_hat_min_a_s_t: 0.002         # A*s/T ; |v_hat| >= : theta at most 3x the nominal 150 T/(A*s)
      v_hat_max_a_s_t: 0.03          # A*s/T ; |v_hat| <= : theta at least 1/4.5 of nominal
      alpha_abs_max: [300.0, 2000.0] # T/s per T^i ; |alpha_i| bounds, several times the static loop's coefficients (~400 1/s)
      sigma_per_s: 0.0               # 1/s ; sigma-modification, eq. 15/16 minus sigma*(v_hat - v_hat0) and sigma*(alpha_i - alpha0_i): leakage toward the priors above (0 = off, the default; chosen here: off, it helps 2dof_sine_5hz and breaks 2dof_sine_1hz at 0.1, docs/steady_state.md)
      deadzone_nm: 0.0               # N*m ; no adaptation while |e_T| < this (0 = off)
  realtime_gains:                    # the gain set torque_controller runs on wall clocks (deployment: ros); `adaptive` above is the paper set (lockstep, offline)
    a_per_s: 600.0                   # 1/s ; eq. 12 (chosen here: holds with up to 10 samples of delay at 1 Hz, 6 at 5 Hz; the scan is in docs/measurements.md)
    kappa: 100.0                     # eq. 16, units as above (chosen here by the same scan)
  pid:
    derivative_filter_hz: 100.0      # Hz ; first-order filter of the measured-torque derivative (chosen here: load-cell noise)
    feedforward: true                # - ; eq. 12 with e_T = 0 at the desired field, with the priors above (same knowledge as the adaptive controller)
  prefilter:
    max_smooth_accel_nm_s2: 2.0e+4   # N*m/s^2 ; streams with |d2T/dt2| below this pass through unchanged (6 N*m at 5 Hz: 5.9e3)
    min_step_nm: 1.0                 # N*m ; residuals below this are never steps (chosen here: over ROS a 1 kHz stream arrives in bursts, leaving residuals of a few tenths of a N*m that, taken for steps, restart the quintic with offsets that add up, docs/measurements.md; a step below 1 N*m passes unsmoothed: a derivative pulse of <= 1.5 N*m/ms for one sample)
    step_transition_s: 0.03          # s ; a step becomes a quintic transition this long (chosen here: ~4 / a)
  allocator:
    joint1_floor_nm: 1.0             # N*m ; minimum torque of each joint-1 clutch (chosen here: above the ~0.75 N*m remanent torque of plant.yaml's JA loop)
    joint1_bias_nm: 0.5              # N*m ; smoothing bias b: each carries floor + b at zero joint torque (chosen here)
    joint2_floor_nm: 1.5             # N*m ; minimum joint-2 clutch torque (chosen here, as joint 1)
  supervisor:                        # safety limits of the loops (control/supervisor.py); a trip: 0 A on every clutch until ~/rearm
    capacity_margin: 0.25            # - ; trip when a load cell or an estimate exceeds 1.25 x its capacity (chosen here: normal runs peak at 0.45 x, docs/measurements.md "Supervisor")
    oscillation_band_hz: 20.0        # Hz ; error content above this is oscillation, not tracking (chosen here: the references end at 5 Hz)
    oscillation_window_s: 0.05       # s ; averaging time of the band's mean square (chosen here)
    oscillation_rms_nm: 3.0          # N*m ; trip above this band RMS (chosen here: normal runs peak at 0.66 N*m, unstable gains reach it in 10-90 ms; docs/measurements.md "Supervisor")

bench:                               # the 75 N*m clutch of the 1-DOF bench controlled at 1 kHz (scenario 1dof_multisine)
  adaptive:
    a_per_s: 1000.0                  # 1/s ; eq. 12 (chosen here by a scan on 1dof_multisine at 1 kHz, calibrated: a*dt = 1.0; docs/measurements.md "Calibration, the true curve's shape, the bench at 1 kHz")
    nu: 1.0e-9                       # A*s/(T*N^2*m^2) ; eq. 15 (chosen here: u_c ~ 2e4 N*m/s on the bench)
    kappa: 30.0                      # T^(2-2i)/(s^2*N^2*m^2) for alpha_i ; eq. 16 (chosen here by the same scan)
    m: 1                             # - ; as arm
    v_hat0_a_s_t: 0.01568            # A*s/T ; prior 1/theta = 1.2*98*0.08/600 (see header)
    alpha0: [0.0, 146.2]             # T/s per T^i ; prior 0.0216/(mu0*117.6) (see header)
    theta_sign: +1                   # - ; as arm
    probe_current_a: 0.5             # A ; as arm
    probe_s: 0.04                    # s ; as bench_250hz (40 samples at 1 kHz)
    dtau_db_floor_frac: 0.02         # - ; as arm
    omega_dot_filter_hz: 10.0        # Hz ; as bench_250hz (chosen here)
    current_min_a: 0.0               # A ; as arm
    saturation_adaptation: directional  # - ; as arm
    robust:
      enabled: true                  # - ; as arm
      projection: true               # - ; as arm
      v_hat_min_a_s_t: 0.004         # A*s/T ; theta at most ~3x nominal 76.5 T/(A*s)
      v_hat_max_a_s_t: 0.06          # A*s/T ; theta at least ~1/4.5 of nominal
      alpha_abs_max: [150.0, 1000.0] # T/s per T^i ; as arm, scaled by lambda
      sigma_per_s: 0.0               # 1/s ; as arm
      deadzone_nm: 0.0               # N*m ; as arm
  pid:
    derivative_filter_hz: 40.0       # Hz ; as bench_250hz (the PID gains are tuned with it: pid_gains.yaml)
    feedforward: true                # - ; as arm
  prefilter:
    max_smooth_accel_nm_s2: 1.0e+5   # N*m/s^2 ; the 30 N*m multi-sine reaches ~1.2e4 N*m/s^2 (chosen here)
    min_step_nm: 0.3                 # N*m ; chosen here (bench load-cell noise is larger)
    step_transition_s: 0.06          # s ; chosen here (~4 / a)
bench_250hz:                         # the 75 N*m clutch of the 1-DOF bench controlled at 250 Hz (scenario 1dof_multisine_250hz)
  adaptive:
    a_per_s: 250.0                   # 1/s ; eq. 12 (chosen here by a scan on 1dof_multisine_250hz: a*dt = 1.0 at 250 Hz; docs/measurements.md "Moved from comments")
    nu: 1.0e-9                       # A*s/(T*N^2*m^2) ; eq. 15 (chosen here: u_c ~ 2e4 N*m/s on the bench)
    kappa: 10.0                      # T^(2-2i)/(s^2*N^2*m^2) for alpha_i ; eq. 16 (chosen here by the same scan)
    m: 1                             # - ; as arm
    v_hat0_a_s_t: 0.01568            # A*s/T ; prior 1/theta = 1.2*98*0.08/600 (see header)
    alpha0: [0.0, 146.2]             # T/s per T^i ; prior 0.0216/(mu0*117.6) (see header)
    theta_sign: +1                   # - ; as arm
    probe_current_a: 0.5             # A ; as arm
    probe_s: 0.04                    # s ; as arm (10 samples at 250 Hz)
    dtau_db_floor_frac: 0.02         # - ; as arm
    omega_dot_filter_hz: 10.0        # Hz ; as arm (lower: 250 Hz sampling)
    current_min_a: 0.0               # A ; as arm
    saturation_adaptation: directional  # - ; as arm
    robust:
      enabled: true                  # - ; as arm
      projection: true               # - ; as arm
      v_hat_min_a_s_t: 0.004         # A*s/T ; theta at most ~3x nominal 76.5 T/(A*s)
      v_hat_max_a_s_t: 0.06          # A*s/T ; theta at least ~1/4.5 of nominal
      alpha_abs_max: [150.0, 1000.0] # T/s per T^i ; as arm, scaled by lambda
      sigma_per_s: 0.0               # 1/s ; as arm
      deadzone_nm: 0.0               # N*m ; as arm
  pid:
    derivative_filter_hz: 40.0       # Hz ; as arm, lower for 250 Hz
    feedforward: true                # - ; as arm
  prefilter:
    max_smooth_accel_nm_s2: 1.0e+5   # N*m/s^2 ; the 30 N*m multi-sine reaches ~1.2e4 N*m/s^2 (chosen here)
    min_step_nm: 0.3                 # N*m ; chosen here (bench load-cell noise is larger)
    step_transition_s: 0.06          # s ; chosen here (~4 / a)
