"""Plant configuration: derived values, and bad files refused with the key named."""
import math

import numpy as np
import pytest
import yaml

from mr_actuator_ros.config import ConfigError, config_path
from mr_actuator_ros.model import CLUTCHES, FluidCurve, fluid_eval, load_plant_params


@pytest.fixture(scope='module')
def raw():
    return yaml.safe_load(config_path('plant.yaml').read_text())


def write(tmp_path, data):
    p = tmp_path / 'plant.yaml'
    p.write_text(yaml.safe_dump(data))
    return p


def test_default_loads_with_design_figures():
    p = load_plant_params()
    assert [c.name for c in p.arm.clutches] == list(CLUTCHES)
    for c in p.arm.clutches[:2]:
        assert 10.0 < c.capacity_nm < 20.0
    assert 5.0 < p.arm.clutches[2].capacity_nm <= p.arm.clutches[0].capacity_nm * 1.1
    assert 72.0 < p.bench.clutch.capacity_nm < 78.0
    assert p.arm.dt_s == 1e-3 and p.bench.dt_s == pytest.approx(1e-3)
    c = p.arm.clutches[0]
    # eq. 5 factors from the geometry
    assert c.p1_m3 == pytest.approx(4 * c.n_disks * math.pi *
                                    (c.r_outer_m ** 3 - c.r_inner_m ** 3) / 3)
    assert c.p2_nm_s == pytest.approx(c.n_disks * math.pi * c.viscosity_pa_s *
                                      (c.r_outer_m ** 4 - c.r_inner_m ** 4) / c.gap_m)
    assert c.alpha_eff < 0


def test_true_fluid_differs_from_datasheet_in_shape():
    """The true fluid passes through the data sheet's measured points (plant.yaml
    fluid.true_points) that Carlson's fit -- the controllers' curve -- misses: its ratio to the
    fit changes with B (softer at low field, stronger near saturation), which no scale fixes."""
    from mr_actuator_ros.model.fluid import carlson_b_t
    p = load_plant_params()
    b = np.linspace(0.1, 0.9, 17)
    for c in p.arm.clutches + (p.bench.clutch,):
        ratio = c.fluid_true.tau_y(b) / c.fluid_datasheet.tau_y(b)
        assert ratio.max() - ratio.min() > 0.1, c.name
        assert ratio[0] < 0.9 and ratio[-1] > 1.0 and 0.8 < ratio.min() and ratio.max() < 1.12
    c = p.bench.clutch
    shaped = FluidCurve(c.fluid_true.volume_fraction, c.fluid_true.carlson_c,
                        shape=c.fluid_true.shape)
    for h, tau in zip((18e3, 46e3, 80e3), (4.6e3, 13.8e3, 23.5e3)):
        assert shaped.tau_y(float(carlson_b_t(h, 0.32))) == pytest.approx(tau, rel=2e-3)


def test_fluid_shape_refused_when_not_monotone():
    with pytest.raises(ValueError, match='decrease'):
        FluidCurve(0.32, 1.0, shape=((1e4, 2e4), (1.0, 0.3)))
    with pytest.raises(ValueError, match='ascending'):
        FluidCurve(0.32, 1.0, shape=((2e4, 1e4), (1.0, 1.0)))


def test_fluid_curve_carlson_and_table():
    f = FluidCurve(0.32, 1.0)
    # Carlson at H = 80 kA/m: B = 0.451 T, tau = 22.4 kPa (MRF-132DG data sheet 23.5 kPa)
    assert f.tau_y(0.451) == pytest.approx(22.4e3, rel=0.01)
    assert f.tau_y(0.0) == 0.0
    assert f.tau_y(-0.5) == f.tau_y(0.5)
    b, tau, dtau = f.table()
    assert np.all(np.diff(tau) >= 0) and np.all(dtau >= 0)
    # derivative consistent with the curve
    num = (f.tau_y(0.6 + 1e-4) - f.tau_y(0.6 - 1e-4)) / 2e-4
    assert f.dtau_db(0.6) == pytest.approx(num, rel=0.01)
    t, d = fluid_eval(0.6, b, tau, dtau)
    assert t == pytest.approx(f.tau_y(0.6)) and d == pytest.approx(f.dtau_db(0.6))
    assert f.scaled(1.1).tau_y(0.6) == pytest.approx(1.1 * f.tau_y(0.6))


def _edited(raw: dict, path: tuple, value):
    """A deep copy of the plant config with the key at ``path`` set to ``value``
    (None: removed)."""
    import copy
    data = copy.deepcopy(raw)
    node = data
    for k in path[:-1]:
        node = node[k]
    if value is None:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


@pytest.mark.parametrize('path, value, key', [
    (('clutches', 'joint1_pos', 'r_outer_m'), None, 'clutches.joint1_pos.r_outer_m'),
    (('clutches', 'joint2', 'gap_m'), -0.001, 'clutches.joint2.gap_m'),
    (('arm', 'dt_s'), float('nan'), 'arm.dt_s'),
    (('magnetics', 'arm', 'ms_a_m'), float('nan'), 'magnetics.arm.ms_a_m'),
    (('fluid', 'viscosity_pa_s'), None, 'fluid.viscosity_pa_s'),
    (('arm', 'links', 'length_m'), [0.3, -0.25], 'arm.links.length_m.1'),
    (('sensors', 'hall', 'noise_std_t'), -1e-4, 'sensors.hall.noise_std_t'),
    (('clutches', 'bench', 'current_limit_a'), 'three', 'clutches.bench.current_limit_a'),
    (('magnetics', 'arm', 'demag_factor'), 0.0, 'magnetics.arm.demag_factor'),
    (('clutches', 'joint1_neg', 'r_inner_m'), 0.05, 'clutches.joint1_neg.r_inner_m'),
])
def test_bad_file_refused_naming_key(tmp_path, raw, path, value, key):
    with pytest.raises(ConfigError) as exc:
        load_plant_params(write(tmp_path, _edited(raw, path, value)))
    assert key in str(exc.value)
    assert 'plant.yaml' in str(exc.value)


def test_every_config_value_has_a_comment():
    """Style contract: every value line in plant.yaml carries a unit/source comment."""
    for n, line in enumerate(config_path('plant.yaml').read_text().splitlines(), 1):
        s = line.strip()
        if not s or s.startswith('#') or s.endswith(':') or s.split('#')[0].strip().endswith(':'):
            continue
        assert '#' in s, f'plant.yaml line {n} has no comment: {s}'


@pytest.mark.parametrize('path, bad, expect', [
    (('sensors', 'load_cell', 'axial_stiffness_n_m'), None, 'axial_stiffness_n_m'),
    (('sensors', 'load_cell', 'axial_stiffness_n_m'), -1.0, 'axial_stiffness_n_m'),
    (('arm', 'blocked_damping_ratio'), 1.5, 'arm.blocked_damping_ratio'),
    (('bench', 'output_inertia_kg_m2'), float('nan'), 'bench.output_inertia_kg_m2'),
])
def test_blocked_mount_keys_validated(tmp_path, raw, path, bad, expect):
    with pytest.raises(ConfigError, match=expect.replace('.', r'\.')):
        load_plant_params(write(tmp_path, _edited(raw, path, bad)))


def test_load_cell_torsional_stiffness_is_k_lc_lever_squared(raw):
    p = load_plant_params()
    k_lc = raw['sensors']['load_cell']['axial_stiffness_n_m']
    assert p.arm.load_cell.stiffness_nm_rad == pytest.approx(
        k_lc * raw['arm']['load_cell_lever_m'] ** 2)
    assert p.bench.load_cell.stiffness_nm_rad == pytest.approx(
        k_lc * raw['bench']['load_cell_lever_m'] ** 2)
