"""Sensor spreads measured from a plant at rest (0 A): what a drawn or profiled noise value
does to the readings."""
import numpy as np


def spread_at_rest(plant, steps: int = 3000) -> dict:
    """Std over ``steps`` samples at 0 A of each Hall reading (T) and load cell (N*m)."""
    field, load = [], []
    zero = np.zeros((plant.n, plant.nc))
    for _ in range(steps):
        plant.step(zero)
        m = plant.measure()
        field.append(m.field_t[0].copy())
        load.append(m.load_cell_nm[0].copy())
    return {'field_t': np.std(field, axis=0), 'load_cell_nm': np.std(load, axis=0)}
