"""Deployments: the loop a scenario runs in, offline.

- ``paper``: the paper's platforms (dSPACE DS1103 for the 2-DOF arm, NI USB-6229 for the bench)
  sample, compute and write within one period: the scenarios' ``delay_samples`` (0) and the
  gains of config/controller.yaml and pid_gains.yaml's ``<scenario>`` entries.
- ``ros``: the package's ROS deployment (arm_sim -> DDS -> torque_controller -> DDS -> arm_sim).
  arm_sim integrates the plant over [t_k, t_(k+1)] at its tick at wall time t_(k+1), with the
  newest command, which the controller computed from the sample of t_k: in plant time, no
  actuation delay (``ROS_DELAY_SAMPLES`` = 0) while the answer arrives within the period, one
  sample when it misses the tick (gains are tuned for both, ``ROS_TUNING_DELAYS``). The
  controller, ticking on its own timer, sees the setpoint half a period after the sample on
  average (``ROS_REFERENCE_LEAD_PERIODS``); the adaptive gains the torque_controller node runs
  (config/torque_controller.yaml overrides of controller.yaml) and the PID gains tuned for that
  loop (pid_gains.yaml ``ros:<scenario>`` entries). Offline runs with ``--deployment ros`` are
  the ones an over-ROS run of the same scenario and controller compares with.
"""
from __future__ import annotations

import dataclasses

DEPLOYMENTS = ('paper', 'ros')
ROS_DELAY_SAMPLES = 0
# The controller's timer and the simulator's run unsynchronised: a tick falls a uniformly
# distributed phase (mean half a period) after the sample it uses, and the setpoint stream is
# taken at the tick time (control/setpoint_stream.py). The offline twin uses the mean.
ROS_REFERENCE_LEAD_PERIODS = 0.5
# A ROS answer that misses the simulator's next tick acts one sample later: gains for this
# deployment are tuned to hold with both delays (worst of the two).
ROS_TUNING_DELAYS = (0, 1)


def tuning_delays(deployment: str):
    return ROS_TUNING_DELAYS if check(deployment) == 'ros' else None
ADAPTIVE_GAIN_KEYS = ('a_per_s', 'nu', 'kappa')


def check(deployment: str) -> str:
    if deployment not in DEPLOYMENTS:
        raise ValueError(f'deployment: must be one of {DEPLOYMENTS}, got {deployment!r}')
    return deployment


def scenario_for(scenario, deployment: str):
    """The scenario with the deployment's actuation delay."""
    if check(deployment) == 'ros':
        return dataclasses.replace(scenario, delay_samples=ROS_DELAY_SAMPLES,
                                   reference_lead_s=ROS_REFERENCE_LEAD_PERIODS / scenario.rate_hz)
    return scenario


def pid_key(scenario_name: str, deployment: str) -> str:
    """Key of the tuned PID gains in pid_gains.yaml."""
    return f'ros:{scenario_name}' if check(deployment) == 'ros' else scenario_name


GAIN_SETS = ('paper', 'realtime')


def realtime_adaptive_gains(controller_config=None) -> dict:
    """The adaptive gains of the realtime gain set (controller.yaml ``arm.realtime_gains``):
    robust to the host's timing over ROS on wall clocks; the paper set is ``arm.adaptive``."""
    from ..config import config_path, load_section
    sec = load_section(controller_config or config_path('controller.yaml')).section('arm') \
        .section('realtime_gains')
    return {k: sec.nonneg(k) for k in ADAPTIVE_GAIN_KEYS if sec.has(k)}


def pid_key_for(pid_scenario: str, gain_set: str) -> str:
    """pid_gains.yaml key of the PID gains the node starts with: ``pid_scenario`` as given if it
    names a deployment (``ros:...``), else the gain set's entry for that scenario."""
    if ':' in pid_scenario:
        return pid_scenario
    if gain_set not in GAIN_SETS:
        raise ValueError(f'gain_set: must be one of {GAIN_SETS}, got {gain_set!r}')
    return f'ros:{pid_scenario}' if gain_set == 'realtime' else pid_scenario


def controller_params_for(cp, deployment: str):
    """ControllerParams with the deployment's adaptive gains."""
    if check(deployment) == 'ros' and cp.plant == 'arm':
        over = realtime_adaptive_gains()
        if over:
            return dataclasses.replace(cp, adaptive=dataclasses.replace(cp.adaptive, **over))
    return cp
