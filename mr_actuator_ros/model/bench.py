"""The 1-DOF bench of the paper (section V): one 75 N*m clutch, output blocked against a
load cell, 250 Hz. Same API as ArmPlant, with 1 clutch and 1 joint (always 'blocked'): the
output inertia (bench.output_inertia_kg_m2) rings on the load cell (model/mount.py)."""
from __future__ import annotations

import numpy as np

from .plant import PlantBase


class BenchPlant(PlantBase):
    """``BenchPlant(params.bench, n=1, seed=0)``; ``step(current_cmd_a (n,1))``."""

    _modes = ('blocked',)

    def __init__(self, params, n: int = 1, seed=0, mode: str = 'blocked'):
        self.params = params
        self._setup([params.clutch], params.hall, params.load_cell, [0], [1.0], [0.0], [0.0],
                    np.zeros(18), n, seed, mode, params.dt_s, params.substeps,
                    params.motor_speed_rad_s,
                    lambda q: np.array([[params.output_inertia_kg_m2]]),
                    params.blocked_damping_ratio)
