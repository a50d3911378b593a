"""torque_controller's calibrate action without ROS: control/calibration_procedure.py driven by
the controller's own samples, one control sample at a time, in place of the torque loops.

The sample of step k is what command k-1 produced (the hardware's, or arm_sim's, answer), so the
first sample of a run is only read and each later one is observed before the next command, as
experiments/calibrate.py steps the plant offline: started at step 0 of a lockstep simulation of
one seed, both produce the same calibration.

:func:`refusal` is why a run may not start (loops not idle, outputs not blocked, a stale
sensor); :class:`CalibrationRun` is one run; its ``abort`` reasons end it early.
"""
from __future__ import annotations

import datetime
import math
import os
from pathlib import Path

import numpy as np

from ..control.calibration import Calibration, file_sha256
from ..control.calibration_procedure import (OP_TORQUE_NM, CalibrationProcedure, check_settings,
                                             procedure_steps)
from ..model import CLUTCHES
from ..model.clutch import CLUTCH_DIR, CLUTCH_JOINT

OUTPUTS = ('arm_sim', 'blocked', 'free')    # torque_controller's ``outputs`` parameter
FEEDBACK_EVERY = 100                         # control samples between two feedback messages


def startup_calibration_samples(dt_s: float) -> int:
    """The control samples a calibration at start-up (torque_controller ``calibrate_at_start``,
    the procedure's defaults) takes, its last one (0 A) included: the loops' first sample after
    it, where a reference with ``start_after_calibration`` begins (lockstep: exactly)."""
    return procedure_steps(len(CLUTCHES), dt_s) + 1


def default_output(now: datetime.datetime | None = None) -> Path:
    """Where a goal without ``output_file`` writes: $ROS_HOME (default ~/.ros)/mr_actuator_ros/
    calibration_<UTC time>.yaml."""
    home = Path(os.environ.get('ROS_HOME') or Path.home() / '.ros')
    now = now or datetime.datetime.now(datetime.UTC)
    return home / 'mr_actuator_ros' / f'calibration_{now:%Y%m%d-%H%M%S}.yaml'


def goal_settings(ramp_s: float, demag_s: float, zero_s: float) -> dict:
    """The procedure's settings of a goal (0 = the default); ValueError naming a bad one."""
    given = {k: float(v) for k, v in (('ramp_s', ramp_s), ('demag_s', demag_s),
                                      ('zero_s', zero_s)) if v != 0.0}
    check_settings(given)
    return given


def refusal(rt, outputs: str, arm_mode: str | None, output: Path, running: bool) -> str:
    """Why a calibration may not start now ('' if it may). ``rt``: the controller's runtime
    (runtime/controller.py); ``outputs``: the node's ``outputs`` parameter; ``arm_mode``: the
    mode arm_sim last reported on /diagnostics (None: none seen)."""
    if running:
        return 'a calibration is running'
    if output.exists():
        return f'{output} exists (a calibration file is not overwritten)'
    if outputs == 'free':
        return "the outputs are not blocked (outputs: free); block them on their load cells and " \
               "set outputs to blocked"
    if outputs == 'arm_sim':
        if arm_mode is None:
            return 'no mode from arm_sim on /diagnostics yet (on hardware, set outputs: blocked ' \
                   'once the outputs are blocked)'
        if arm_mode != 'blocked':
            return f"arm_sim's outputs are not blocked (mode: {arm_mode}); start it with " \
                   "mode:=blocked"
    sup = rt.loop.supervisor
    if sup is not None and sup.tripped.any():
        return f'the supervisor is tripped ({sup.reason()}); call ~/rearm first'
    busy = [f'joint{j + 1}' for j in range(2) if rt.setpoint[0, j] != 0.0
            or rt.setpoint_now[0, j] != 0.0 or rt.held_nm[j] != 0.0
            or rt.setpoints_pending(j)]
    if busy:
        return f'the loops are not idle: a torque setpoint for {", ".join(busy)} (send 0 N*m ' \
               'and stop the reference first)'
    stale = rt.stale_sensors()
    if stale:
        return stale
    return ''


class CalibrationRun:
    """One calibration of the arm's clutches (``arm``: model params) at ``dt_s``, written to
    ``output``; ``settings`` as the procedure's (demag_s, zero_s, ramp_s...)."""

    def __init__(self, arm, dt_s: float, output: Path, op_torque_nm: float | None = None,
                 non_finite_inputs: int = 0, await_streams: int = 0, **settings):
        self.output = Path(output)
        # lockstep: the loops' first sample after the run waits for this many joints' stamped
        # setpoint streams (joint1, then joint2), which begin there
        self.await_streams = int(await_streams)
        self.proc = CalibrationProcedure(
            arm.clutches, CLUTCH_JOINT, CLUTCH_DIR, dt_s, 'arm',
            op_torque_nm=OP_TORQUE_NM['arm'] if op_torque_nm is None else op_torque_nm,
            **settings)
        self.started = False
        self.samples = 0                    # control samples since the start
        self.non_finite_at_start = non_finite_inputs
        self.abort_reason = ''              # set: the run ends at the next sample, 0 A

    def step(self, field_t, load_cell_nm, non_finite_inputs: int) -> np.ndarray | None:
        """The sample of this step -> the coil currents (A, one per clutch) of this step; None
        once it is over (done, or aborted: see ``abort_reason``)."""
        if self.abort_reason:
            return None
        if non_finite_inputs != self.non_finite_at_start:
            self.abort_reason = 'a sensor value was not finite (the sample is not usable)'
            return None
        if self.started:
            self.proc.observe(field_t, load_cell_nm)
        self.started = True
        self.samples += 1
        return None if self.proc.done else self.proc.command()

    @property
    def done(self) -> bool:
        return self.proc.done

    def feedback_due(self) -> bool:
        return self.samples % FEEDBACK_EVERY == 1

    def finish(self, **procedure) -> tuple[Calibration, str]:
        """The fit, written to ``output`` (never overwritten): (the Calibration, its SHA-256)."""
        cal = self.proc.result(source='torque_controller calibrate action', **procedure)
        self.output.parent.mkdir(parents=True, exist_ok=True)
        if self.output.exists():
            raise FileExistsError(f'{self.output} exists (a calibration file is not overwritten)')
        cal.save(self.output)
        return cal, file_sha256(self.output)


def figures(cal: Calibration, names) -> dict:
    """The result's per-clutch arrays (in ``names``' order) from a Calibration's figures."""
    ccs = cal.for_clutches(names)

    def col(key):
        return [float(c.figures.get(key, math.nan)) for c in ccs]
    return {'hall_zero_t': [float(c.hall_zero_t) for c in ccs],
            'b_fit_max_t': [float(c.b_fit_max_t) for c in ccs],
            'fit_residual_nm': col('fit_residual_nm'), 'op_field_t': col('op_field_t'),
            'op_residual_nm': col('op_residual_nm'),
            'op_torque_nm': float(ccs[0].figures.get('op_torque_nm', math.nan))}
