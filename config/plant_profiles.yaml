# Plant profiles (`mr_arm experiment --offline --paper-table --plant-profile NAME`): named
# changes to config/plant.yaml's plant, loaded and validated by
# mr_actuator_ros.model.profiles.load_plant_profile (an unknown profile or key is refused).
# `default` is plant.yaml as it is.
default:
  description: config/plant.yaml as shipped     # - ; no change
paper_rig:
  description: the shipped plant plus the broadband load-cell noise floor the paper's table implies
  # Inferred, not sourced: one frequency-independent term in quadrature with the simulation's
  # calibrated adaptive rows gives both of the paper's 2-DOF adaptive figures,
  # sqrt(0.2243^2 - 0.032^2) = 0.222 and sqrt(0.2365^2 - 0.087^2) = 0.220 N*m (issue 24); the
  # central value of the two. Its physical origin is a guess (PWM pick-up in the load-cell chain,
  # shaft-frequency torque ripple). Added in quadrature to both load cells' own noise: on the
  # bench's too, an extrapolation (the paper gives no bench RMSE).
  load_cell_noise_floor_nm_inferred: 0.221     # N*m ; inferred from the paper's table (see above)
