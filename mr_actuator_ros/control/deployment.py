"""The deployment: the loop a controller's gains are made for, one name for the CLI
(``--deployment``), torque_controller's ``deployment`` parameter and the gain tables.

- ``paper``: the paper's platforms, which sample, compute and write within one period: the gains
  of config/controller.yaml (``arm.adaptive``) and pid_gains.yaml's ``<scenario>`` entries. The
  offline runner and a lockstep run over ROS (simulated time) are this loop.
- ``ros``: ROS on wall clocks (arm_sim -> DDS -> torque_controller -> DDS -> arm_sim, the
  simulator's ``timing: realtime``, as hardware): the adaptive gains of controller.yaml
  ``arm.realtime_gains`` and pid_gains.yaml's ``ros:<scenario>`` entries, robust to the host's
  timing.
"""
from __future__ import annotations

import dataclasses
import enum

ADAPTIVE_GAIN_KEYS = ('a_per_s', 'nu', 'kappa')


class Deployment(enum.StrEnum):
    PAPER = 'paper'
    ROS = 'ros'

    @classmethod
    def parse(cls, value) -> Deployment:
        """A Deployment from its name; ValueError naming the choices."""
        try:
            return cls(value)
        except ValueError:
            raise ValueError(f'deployment: must be one of {DEPLOYMENTS}, got {value!r}') from None

    @classmethod
    def of_timing(cls, lockstep: bool) -> Deployment:
        """The deployment a timing runs by default: lockstep (simulated time) the paper's loop,
        wall clocks the ROS one."""
        return cls.PAPER if lockstep else cls.ROS

    def pid_key(self, scenario: str) -> str:
        """Key of the scenario's tuned PID gains in pid_gains.yaml (``ros:`` + the scenario for
        the ROS deployment); a key that already names a deployment (``ros:...``) as it is."""
        if ':' in scenario:
            return scenario
        return f'{self.value}:{scenario}' if self is Deployment.ROS else scenario

    def adaptive_gains(self, controller_config=None) -> dict:
        """The adaptive gains this deployment changes from controller.yaml's ``arm.adaptive``
        ({} for the paper's; ``arm.realtime_gains`` for ROS)."""
        if self is Deployment.PAPER:
            return {}
        from ..config import config_path, load_section
        sec = load_section(controller_config or config_path('controller.yaml')).section('arm') \
            .section('realtime_gains')
        return {k: sec.nonneg(k) for k in ADAPTIVE_GAIN_KEYS if sec.has(k)}

    def controller_params(self, cp, controller_config=None):
        """ControllerParams with this deployment's adaptive gains (the arm's; the bench has one
        deployment)."""
        over = self.adaptive_gains(controller_config) if cp.plant == 'arm' else {}
        if over:
            return dataclasses.replace(cp, adaptive=dataclasses.replace(cp.adaptive, **over))
        return cp


DEPLOYMENTS = tuple(d.value for d in Deployment)
