# Simulated hardware (plant) of mr_actuator_ros: the 2-DOF MR-clutch arm and the 1-DOF bench.
# Every value: unit and source. "chosen here" marks values this package chose (the paper gives
# the plant only in outline, section III, eq. 1-6). Loaded and validated by
# mr_actuator_ros.model.load_plant_params (a missing key, a NaN or a bad sign is refused).

fluid:
  # MR fluid shared by all clutches: LORD MRF-132DG (hydrocarbon carrier).
  name: MRF-132DG                    # LORD data sheet
  volume_fraction: 0.32              # - ; iron volume fraction of MRF-132DG (~32 vol%, LORD data sheet)
  carlson_c: 1.0                     # - ; Carlson's fit constant, ~1.0 for hydrocarbon carriers (Carlson, LORD)
  viscosity_pa_s: 0.112              # Pa*s ; MRF-132DG plastic viscosity at 40 C (LORD data sheet); paper: 0.1-0.3
  # The "datasheet" curve handed to controllers is Carlson's fit for this fluid. The TRUE fluid
  # differs from that fit in shape: it passes through the data sheet's measured points below,
  # which Carlson's fit misses by 0.85 / 1.02 / 1.05 (the fit gives 5.43 / 13.58 / 22.41 kPa):
  # softer at low field, stronger towards saturation. tau_true(H) = g(H) * tau_carlson(H), g
  # linear in H between the points and held at the end values outside them
  # (model.fluid.shape_through_points). On top of that, each clutch's fluid differs by its
  # batch / calibration error (clutches.<c>.fluid_error: scale and field axis).
  true_points:
    h_a_m: [18000.0, 46000.0, 80000.0]   # A/m ; LORD MRF-132DG data sheet points (its yield stress vs H curve)
    tau_pa: [4600.0, 13800.0, 23500.0]   # Pa ; yield stress at those H (same source)
  # A fluid no calibration saw, to validate one (mr_arm calibrate reports its residual on it):
  # each clutch's true fluid scaled and its field axis stretched as below.
  held_out:
    name: warmer fluid, another batch    # - ; what the variant stands for
    tau_scale: 0.95                  # - ; -5 % yield stress (chosen here: warmer fluid; MR yield stress falls with temperature, Ocalan & McKinley, Rheol. Acta 52 (2013) 623, direction only)
    b_scale: 1.02                    # - ; +2 % on the field axis (chosen here: another batch's iron fraction)

magnetics:
  # Lumped magnetic circuits (eq. 1-2): H = N*i/l_path, H_eff = H - lambda*dB/dt, B = mu0*(H_eff + M)
  # with a Jiles-Atherton M. The fluid gaps shear the loop: alpha_eff = alpha_material - demag_factor.
  arm:                               # the small clutches of the 2-DOF arm
    ms_a_m: 8.0e+5                    # A/m ; effective saturation magnetisation: mu0*Ms = 1.0 T, so B in the gap reaches ~0.9 T at the current limit (chosen here: the fluid saturates there)
    a_a_m: 900.0                     # A/m ; JA anhysteretic shape (chosen here, between the JA-1986 1100 and COMSOL 560 A/m sets)
    k_a_m: 1300.0                    # A/m ; JA pinning (chosen here, near COMSOL's 1200 A/m; sets remanent torque ~5-10% of capacity)
    c: 0.1                           # - ; JA reversibility (COMSOL default set)
    alpha_material: 1.6e-3           # - ; JA inter-domain coupling (Jiles & Atherton 1986 set)
    demag_factor: 0.0216             # - ; shearing by the fluid gaps, alpha_eff = 1.6e-3 - 0.0216 = -0.02 (chosen here: gap ~ 2% of path)
    conductivity_s_m: 6.0e+6          # S/m ; low-carbon steel core (AISI 1018 resistivity ~1.6e-7 ohm*m)
    eddy_thickness_m: 0.010          # m ; effective solid-core thickness for eddy currents (chosen here)
    # lambda (eq. 2) = conductivity*thickness^2/12 (eddy-current field, Modelica FluxTubes
    # GenericHysteresis form) = 6e+6*0.01^2/12 = 50 A*s/(m*T); gives a lag time constant
    # lambda*mu0*(1+dM/dH) ~ 3 ms mid-loop (dM/dH ~ 1/|alpha_eff| = 50), ~63 us at saturation.
  bench:                             # the 75 N*m clutch of the 1-DOF bench: same steel, thicker core
    ms_a_m: 8.0e+5                    # A/m ; as arm
    a_a_m: 900.0                     # A/m ; as arm
    k_a_m: 1300.0                    # A/m ; as arm
    c: 0.1                           # - ; as arm
    alpha_material: 1.6e-3           # - ; as arm
    demag_factor: 0.0216             # - ; as arm
    conductivity_s_m: 6.0e+6          # S/m ; as arm
    eddy_thickness_m: 0.014          # m ; larger core (chosen here): lambda = 98 A*s/(m*T)

clutches:
  # Multi-disk clutch geometry (eq. 5): p1 = 4*N*pi*(R2^3-R1^3)/3, p2 = N*pi*eta*(R2^4-R1^4)/l_f.
  joint1_pos:
    circuit: arm                     # - ; magnetics entry
    n_disks: 2                       # - ; output disks (chosen here)
    r_outer_m: 0.035                 # m ; R2 (chosen here: ~15 N*m at saturation, notes ask 10-20 N*m)
    r_inner_m: 0.015                 # m ; R1 (chosen here)
    gap_m: 0.0005                    # m ; fluid gap l_f (chosen here; typical 0.25-1 mm)
    n_turns: 600                     # - ; coil turns (chosen here)
    path_length_m: 0.08              # m ; mean magnetic path length, H = N*i/l (chosen here)
    current_limit_a: 3.0             # A ; amplifier current limit (chosen here; AMC AZ12A8 is 6 A continuous)
    amp_bandwidth_hz: 500.0          # Hz ; current-loop bandwidth with the coil inductance (chosen here)
    hall_offset_t: 1.5e-3            # T ; residual Hall zero offset after zeroing (chosen here)
    fluid_error:                     # true fluid vs datasheet curve: tau_true(B) = tau_scale*tau_ds(b_scale*B)
      tau_scale: 1.04                # - ; +4 % yield stress (chosen here: calibrated error 3-4 %)
      b_scale: 0.98                  # - ; -2 % field axis (chosen here)
  joint1_neg:
    circuit: arm                     # - ; magnetics entry
    n_disks: 2                       # - ; as joint1_pos (chosen here)
    r_outer_m: 0.035                 # m ; as joint1_pos
    r_inner_m: 0.015                 # m ; as joint1_pos
    gap_m: 0.0005                    # m ; as joint1_pos
    n_turns: 600                     # - ; as joint1_pos
    path_length_m: 0.08              # m ; as joint1_pos
    current_limit_a: 3.0             # A ; as joint1_pos
    amp_bandwidth_hz: 500.0          # Hz ; as joint1_pos
    hall_offset_t: -0.8e-3           # T ; (chosen here)
    fluid_error:
      tau_scale: 0.97                # - ; -3 % (chosen here)
      b_scale: 1.02                  # - ; +2 % (chosen here)
  joint2:
    circuit: arm                     # - ; magnetics entry
    n_disks: 2                       # - ; (chosen here)
    r_outer_m: 0.030                 # m ; R2 (chosen here: ~10 N*m at saturation)
    r_inner_m: 0.013                 # m ; R1 (chosen here)
    gap_m: 0.0005                    # m ; (chosen here)
    n_turns: 600                     # - ; (chosen here)
    path_length_m: 0.08              # m ; (chosen here)
    current_limit_a: 3.0             # A ; (chosen here)
    amp_bandwidth_hz: 500.0          # Hz ; (chosen here)
    hall_offset_t: 0.5e-3            # T ; (chosen here)
    fluid_error:
      tau_scale: 1.035               # - ; +3.5 % (chosen here)
      b_scale: 1.0                   # - ; (chosen here)
  bench:
    circuit: bench                   # - ; magnetics entry
    n_disks: 4                       # - ; (chosen here)
    r_outer_m: 0.0470                # m ; R2 (chosen here: 75 N*m capacity with the true fluid, paper section V)
    r_inner_m: 0.020                 # m ; R1 (chosen here)
    gap_m: 0.0005                    # m ; (chosen here)
    n_turns: 600                     # - ; (chosen here)
    path_length_m: 0.08              # m ; (chosen here)
    current_limit_a: 3.0             # A ; Maxon ADS 50/5 in torque mode: 5 A continuous, limited here to 3 A (chosen here)
    amp_bandwidth_hz: 500.0          # Hz ; (chosen here)
    hall_offset_t: 1.0e-3            # T ; (chosen here)
    fluid_error:
      tau_scale: 0.96                # - ; -4 % (chosen here)
      b_scale: 1.015                 # - ; +1.5 % (chosen here)

sensors:
  hall:
    # Linear Hall IC in the gap + 16-bit ADC. A1301: ~6 uT rms at 25 V/T; a wide-range (2 T)
    # part at ~2.5 V/T has ~10x that at its output, and the ADC adds ~1-2 LSB.
    noise_std_t: 2.0e-4              # T ; white noise std per sample (chosen here from the figures above)
    quantum_t: 1.22e-4               # T ; 16-bit ADC over +-4 T equivalent (8 T / 65536)
  load_cell:
    # Transducer Techniques SBO-1K S-beam (1000 lb = 4448 N), static; torque = force * lever.
    full_scale_n: 4448.0             # N ; SBO-1K capacity (1000 lb)
    noise_fraction_fs: 1.0e-4        # - ; noise std as fraction of full scale (chosen here: 0.01 % FS, amplifier + ADC)
    adc_bits: 16                     # - ; over +-full scale (dSPACE DS1103 / NI USB-6229 are 16-bit)
    # In blocked (isometric) mode the load cell is the spring that holds the output: it reads its
    # own deflection force, k_lc*x, not the clutch torque. Torsional stiffness about the joint
    # k_t = k_lc * lever^2 (arm 0.05 m: 4.4e4 N*m/rad; bench 0.15 m: 3.9e5 N*m/rad).
    axial_stiffness_n_m: 1.75e+7     # N/m ; S-beam cells of the SBO-1K class deflect ~0.25 mm (0.010 in, the usual catalogue figure for S-beams in this range) at the 4448 N rating: 4448/0.254e-3 = 1.75e7 N/m. Approximate (not read off an SBO-1K sheet here); the mounting (rod ends, brackets) can only make it softer

arm:
  dt_s: 0.001                        # s ; 1 kHz control/sampling (paper section V, 2-DOF)
  substep_s: 1.0e-4                  # s ; max internal integration step (chosen here: halving changes torque < 1 %, tested)
  motor_speed_rad_s: 20.0            # rad/s ; input motor under velocity control (chosen here)
  spring_torque_nm: 3.0              # N*m ; constant-force spring on joint 2 (chosen here)
  smooth_slip_rad_s: 0.1             # rad/s ; slip scale of the smooth sign tanh(w/w0) in eq. 5 (chosen here)
  load_cell_lever_m: 0.05            # m ; load cell lever arm in blocked mode (chosen here)
  initial_joint_pos_rad: [0.0, 0.5]  # rad ; joint angles at start / held in blocked mode (chosen here)
  links:                             # planar two-link arm (chosen here: a light lab arm)
    length_m: [0.30, 0.25]           # m ; l1, l2
    com_m: [0.15, 0.12]              # m ; joint-to-centre-of-mass distances
    mass_kg: [1.0, 0.6]              # kg
    inertia_kg_m2: [0.0075, 0.0031]  # kg*m^2 ; about each centre of mass (~m*l^2/12)
    actuator_inertia_kg_m2: [0.002, 0.001]   # kg*m^2 ; clutch output + transmission reflected to each joint
    joint_damping_nm_s: [0.02, 0.01] # N*m*s/rad ; bearing/transmission viscous friction
  gravity_m_s2: 0.0                  # m/s^2 ; in-plane gravity (0: horizontal plane, chosen here)
  joint_limits_rad: [[-1.5, 1.5], [-2.0, 2.0]]   # rad ; mechanical stops (chosen here)
  limit_stiffness_nm_rad: 200.0      # N*m/rad ; stop modelled as a stiff spring (chosen here)
  limit_damping_nm_s: 2.0            # N*m*s/rad ; stop damping (chosen here)
  # Blocked mode: each joint's output sits on its load cell (k_t above). The deflections d (rad)
  # obey M(q_held)*d'' + C*d' + K*d = tau (clutch torques minus the spring), with M the arm's mass
  # matrix at the held angles (its diagonal: joint 1 = whole arm about joint 1 with joint 2 held,
  # 0.136 kg*m^2; joint 2 = link 2 + its actuator, 0.0127 kg*m^2; the off-diagonal 0.031 couples
  # them) and K = diag(k_t). Modes at the shipped values: 88 Hz (mostly joint 1; uncoupled
  # sqrt(k_t/M11) = 90 Hz) and 449 Hz (mostly joint 2; uncoupled 295 Hz).
  blocked_damping_ratio: 0.03        # - ; modal damping ratio of both modes (chosen here: bolted steel assembly, load cell on rod ends/brackets; the commonly quoted range for bolted steel structures is 2-5 %, the monolithic S-beam itself is well below 1 %; bearing friction 0.02 N*m*s/rad adds ~1e-4 and is neglected)

bench:
  dt_s: 0.001                        # s ; default sample period, 1 kHz (a scenario runs the bench at its own rate_hz: the paper's 250 Hz is the rate its data were gathered at, section V-A)
  substep_s: 1.0e-4                  # s ; as arm
  motor_speed_rad_s: 15.0            # rad/s ; Maxon EC 60 input speed (chosen here)
  smooth_slip_rad_s: 0.1             # rad/s ; as arm
  load_cell_lever_m: 0.15            # m ; (chosen here: 75 N*m -> 500 N)
  output_inertia_kg_m2: 4.0e-3       # kg*m^2 ; clutch output about its axis with the lever (chosen here, estimated: 4 steel output disks R 47.7 mm x 1 mm ~2.6e-4, output hub/housing ~1e-3, 0.15 m steel lever ~0.3 kg -> m*L^2/3 ~2.3e-3). Mode on the load cell sqrt(k_t/J) = 1.58 kHz
  blocked_damping_ratio: 0.03        # - ; as arm (chosen here)
