"""The calibration a lab runs before sensorless control (``mr_arm calibrate``), on the plant.

The procedure (demagnetise, Hall zero, a current ramp per clutch with the outputs blocked on
their load cells, the fit) is control/calibration_procedure.py's, one control step at a time;
here the plant answers each step, as arm_sim or the hardware does over topics.

:func:`evaluate` then compares a calibration with the plant's true fluid (for the report only):
the torque error the controller's curve makes, calibrated and not, over the field range and at
an operating torque, on the plant it was fitted on and on a held-out fluid it never saw
(config/plant.yaml fluid.held_out).
"""
from __future__ import annotations

import numpy as np

from ..control.calibration import Calibration, ClutchCalibration
from ..control.calibration_procedure import (DEFAULTS, OP_TORQUE_NM, CalibrationProcedure,
                                             check_settings)
from ..model import ArmPlant, BenchPlant, load_plant_params
from ..model.clutch import CLUTCH_DIR, CLUTCH_JOINT

__all__ = ['DEFAULTS', 'calibrate', 'calibrate_many', 'evaluate', 'field_at_torque',
           'held_out_fluid']


def _plant(plant: str, params, seed):
    """The plant, its clutches and their joints and directions; ``params`` and ``seed`` one
    each or lists (lane groups of one lane, model/plant.py)."""
    many = isinstance(params, list)
    pps = params if many else [params]
    if plant == 'arm':
        arms = [p.arm for p in pps]
        p = ArmPlant(arms if many else arms[0], n=1, seed=seed, mode='blocked')
        return p, list(pps[0].arm.clutches), CLUTCH_JOINT, CLUTCH_DIR
    if plant == 'bench':
        benches = [p.bench for p in pps]
        p = BenchPlant(benches if many else benches[0], n=1, seed=seed)
        return p, [pps[0].bench.clutch], np.array([0]), np.array([1.0])
    raise ValueError(f"plant: must be 'arm' or 'bench', got {plant!r}")


def calibrate(plant: str = 'arm', *, seed: int = 0, plant_params=None,
              op_torque_nm: float | None = None, **settings) -> Calibration:
    """Run the procedure on a fresh plant of ``seed``; returns the Calibration (its figures at
    ``op_torque_nm``, N*m, default the scenarios' operating torque)."""
    return calibrate_many(plant, seeds=[seed], plant_params=[plant_params or load_plant_params()],
                          op_torque_nm=op_torque_nm, **settings)[0]


def calibrate_many(plant: str, *, seeds, plant_params, op_torque_nm: float | None = None,
                   **settings) -> list:
    """:func:`calibrate` on several plants at once (``plant_params[g]`` with ``seeds[g]``), one
    lane each of one batched plant: each procedure commands its own lane and fits that lane's
    samples, and all take the same number of steps (their settings'). Returns one Calibration
    per plant, each what :func:`calibrate` gives it alone."""
    check_settings(settings)
    seeds, pps = list(seeds), list(plant_params)
    if not pps:
        raise ValueError('calibrate_many: no plant given')
    if len(seeds) != len(pps):
        raise ValueError(f'calibrate_many: one seed per plant, got {len(seeds)} seeds for '
                         f'{len(pps)} plants')
    p, clutches, cjoint, cdir = _plant(plant, pps if len(pps) > 1 else pps[0],
                                       seeds if len(pps) > 1 else seeds[0])
    op = OP_TORQUE_NM[plant] if op_torque_nm is None else op_torque_nm
    procs = []
    for pp in pps:
        own = list(pp.arm.clutches) if plant == 'arm' else [pp.bench.clutch]
        procs.append(CalibrationProcedure(own, cjoint, cdir, p.dt_s, plant, op_torque_nm=op,
                                          **settings))
    steps = 0
    while not procs[0].done:
        p.step(np.stack([pr.command() for pr in procs]))
        m = p.measure()
        for g, pr in enumerate(procs):
            pr.observe(m.field_t[g], m.load_cell_nm[g])
        steps += 1
    return [pr.result(seed=int(s), duration_s=steps * p.dt_s) for pr, s in zip(procs, seeds)]


def held_out_fluid(clutch, plant_params=None):
    """The clutch's true fluid changed as config/plant.yaml fluid.held_out says (a batch or a
    temperature the calibration never saw)."""
    pp = plant_params or load_plant_params()
    ho = pp.fluid_held_out
    return clutch.fluid_true.perturbed(ho['tau_scale'], ho['b_scale'])


def field_at_torque(clutch, curve, torque_nm: float, b_max_t: float | None = None) -> float:
    """|B| at which ``curve`` gives the yield torque p1 * tau_y = ``torque_nm`` (eq. 5), T."""
    b = np.linspace(0.0, b_max_t or clutch.b_sat_t, 4000)
    return float(np.interp(torque_nm, clutch.p1_m3 * np.asarray(curve.tau_y(b)), b))


def evaluate(cal: ClutchCalibration | None, clutch, op_torque_nm: float, true_fluid=None,
             b_max_t: float | None = None) -> dict:
    """The torque error p1 * (tau_controller(B_read) - tau_true(B)) (N*m) that the controller's
    curve makes: with the calibration (its curve, B_read = B + offset - zero) or without (the
    datasheet curve, B_read = B + offset). Over |B| in [0.05 T, b_max_t] (default the field
    at the current limit): RMS and max |error|; at the field where the true torque is
    ``op_torque_nm``: the error there."""
    fluid = true_fluid or clutch.fluid_true
    b_top = b_max_t or clutch.b_sat_t
    b = np.linspace(0.05, b_top, 400)
    if cal is None:
        read, curve = b + clutch.hall_offset_t, clutch.fluid_datasheet
    else:
        read, curve = b + clutch.hall_offset_t - cal.hall_zero_t, cal.curve()
    err = clutch.p1_m3 * (np.asarray(curve.tau_y(read)) - np.asarray(fluid.tau_y(b)))
    b_op = field_at_torque(clutch, fluid, op_torque_nm, b_top)
    r_op = b_op + clutch.hall_offset_t - (0.0 if cal is None else cal.hall_zero_t)
    e_op = clutch.p1_m3 * (float(np.asarray(curve.tau_y(r_op)))
                           - float(np.asarray(fluid.tau_y(b_op))))
    return {'rms_error_nm': float(np.sqrt(np.mean(err ** 2))),
            'max_error_nm': float(np.max(np.abs(err))),
            'op_torque_nm': float(op_torque_nm), 'op_field_t': b_op, 'op_error_nm': e_op}
