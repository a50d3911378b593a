"""Loading config/controller.yaml (validated) and config/pid_gains.yaml.

controller.yaml has one section per plant (``arm``: the 2-DOF arm's clutches, ``bench``: the 75 N*m
1-DOF bench), each with ``adaptive``, ``pid``, ``prefilter`` and (arm only) ``allocator``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..config import ConfigError, Section, config_path, load_section
from .adaptive import AdaptiveParams, RobustParams
from .allocator import AllocatorParams
from .pid import PidGains, PidSettings
from .prefilter import PrefilterParams
from .supervisor import SupervisorParams

PLANTS = ('arm', 'bench')


@dataclass(frozen=True)
class ControllerParams:
    plant: str
    adaptive: AdaptiveParams
    pid: PidSettings
    prefilter: PrefilterParams
    allocator: AllocatorParams | None
    supervisor: SupervisorParams | None = None


def _floats(sec: Section, key: str, n: int | None = None) -> tuple:
    raw = sec.raw(key)
    if not isinstance(raw, list):
        raise sec.error(key, f'must be a list of numbers, got {raw!r}')
    out = []
    for i, v in enumerate(raw):
        if (isinstance(v, bool) or not isinstance(v, (int, float)) or v != v
                or v in (float('inf'), float('-inf'))):
            raise sec.error(f'{key}[{i}]', f'must be a finite number, got {v!r}')
        out.append(float(v))
    if n is not None and len(out) != n:
        raise sec.error(key, f'needs {n} values, got {len(out)}')
    return tuple(out)


def _adaptive(sec: Section) -> AdaptiveParams:
    m = sec.integer('m', ge=0)
    rob = sec.section('robust')
    sign = sec.raw('theta_sign')
    sign = {1: '+1', -1: '-1', '+1': '+1', '-1': '-1', 'step': 'step'}.get(sign, None)
    if sign is None:
        raise sec.error('theta_sign', f"must be +1, -1 or 'step', got {sec.raw('theta_sign')!r}")
    v_min = rob.nonneg('v_hat_min_a_s_t')
    v_max = rob.positive('v_hat_max_a_s_t')
    if v_max <= v_min:
        raise rob.error('v_hat_max_a_s_t', 'must exceed v_hat_min_a_s_t')
    robust = RobustParams(enabled=rob.boolean('enabled'), projection=rob.boolean('projection'),
                          v_hat_min=v_min, v_hat_max=v_max,
                          alpha_abs_max=_floats(rob, 'alpha_abs_max', m + 1),
                          sigma_per_s=rob.nonneg('sigma_per_s'),
                          deadzone_nm=rob.nonneg('deadzone_nm'))
    v0 = sec.positive('v_hat0_a_s_t')
    if robust.projection and not (v_min <= v0 <= v_max):
        raise sec.error('v_hat0_a_s_t',
                        f'must lie inside the projection bounds [{v_min:g}, {v_max:g}]')
    return AdaptiveParams(
        a_per_s=sec.positive('a_per_s'), nu=sec.nonneg('nu'), kappa=sec.nonneg('kappa'), m=m,
        v_hat0=v0, alpha0=_floats(sec, 'alpha0', m + 1), theta_sign=sign,
        probe_current_a=sec.positive('probe_current_a'), probe_s=sec.positive('probe_s'),
        dtau_db_floor_frac=sec.positive('dtau_db_floor_frac'),
        omega_dot_filter_hz=sec.positive('omega_dot_filter_hz'),
        current_min_a=sec.number('current_min_a'),
        saturation_adaptation=sec.choice('saturation_adaptation', ('freeze', 'directional')),
        robust=robust)


def _pid(sec: Section, adaptive: AdaptiveParams) -> PidSettings:
    return PidSettings(derivative_filter_hz=sec.positive('derivative_filter_hz'),
                       feedforward=sec.boolean('feedforward'),
                       ff_v_hat=adaptive.v_hat0, ff_alpha=adaptive.alpha0,
                       dtau_db_floor_frac=adaptive.dtau_db_floor_frac,
                       current_min_a=adaptive.current_min_a)


def _prefilter(sec: Section) -> PrefilterParams:
    return PrefilterParams(max_smooth_accel_nm_s2=sec.positive('max_smooth_accel_nm_s2'),
                           min_step_nm=sec.nonneg('min_step_nm'),
                           step_transition_s=sec.positive('step_transition_s'))


def _allocator(sec: Section) -> AllocatorParams:
    return AllocatorParams(joint1_floor_nm=sec.nonneg('joint1_floor_nm'),
                           joint1_bias_nm=sec.positive('joint1_bias_nm'),
                           joint2_floor_nm=sec.nonneg('joint2_floor_nm'))


def _supervisor(sec: Section) -> SupervisorParams:
    return SupervisorParams(capacity_margin=sec.nonneg('capacity_margin'),
                            oscillation_band_hz=sec.positive('oscillation_band_hz'),
                            oscillation_window_s=sec.positive('oscillation_window_s'),
                            oscillation_rms_nm=sec.positive('oscillation_rms_nm'))


def load_controller_params(path=None, plant: str = 'arm',
                           section: str | None = None) -> ControllerParams:
    """Validated controller parameters for ``plant`` ('arm' or 'bench') from controller.yaml:
    its section ``section`` (default: the plant's name; e.g. 'bench_250hz', the gains of the
    bench controlled at 250 Hz)."""
    if plant not in PLANTS:
        raise ValueError(f'plant: must be one of {PLANTS}, got {plant!r}')
    top = load_section(path or config_path('controller.yaml'))
    section = section or plant
    if not top.has(section):
        raise ConfigError(f'{top.source}: {section}: no such controller section '
                          f'(has {", ".join(top.keys())})')
    sec = top.section(section)
    try:
        adaptive = _adaptive(sec.section('adaptive'))
    except ValueError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f'{top.source}: {section}.{exc}') from exc
    return ControllerParams(plant=plant, adaptive=adaptive, pid=_pid(sec.section('pid'), adaptive),
                            prefilter=_prefilter(sec.section('prefilter')),
                            allocator=_allocator(sec.section('allocator'))
                            if plant == 'arm' else None,
                            supervisor=_supervisor(sec.section('supervisor'))
                            if plant == 'arm' and sec.has('supervisor') else None)


def load_pid_gains(scenario: str, path=None) -> PidGains:
    """The tuned PID gains of a scenario from config/pid_gains.yaml (written by
    mr_arm tune-pid)."""
    p = Path(path) if path else config_path('pid_gains.yaml')
    top = load_section(p)
    if not top.has(scenario):
        raise ConfigError(f'{p}: {scenario}: no tuned PID gains for this scenario '
                          f'(run `mr_arm tune-pid --scenario {scenario}`)')
    sec = top.section(scenario)
    return PidGains(sec.nonneg('kp_a_per_nm'), sec.nonneg('ki_a_per_nm_s'),
                    sec.nonneg('kd_a_s_per_nm'))
