"""The paper's experiments as scenarios (config/scenarios.yaml), validated: configuration that
the experiments and the analysis both read (the trajectories are built by control.trajectories)."""
from __future__ import annotations

from dataclasses import dataclass

from .config import ConfigError, config_path, load_section
from .control import trajectories
from .control.impedance import JointImpedance

PLANTS = ('arm', 'bench')
PLANT_MODES = ('blocked', 'free')   # the arm's outputs on their load cells, or moving


@dataclass(frozen=True)
class Scenario:
    name: str
    plant: str                 # 'arm' or 'bench'
    rate_hz: float
    duration_s: float
    settle_s: float
    reference: object          # joint-1 (arm) or clutch (bench) torque trajectory, N*m
    joint2_reference: object   # arm only (None on the bench)
    delay_samples: int = 1     # commands computed from the sample at t_k act from t_(k+d)
    reference_lead_s: float = 0.0  # the controller sees the reference at t_k + this (s)
    log_rate_hz: float = 0.0   # the data's rate (every rate/log_rate-th sample); 0 = rate_hz
    controller_section: str = ''   # controller.yaml section of the gains; '' = the plant's
    plant_mode: str = 'blocked'    # arm: 'blocked' (the paper's experiments) or 'free' (it moves)

    @property
    def dt_s(self) -> float:
        """The control (and plant sample) period, s."""
        return 1.0 / self.rate_hz

    @property
    def log_every(self) -> int:
        """Samples per logged sample (the RMSE is computed on the logged data)."""
        return 1 if not self.log_rate_hz else int(round(self.rate_hz / self.log_rate_hz))

    @property
    def amplitude_nm(self) -> float:
        return float(getattr(self.reference, 'amplitude_nm', 0.0))


def _reference(sec, plant_mode: str):
    """A reference: a trajectory of time, or (``type: impedance``, a free arm only) a joint
    impedance law of the joint's own state (control/impedance.py)."""
    if sec.raw('type', '') != 'impedance':
        return trajectories.from_config(sec)
    if plant_mode != 'free':
        raise sec.error('type', 'impedance: a law of the joint\'s motion, for plant_mode: free')
    try:
        return JointImpedance(sec.nonneg('stiffness_nm_rad'), sec.nonneg('damping_nm_s_rad'),
                              sec.number('center_rad'), sec.nonneg('amplitude_rad'),
                              sec.positive('frequency_hz'))
    except ValueError as exc:
        raise sec.error('type', str(exc)) from None


def is_impedance(reference) -> bool:
    """A reference that reads the joint's state (not a trajectory of time alone)."""
    return isinstance(reference, JointImpedance)


def load_scenarios(path=None) -> dict[str, Scenario]:
    """All scenarios of scenarios.yaml, by name."""
    top = load_section(path or config_path('scenarios.yaml'))
    out = {}
    for name in top.keys():
        sec = top.section(name)
        plant = sec.choice('plant', PLANTS)
        dur = sec.positive('duration_s')
        settle = sec.nonneg('settle_s')
        if settle >= dur:
            raise sec.error('settle_s', f'must be < duration_s ({dur:g} s), got {settle:g}')
        mode = sec.choice('plant_mode', PLANT_MODES) if sec.has('plant_mode') else 'blocked'
        if mode != 'blocked' and plant != 'arm':
            raise sec.error('plant_mode', f'only the arm has a free mode, got {mode!r} on the '
                                          f'{plant}')
        ref = _reference(sec.section('reference'), mode)
        j2 = None
        if plant == 'arm':
            j2 = (_reference(sec.section('joint2_reference'), mode)
                  if sec.has('joint2_reference') else trajectories.Constant(0.0))
        rate = sec.positive('rate_hz')
        log_rate = sec.positive('log_rate_hz') if sec.has('log_rate_hz') else rate
        every = rate / log_rate
        if log_rate > rate or abs(every - round(every)) > 1e-9:
            raise sec.error('log_rate_hz', f'must divide rate_hz ({rate:g} Hz), got {log_rate:g}')
        ctl = str(sec.raw('controller', plant))
        out[name] = Scenario(name, plant, rate, dur, settle, ref, j2,
                             sec.integer('delay_samples', ge=0), log_rate_hz=log_rate,
                             controller_section=ctl, plant_mode=mode)
    return out


def get_scenario(name: str, path=None) -> Scenario:
    scen = load_scenarios(path)
    if name not in scen:
        raise ConfigError(f'unknown scenario {name!r}; known: {", ".join(sorted(scen))}')
    return scen[name]
