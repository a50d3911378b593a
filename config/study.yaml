# Monte Carlo study of the paper's ranking (`mr_arm study`, mr_actuator_ros.experiments.study):
# the plant values nobody has validated, drawn jointly per draw; each draw is calibrated, its PID
# tuned on it, and both controllers run on every scenario below. Loaded and validated by
# experiments.study.load_study_spec: an unknown key, a distribution reaching outside the value's
# physical range (e.g. a stiffness factor <= 0) is refused with its key.
#
# Each value: dist (uniform | loguniform | fixed), its bounds (low/high, or value), unit, source.
# Per-clutch values (fluid_*, hall_offset_t) are drawn independently for each clutch
# (joint1_pos, joint1_neg, joint2, bench); the others once per draw, for the arm and the bench.
scenarios: [2dof_sine_1hz, 2dof_sine_5hz, 1dof_multisine]   # - ; the paper's three (Figs. 6-8)
duration_s: null                 # s ; null: each scenario's own duration (a shorter one for quick studies)
steady_state: null               # null, or {duration_s: s, from_s: s}: the runs that long, each scenario also scored from from_s on (NAME@steady; chosen here: 180 and 60 s, docs/steady_state.md); the PID is tuned on the short runs
adaptive_sigma_per_s: null       # 1/s ; null: controller.yaml's robust.sigma_per_s (0: the paper's law); > 0: the adaptive loop with that sigma-modification
tuning:                          # the package's tuner (experiments/tuning.py) on each draw's plant
  batch: 24                      # - ; gain sets simulated at once per round (the batched lanes)
  rounds: 2                      # - ; refinement rounds after the first sample
values:
  fluid_tau_scale:               # true yield stress / the clutch's curve, tau_true = s * tau_ds(b * B)
    dist: uniform
    low: 0.92
    high: 1.08
    unit: '-'
    source: chosen here (plant.yaml ships 0.96-1.04, "calibrated error 3-4 %"; doubled for batch and temperature)
  fluid_b_scale:                 # the same fluid's field axis, the b above
    dist: uniform
    low: 0.97
    high: 1.03
    unit: '-'
    source: chosen here (plant.yaml ships 0.98-1.02)
  fluid_shape_tilt:              # the true fluid's shape: plant.yaml's true_points factors times 1 + tilt*s, s from -1 (lowest H) to +1 (highest)
    dist: uniform
    low: -0.05
    high: 0.05
    unit: '-'
    source: chosen here (the data sheet's points sit 0.85-1.05x Carlson's fit; another batch's shape within a quarter of that spread)
  hall_offset_t:                 # Hall zero offset before the calibration's zeroing
    dist: uniform
    low: -2.0e-3
    high: 2.0e-3
    unit: T
    source: chosen here (plant.yaml ships -0.8 to 1.5 mT)
  hall_noise_std_t:              # white noise per Hall reading
    dist: loguniform
    low: 1.0e-4
    high: 4.0e-4
    unit: T
    source: chosen here (plant.yaml's 2e-4 T from A1301 figures, x0.5 to x2)
  load_cell_stiffness_factor:    # load-cell torsional stiffness / plant.yaml's (the blocked-output spring)
    dist: loguniform
    low: 0.4
    high: 1.2
    unit: '-'
    source: chosen here (plant.yaml's S-beam figure is approximate, and its mounting can only make it softer)
  blocked_damping_ratio:         # modal damping of the outputs held on their load cells
    dist: loguniform
    low: 0.01
    high: 0.1
    unit: '-'
    source: chosen here (bolted steel 2-5 %, rod ends and brackets more; plant.yaml ships 0.03)
  amp_bandwidth_hz:              # current-loop bandwidth of every clutch's amplifier
    dist: loguniform
    low: 200.0
    high: 1000.0
    unit: Hz
    source: chosen here (plant.yaml ships 500 Hz)
  motor_speed_factor:            # input motor speed / plant.yaml's (arm 20 rad/s, bench its own)
    dist: uniform
    low: 0.5
    high: 1.5
    unit: '-'
    source: chosen here
  noise_floor_nm:                # broadband load-cell noise, in quadrature with the chain's own; the same N*m on the bench's (an extrapolation: inferred on the arm)
    dist: uniform
    low: 0.0
    high: 0.222
    unit: N*m
    source: inferred from the paper's table, not sourced (issue 24 - sqrt(0.2243^2 - 0.032^2) = 0.222, sqrt(0.2365^2 - 0.087^2) = 0.220 N*m)
