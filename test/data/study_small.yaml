# A small study for the tests (test_study.py, test_study_dask.py): the 250 Hz bench only, 5 s runs,
# a 4-set tuner; the values' ranges as config/study.yaml's.
scenarios: [1dof_multisine_250hz]
duration_s: 5.0
tuning: {batch: 4, rounds: 1}
values:
  fluid_tau_scale: {dist: uniform, low: 0.92, high: 1.08, unit: '-', source: as config/study.yaml}
  fluid_b_scale: {dist: uniform, low: 0.97, high: 1.03, unit: '-', source: as config/study.yaml}
  fluid_shape_tilt: {dist: uniform, low: -0.05, high: 0.05, unit: '-', source: as config/study.yaml}
  hall_offset_t: {dist: uniform, low: -2.0e-3, high: 2.0e-3, unit: T, source: as config/study.yaml}
  hall_noise_std_t: {dist: loguniform, low: 1.0e-4, high: 4.0e-4, unit: T, source: as config/study.yaml}
  load_cell_stiffness_factor: {dist: loguniform, low: 0.4, high: 1.2, unit: '-', source: as config/study.yaml}
  blocked_damping_ratio: {dist: loguniform, low: 0.01, high: 0.1, unit: '-', source: as config/study.yaml}
  amp_bandwidth_hz: {dist: loguniform, low: 200.0, high: 1000.0, unit: Hz, source: as config/study.yaml}
  motor_speed_factor: {dist: uniform, low: 0.5, high: 1.5, unit: '-', source: as config/study.yaml}
  noise_floor_nm: {dist: uniform, low: 0.0, high: 0.222, unit: N*m, source: as config/study.yaml}
