"""The 1-DOF bench of the paper (section V): one 75 N*m clutch, output blocked against a
load cell, 250 Hz. Same API as ArmPlant, with 1 clutch and 1 joint (always 'blocked'): the
output inertia (bench.output_inertia_kg_m2) rings on the load cell (model/mount.py)."""
from __future__ import annotations

import numpy as np

from .plant import PlantBase


class BenchPlant(PlantBase):
    """``BenchPlant(params.bench, n=1, seed=0)``; ``step(current_cmd_a (n,1))``; lane groups
    as ArmPlant's (``params`` and ``seed`` sequences), sharing the output inertia."""

    _modes = ('blocked',)

    def __init__(self, params, n: int = 1, seed=0, mode: str = 'blocked'):
        groups = self._groups(params, n, seed)
        self.params = groups[0][0]
        inertia = self._shared(groups, 'output_inertia_kg_m2', lambda p: p.output_inertia_kg_m2)
        self._setup(groups, lambda p: [p.clutch], [0], [1.0], [0.0], [0.0], np.zeros(18), mode,
                    lambda q: np.array([[inertia]]))
