"""Plant parameters: loaded from config/plant.yaml and validated (mr_actuator_ros.config).

``load_plant_params(path=None) -> PlantParams`` with ``.arm: ArmParams`` and
``.bench: BenchParams``. A missing key, a NaN, a negative length ... is a ConfigError naming
``file: dotted.key: problem``. Derived values (p1, p2 of eq. 5, lambda of eq. 2, the effective
JA alpha, the clutch capacity) are computed here, once.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from ..config import ConfigError, Section, config_path, load_section
from .clutch import CLUTCHES, p1_m3, p2_nm_s
from .fluid import FluidCurve, shape_through_points
from .hysteresis import anhysteretic_b_t, eddy_lambda


@dataclass(frozen=True)
class ClutchParams:
    """One MR clutch: geometry (eq. 5), magnetic circuit (eq. 1-2, JA), amplifier, fluids, Hall."""
    name: str
    n_disks: int
    r_outer_m: float
    r_inner_m: float
    gap_m: float
    viscosity_pa_s: float
    n_turns: int
    path_length_m: float
    current_limit_a: float
    amp_bandwidth_hz: float
    ms_a_m: float           # JA effective saturation magnetisation, A/m
    a_a_m: float            # JA anhysteretic shape, A/m
    k_a_m: float            # JA pinning, A/m
    c_rev: float            # JA reversibility, -
    alpha_eff: float        # JA coupling incl. the gaps' demagnetising factor (< 0), -
    lambda_eq2: float       # eq. 2 lambda, A*s/(m*T)
    smooth_slip_rad_s: float
    hall_offset_t: float
    fluid_true: FluidCurve
    fluid_datasheet: FluidCurve
    p1_m3: float
    p2_nm_s: float

    @property
    def h_per_a(self) -> float:
        """Applied field per ampere, N/l_path (eq. 1, Ampere), A/m per A."""
        return self.n_turns / self.path_length_m

    @property
    def b_sat_t(self) -> float:
        """Gap flux density at the current limit on the anhysteretic curve (loop tip), T."""
        return float(anhysteretic_b_t(self.h_per_a * self.current_limit_a, self.ms_a_m,
                                      self.a_a_m, self.alpha_eff))

    @property
    def capacity_nm(self) -> float:
        """Yield torque at the current limit with the TRUE fluid, p1*tau_y(B_sat), N*m."""
        return self.p1_m3 * float(self.fluid_true.tau_y(self.b_sat_t))

    @property
    def capacity_datasheet_nm(self) -> float:
        """Yield torque at the current limit with the datasheet fluid, N*m (what a user would
        compute)."""
        return self.p1_m3 * float(self.fluid_datasheet.tau_y(self.b_sat_t))


@dataclass(frozen=True)
class HallParams:
    noise_std_t: float
    quantum_t: float


@dataclass(frozen=True)
class LoadCellParams:
    """A load cell on a lever: torque noise std and quantum, N*m; its torsional stiffness about
    the joint k_t = k_lc * lever^2 (N*m/rad), the spring that holds the output in blocked mode."""
    noise_std_nm: float
    quantum_nm: float
    stiffness_nm_rad: float = math.inf


@dataclass(frozen=True)
class ArmParams:
    """The 2-DOF arm (paper section V): clutches in CLUTCHES order, links, motor, spring."""
    clutches: tuple
    hall: HallParams
    load_cell: LoadCellParams
    dt_s: float
    substep_s: float
    motor_speed_rad_s: float
    spring_torque_nm: float
    initial_joint_pos_rad: tuple
    length_m: tuple
    com_m: tuple
    mass_kg: tuple
    inertia_kg_m2: tuple
    actuator_inertia_kg_m2: tuple
    joint_damping_nm_s: tuple
    gravity_m_s2: float
    joint_limits_rad: tuple
    limit_stiffness_nm_rad: float
    limit_damping_nm_s: float
    blocked_damping_ratio: float = 0.03   # modal damping ratio of the output-on-load-cell modes, -

    @property
    def substeps(self) -> int:
        """Internal substeps per sample: ceil(dt / substep_s)."""
        return max(1, int(math.ceil(self.dt_s / self.substep_s - 1e-9)))


@dataclass(frozen=True)
class BenchParams:
    """The 1-DOF bench: one 75 N*m clutch, output blocked against a load cell, 250 Hz."""
    clutch: ClutchParams
    hall: HallParams
    load_cell: LoadCellParams
    dt_s: float
    substep_s: float
    motor_speed_rad_s: float
    output_inertia_kg_m2: float = 4.0e-3  # clutch output + lever about the axis, kg*m^2
    blocked_damping_ratio: float = 0.03   # damping ratio of the output-on-load-cell mode, -

    @property
    def substeps(self) -> int:
        return max(1, int(math.ceil(self.dt_s / self.substep_s - 1e-9)))


@dataclass(frozen=True)
class PlantParams:
    arm: ArmParams
    bench: BenchParams
    source: str = ''
    # fluid.held_out of plant.yaml: {'name', 'tau_scale', 'b_scale'}, a fluid no calibration saw
    fluid_held_out: dict = dataclasses.field(default_factory=lambda: {
        'name': 'none', 'tau_scale': 1.0, 'b_scale': 1.0})


def _vector(sec: Section, key: str, n: int, *, positive=False, nonneg=False) -> tuple:
    raw = sec.raw(key)
    if not isinstance(raw, (list, tuple)) or len(raw) != n:
        raise sec.error(key, f'must be a list of {n} numbers, got {raw!r}')
    sub = Section({str(i): v for i, v in enumerate(raw)}, sec._key(key), sec.source)
    out = []
    for i in range(n):
        if positive:
            out.append(sub.positive(str(i)))
        elif nonneg:
            out.append(sub.nonneg(str(i)))
        else:
            out.append(sub.number(str(i)))
    return tuple(out)


def _fluids(top: Section):
    """(the controllers' curve: Carlson's fit of the data-sheet fluid, the true fluid's shape:
    Carlson's fit through the data sheet's measured points, viscosity Pa*s)."""
    f = top.section('fluid')
    phi = f.number('volume_fraction', gt=0.0, lt=1.0)
    cc = f.positive('carlson_c')
    eta = f.positive('viscosity_pa_s')
    name = str(f.raw('name', 'fluid'))
    datasheet = FluidCurve(phi, cc, name=f'{name} datasheet (Carlson fit)')
    if not f.has('true_points'):            # an older plant file: the true fluid is the fit
        return datasheet, None, eta
    tp = f.section('true_points')
    h, tau = tp.raw('h_a_m'), tp.raw('tau_pa')
    if not (isinstance(h, list) and isinstance(tau, list) and len(h) == len(tau) >= 1):
        raise tp.error('tau_pa',
                       f'h_a_m and tau_pa must be lists of one length, got {h!r}, {tau!r}')
    try:
        shape = shape_through_points(phi, cc, [float(x) for x in h], [float(x) for x in tau])
        FluidCurve(phi, cc, shape=shape)
    except (TypeError, ValueError) as exc:
        raise tp.error('tau_pa', str(exc)) from None
    return datasheet, shape, eta


def _circuit(top: Section, name: str, where: Section, key: str):
    mags = top.section('magnetics')
    if not mags.has(name):
        raise where.error(key, f'unknown circuit {name!r} (magnetics has {mags.keys()})')
    m = mags.section(name)
    alpha = m.number('alpha_material') - m.nonneg('demag_factor')
    if not alpha < 0.0:
        raise m.error('demag_factor', f'alpha_material - demag_factor must be < 0 (a gapped '
                      f'circuit), got {alpha:g}')
    c = m.number('c', ge=0.0, lt=1.0)
    lam = eddy_lambda(m.positive('conductivity_s_m'), m.positive('eddy_thickness_m'))
    return dict(ms_a_m=m.positive('ms_a_m'), a_a_m=m.positive('a_a_m'), k_a_m=m.positive('k_a_m'),
                c_rev=c, alpha_eff=alpha, lambda_eq2=lam)


def _clutch(top: Section, name: str, datasheet: FluidCurve, shape, eta: float,
            smooth_slip: float) -> ClutchParams:
    cs = top.section('clutches').section(name)
    circ = _circuit(top, str(cs.raw('circuit')), cs, 'circuit')
    n_disks = cs.integer('n_disks', ge=1)
    r2 = cs.positive('r_outer_m')
    r1 = cs.nonneg('r_inner_m')
    if not r1 < r2:
        raise cs.error('r_inner_m', f'must be < r_outer_m ({r2:g}), got {r1:g}')
    gap = cs.positive('gap_m')
    fe = cs.section('fluid_error')
    fluid_true = datasheet.perturbed(fe.positive('tau_scale'), fe.positive('b_scale'), shape)
    fluid_true.name = f'{name} true fluid'
    return ClutchParams(
        name=name, n_disks=n_disks, r_outer_m=r2, r_inner_m=r1, gap_m=gap, viscosity_pa_s=eta,
        n_turns=cs.integer('n_turns', ge=1), path_length_m=cs.positive('path_length_m'),
        current_limit_a=cs.positive('current_limit_a'),
        amp_bandwidth_hz=cs.positive('amp_bandwidth_hz'),
        smooth_slip_rad_s=smooth_slip, hall_offset_t=cs.number('hall_offset_t'),
        fluid_true=fluid_true, fluid_datasheet=datasheet,
        p1_m3=p1_m3(n_disks, r2, r1), p2_nm_s=p2_nm_s(n_disks, r2, r1, gap, eta), **circ)


def _load_cell(top: Section, lever_sec: Section) -> LoadCellParams:
    lc = top.section('sensors').section('load_cell')
    fs_n = lc.positive('full_scale_n')
    frac = lc.nonneg('noise_fraction_fs')
    bits = lc.integer('adc_bits', ge=1)
    k_lc = lc.positive('axial_stiffness_n_m')
    lever = lever_sec.positive('load_cell_lever_m')
    fs_nm = fs_n * lever
    return LoadCellParams(noise_std_nm=frac * fs_nm, quantum_nm=2.0 * fs_nm / 2 ** bits,
                          stiffness_nm_rad=k_lc * lever * lever)


def _hall(top: Section) -> HallParams:
    h = top.section('sensors').section('hall')
    return HallParams(noise_std_t=h.nonneg('noise_std_t'), quantum_t=h.nonneg('quantum_t'))


def load_plant_params(path=None) -> PlantParams:
    """Load and validate the plant configuration (default: the shipped config/plant.yaml)."""
    path = config_path('plant.yaml') if path is None else path
    top = load_section(path)
    datasheet, shape, eta = _fluids(top)
    hall = _hall(top)

    a = top.section('arm')
    dt = a.positive('dt_s')
    sub = a.positive('substep_s')
    w0 = a.positive('smooth_slip_rad_s')
    clutches = tuple(_clutch(top, c, datasheet, shape, eta, w0) for c in CLUTCHES)
    links = a.section('links')
    lim_raw = a.raw('joint_limits_rad')
    if not isinstance(lim_raw, (list, tuple)) or len(lim_raw) != 2:
        raise a.error('joint_limits_rad', f'must be [[lo, hi], [lo, hi]], got {lim_raw!r}')
    lims = []
    lim_sec = Section({str(i): v for i, v in enumerate(lim_raw)}, a._key('joint_limits_rad'),
                      a.source)
    for i in range(2):
        lo, hi = _vector(lim_sec, str(i), 2)
        if not lo < hi:
            raise lim_sec.error(str(i), f'lower limit must be < upper, got [{lo:g}, {hi:g}]')
        lims.append((lo, hi))
    q0 = _vector(a, 'initial_joint_pos_rad', 2)
    for i in range(2):
        if not lims[i][0] <= q0[i] <= lims[i][1]:
            raise a.error('initial_joint_pos_rad',
                          f'joint {i + 1} start {q0[i]:g} outside its limits')
    com = _vector(links, 'com_m', 2, nonneg=True)
    length = _vector(links, 'length_m', 2, positive=True)
    arm = ArmParams(
        clutches=clutches, hall=hall, load_cell=_load_cell(top, a), dt_s=dt, substep_s=sub,
        motor_speed_rad_s=a.positive('motor_speed_rad_s'),
        spring_torque_nm=a.nonneg('spring_torque_nm'), initial_joint_pos_rad=q0,
        length_m=length, com_m=com,
        mass_kg=_vector(links, 'mass_kg', 2, positive=True),
        inertia_kg_m2=_vector(links, 'inertia_kg_m2', 2, nonneg=True),
        actuator_inertia_kg_m2=_vector(links, 'actuator_inertia_kg_m2', 2, nonneg=True),
        joint_damping_nm_s=_vector(links, 'joint_damping_nm_s', 2, nonneg=True),
        gravity_m_s2=a.nonneg('gravity_m_s2'), joint_limits_rad=tuple(lims),
        limit_stiffness_nm_rad=a.positive('limit_stiffness_nm_rad'),
        limit_damping_nm_s=a.nonneg('limit_damping_nm_s'),
        blocked_damping_ratio=a.number('blocked_damping_ratio', gt=0.0, lt=1.0))

    b = top.section('bench')
    bench = BenchParams(
        clutch=_clutch(top, 'bench', datasheet, shape, eta, b.positive('smooth_slip_rad_s')),
        hall=hall, load_cell=_load_cell(top, b), dt_s=b.positive('dt_s'),
        substep_s=b.positive('substep_s'), motor_speed_rad_s=b.positive('motor_speed_rad_s'),
        output_inertia_kg_m2=b.positive('output_inertia_kg_m2'),
        blocked_damping_ratio=b.number('blocked_damping_ratio', gt=0.0, lt=1.0))
    fl = top.section('fluid')
    held_out = {'name': 'none', 'tau_scale': 1.0, 'b_scale': 1.0}     # absent: the fluid itself
    if fl.has('held_out'):
        ho = fl.section('held_out')
        held_out = {'name': str(ho.raw('name', 'held out')), 'tau_scale': ho.positive('tau_scale'),
                    'b_scale': ho.positive('b_scale')}
    return PlantParams(arm=arm, bench=bench, source=str(path), fluid_held_out=held_out)


def replace(obj, **changes):
    """dataclasses.replace, re-exported for convenience (params are frozen)."""
    return dataclasses.replace(obj, **changes)


__all__ = ['ClutchParams', 'ArmParams', 'BenchParams', 'PlantParams', 'HallParams',
           'LoadCellParams', 'load_plant_params', 'ConfigError', 'replace']
