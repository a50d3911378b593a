"""Deployments offline: the loop a scenario runs in (control.deployment names the two).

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

from ..control.deployment import DEPLOYMENTS, Deployment

__all__ = ['DEPLOYMENTS', 'Deployment', 'check', 'controller_params_for', 'pid_key',
           'scenario_for', 'tuning_delays']
ROS_DELAY_SAMPLES = 0
# The controller's timer and the simulator's run unsynchronised: a tick falls a uniformly
# distributed phase (mean half a period) after the sample it uses, and the setpoint stream is
# taken at the tick time (control/setpoint_stream.py). The offline twin uses the mean.
ROS_REFERENCE_LEAD_PERIODS = 0.5
# A ROS answer that misses the simulator's next tick acts one sample later: gains for this
# deployment are tuned to hold with both delays (worst of the two).
ROS_TUNING_DELAYS = (0, 1)


def check(deployment) -> Deployment:
    return Deployment.parse(deployment)


def tuning_delays(deployment):
    return ROS_TUNING_DELAYS if check(deployment) is Deployment.ROS else None


def scenario_for(scenario, deployment):
    """The scenario with the deployment's actuation delay."""
    if check(deployment) is Deployment.ROS:
        return dataclasses.replace(scenario, delay_samples=ROS_DELAY_SAMPLES,
                                   reference_lead_s=ROS_REFERENCE_LEAD_PERIODS / scenario.rate_hz)
    return scenario


def pid_key(scenario_name: str, deployment) -> str:
    """Key of the tuned PID gains in pid_gains.yaml."""
    return check(deployment).pid_key(scenario_name)


def controller_params_for(cp, deployment):
    """ControllerParams with the deployment's adaptive gains."""
    return check(deployment).controller_params(cp)
