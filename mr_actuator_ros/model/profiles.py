"""Plant profiles (config/plant_profiles.yaml): named changes to the shipped plant, e.g.
``paper_rig``, the plant plus the load-cell noise floor inferred from the paper's table."""
from __future__ import annotations

import dataclasses
import math

from ..config import ConfigError, config_path, load_section

KEYS = ('description', 'load_cell_noise_floor_nm_inferred')


def with_load_cell_noise_floor(pp, floor_nm: float):
    """PlantParams whose load cells (arm and bench) read a broadband noise of std ``floor_nm``
    (N*m) on top of their own, in quadrature."""
    if not (math.isfinite(floor_nm) and floor_nm >= 0):
        raise ValueError(f'load-cell noise floor: must be >= 0 N*m, got {floor_nm!r}')

    def lc(x):
        return dataclasses.replace(x, noise_std_nm=math.hypot(x.noise_std_nm, floor_nm))
    return dataclasses.replace(pp, arm=dataclasses.replace(pp.arm, load_cell=lc(pp.arm.load_cell)),
                               bench=dataclasses.replace(pp.bench,
                                                         load_cell=lc(pp.bench.load_cell)))


def with_mount(pp, *, stiffness_factor: float = 1.0, damping_ratio: float | None = None,
               plants=('arm', 'bench')):
    """PlantParams whose outputs sit on load cells ``stiffness_factor`` times as stiff, with the
    held modes' damping ratio ``damping_ratio`` (default: kept), on ``plants``."""
    changes = {}
    for name in plants:
        p = getattr(pp, name)
        lc = dataclasses.replace(p.load_cell,
                                 stiffness_nm_rad=p.load_cell.stiffness_nm_rad * stiffness_factor)
        changes[name] = dataclasses.replace(
            p, load_cell=lc, blocked_damping_ratio=damping_ratio or p.blocked_damping_ratio)
    return dataclasses.replace(pp, **changes)


def load_plant_profile(name: str, path=None) -> dict:
    """The profile ``name``: {'description': str, 'load_cell_noise_floor_nm_inferred': float}."""
    path = config_path('plant_profiles.yaml') if path is None else path
    top = load_section(path)
    if not top.has(name):
        raise ConfigError(f'{path}: no plant profile {name!r} (known: {", ".join(top.keys())})')
    sec = top.section(name)
    unknown = set(sec.keys()) - set(KEYS)
    if unknown:
        raise sec.error(sorted(unknown)[0], f'unknown key (known: {", ".join(KEYS)})')
    return {'name': name, 'description': str(sec.raw('description', '')),
            'load_cell_noise_floor_nm_inferred': sec.nonneg('load_cell_noise_floor_nm_inferred',
                                                            0.0)}


def apply_plant_profile(pp, profile: dict):
    """PlantParams with ``profile`` (of :func:`load_plant_profile`) applied."""
    out = with_load_cell_noise_floor(pp, profile['load_cell_noise_floor_nm_inferred'])
    return dataclasses.replace(out, source=f'{pp.source} + profile {profile["name"]}')


def profile_names(path=None) -> list:
    return list(load_section(config_path('plant_profiles.yaml') if path is None else path).keys())
