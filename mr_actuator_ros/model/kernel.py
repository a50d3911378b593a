"""The plant's numba kernel: one sample period of a batch of n arms (or benches).

One code path for n = 1 and batches. A lane reads its clutches' parameters and fluid tables
through its own row indices (``crow``), its motor speed and load-cell stiffness from per-lane
arrays: lanes of one plant may be different plants (model/plant.py's lane groups).

Per internal substep (dt / nsub) and per clutch: amplifier (first-order current loop, clipped
command), eq. 1-2 + Jiles-Atherton (model/hysteresis.py), eq. 5 torque (model/clutch.py); in
free mode the planar two-link arm dynamics (model/arm.py) under the joint torques. In blocked
mode the joint outputs sit on their load cells (model/mount.py): per substep the clutch torques
(slip = motor speed minus the deflection rate) drive the deflections d through the exact
discretisation x+ = Ad x + Bd tau of M d'' + C d' + K d = tau; the joint encoders then read
q_held + d, d', the load cells K d.

PlantBase.step makes one call per sample (plant_advance: the held command, plant_step, the
sensors): for one arm the call's argument handling costs more than the substeps' arithmetic.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from ..jit import njit

from .clutch import clutch_dtorque_dslip, clutch_torque
from .fluid import fluid_tau_row
from .hysteresis import magnetic_substep
from .arm_dynamics import arm_accel
from .sensors import sense


class PlantState(NamedTuple):
    """What the kernel advances in place, and its outputs (n plants, nc clutches, nj joints).

    cur, hx, he, mirr, bfield, torque (n,nc): coil current A, Jiles-Atherton states, gap field
    T, clutch torque N*m; q, qd (n,nj) joint angle rad, rate rad/s; mpos (n,) motor angle rad;
    tauj (n,nj) joint torque N*m; dq, dqd (n,nj) load-cell deflection rad, rad/s (blocked);
    lct (n,nj) load-cell torque N*m (K d; free mode: tau).
    """
    cur: np.ndarray
    hx: np.ndarray
    he: np.ndarray
    mirr: np.ndarray
    bfield: np.ndarray
    torque: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    mpos: np.ndarray
    tauj: np.ndarray
    dq: np.ndarray
    dqd: np.ndarray
    lct: np.ndarray


class PlantTables(NamedTuple):
    """What the kernel reads: fixed per plant, except the mount that set_mode rewrites in place
    and the motor speed.

    cpar (R,12) clutch parameter rows (clutch.pack_clutch); tau_tab, dtau_tab (R,G) true fluid
    tables on b_grid (G,); crow (n,nc) int row of lane p's clutch c in cpar and the tables;
    cjoint (nc,) int joint of each clutch; cdir (nc,) +-1; spring (nj,) N*m constant opposing
    torques; mech: arm parameters (free mode, nj = 2, arm.pack_mech); qhold (n,nj) held angles
    rad; ad (n,2nj,2nj), bd (n,2nj,nj) the mount's exact discretisation for the substep; kt
    (n,nj) load-cell torsional stiffness N*m/rad; wm (n,) motor speed rad/s; amp_decay,
    amp_mean (R,) each row's amplifier over the plant's substep (amplifier_substep).
    """
    cpar: np.ndarray
    b_grid: np.ndarray
    tau_tab: np.ndarray
    dtau_tab: np.ndarray
    crow: np.ndarray
    cjoint: np.ndarray
    cdir: np.ndarray
    spring: np.ndarray
    mech: np.ndarray
    qhold: np.ndarray
    ad: np.ndarray
    bd: np.ndarray
    kt: np.ndarray
    wm: np.ndarray
    amp_decay: np.ndarray
    amp_mean: np.ndarray


def amplifier_substep(bandwidth_hz: np.ndarray, substep_s: float):
    """(decay, mean) per clutch row of the first-order current loop over a substep: the
    current goes i_new = i_cmd + (i_old - i_cmd) * decay, and its mean over the substep is
    i_old + mean * (i_new - i_old) (exact for the exponential). Made once per plant, one row at
    a time, so that a row's values do not depend on the rows around it."""
    decay = np.empty(len(bandwidth_hz))
    mean = np.empty(len(bandwidth_hz))
    for r, bw in enumerate(bandwidth_hz):
        x = 2.0 * math.pi * float(bw) * substep_s
        decay[r] = math.exp(-x)
        mean[r] = (1.0 / (1.0 - decay[r]) - 1.0 / x) if x > 1e-6 else 0.5
    return decay, mean


@njit(cache=True, fastmath=True)
def plant_step(icmd, state, tables, dt, nsub, free):
    """Advance all n plants by ``dt`` s with ``nsub`` substeps under the (n,nc) coil current
    commands ``icmd`` (A); ``state`` (a tuple in PlantState's order) is updated in place,
    ``tables`` (a tuple in PlantTables' order) is read. ``free``: the arm moves, otherwise it
    sits on its load cells. ``dt``: the plant's sample period (the amplifier rows are for its
    substep dt / nsub), or 0 to evaluate the outputs of the current state without moving
    anything.
    """
    cur, hx, he, mirr, bfield, torque, q, qd, mpos, tauj, dq, dqd, lct = state
    (cpar, b_grid, tau_tab, dtau_tab, crow, cjoint, cdir, spring, mech, qhold, ad, bd, kt, wm,
     amp_decay_step, amp_mean_step) = tables
    n, nc = icmd.shape
    nj = q.shape[1]
    dts = dt / nsub
    tb = np.empty(nj)
    xs = np.empty(2 * nj)
    # the amplifiers over a substep (amplifier_substep: the step's, made once per plant); dt = 0
    # moves nothing (decay 1)
    if dt > 0.0:
        amp_decay = amp_decay_step
        amp_mean = amp_mean_step
    else:
        amp_decay = np.ones(cpar.shape[0])
        amp_mean = np.full(cpar.shape[0], 0.5)
    b0 = b_grid[0]
    inv_step = 1.0 / (b_grid[1] - b_grid[0])
    for p in range(n):
        motor_speed = wm[p]
        for _s in range(nsub):
            for c in range(nc):
                r = crow[p, c]
                # amplifier: first-order current loop, exact for the held (ZOH) command
                ic = icmd[p, c]
                lim = cpar[r, 1]
                if ic > lim:
                    ic = lim
                elif ic < -lim:
                    ic = -lim
                i_old = cur[p, c]
                i_new = ic + (i_old - ic) * amp_decay[r]
                cur[p, c] = i_new
                # eq. 1: applied field, at the substep's mean current (second order in dts)
                h_app = cpar[r, 0] * (i_old + amp_mean[r] * (i_new - i_old))
                hx[p, c], he[p, c], mirr[p, c], bfield[p, c] = magnetic_substep(
                    h_app, hx[p, c], he[p, c], mirr[p, c], cpar[r, 3], cpar[r, 4], cpar[r, 5],
                    cpar[r, 6], cpar[r, 7], cpar[r, 8], dts)
            if free:
                t0 = -spring[0]
                t1 = -spring[1]
                d0 = 0.0
                d1 = 0.0
                qd0 = qd[p, 0]
                qd1 = qd[p, 1]
                for c in range(nc):
                    j = cjoint[c]
                    w = motor_speed - cdir[c] * (qd0 if j == 0 else qd1)
                    r = crow[p, c]
                    ty = fluid_tau_row(bfield[p, c], b0, inv_step, tau_tab, r)
                    t = cdir[c] * clutch_torque(ty, w, cpar[r, 9], cpar[r, 10], cpar[r, 11])
                    # d(joint torque)/d(joint velocity) = -dT/dw (for both directions)
                    dd = clutch_dtorque_dslip(ty, w, cpar[r, 9], cpar[r, 10], cpar[r, 11])
                    if j == 0:
                        t0 += t
                        d0 += dd
                    else:
                        t1 += t
                        d1 += dd
                # linearly implicit in the clutch damping (stiff when a clutch locks, slip ~ 0)
                a1, a2 = arm_accel(q[p, 0], q[p, 1], qd0, qd1, t0, t1, mech, d0 * dts, d1 * dts)
                # semi-implicit (symplectic) Euler
                qd0 += a1 * dts
                qd1 += a2 * dts
                qd[p, 0] = qd0
                qd[p, 1] = qd1
                q[p, 0] += qd0 * dts
                q[p, 1] += qd1 * dts
            elif dt > 0.0:
                # outputs on the load cells: torques held over the substep (ZOH), exact update
                for j in range(nj):
                    tb[j] = -spring[j]
                    xs[j] = dq[p, j]
                    xs[nj + j] = dqd[p, j]
                for c in range(nc):
                    j = cjoint[c]
                    w = motor_speed - cdir[c] * xs[nj + j]
                    r = crow[p, c]
                    ty = fluid_tau_row(bfield[p, c], b0, inv_step, tau_tab, r)
                    tb[j] += cdir[c] * clutch_torque(ty, w, cpar[r, 9], cpar[r, 10], cpar[r, 11])
                for i in range(2 * nj):
                    acc = 0.0
                    for cc in range(2 * nj):
                        acc += ad[p, i, cc] * xs[cc]
                    for j in range(nj):
                        acc += bd[p, i, j] * tb[j]
                    if i < nj:
                        dq[p, i] = acc
                    else:
                        dqd[p, i - nj] = acc
        mpos[p] += motor_speed * dt
        if not free:
            for j in range(nj):
                q[p, j] = qhold[p, j] + dq[p, j]
                qd[p, j] = dqd[p, j]
        # outputs at the end of the sample
        for j in range(nj):
            tauj[p, j] = -spring[j]
        for c in range(nc):
            j = cjoint[c]
            w = motor_speed - cdir[c] * qd[p, j]
            r = crow[p, c]
            ty = fluid_tau_row(bfield[p, c], b0, inv_step, tau_tab, r)
            t = clutch_torque(ty, w, cpar[r, 9], cpar[r, 10], cpar[r, 11])
            torque[p, c] = t
            tauj[p, j] += cdir[c] * t
        for j in range(nj):
            lct[p, j] = tauj[p, j] if free else kt[p, j] * dq[p, j]


@njit(cache=True)
def all_finite(a):
    """True if every element of the 2-D array ``a`` is finite (the command check, without
    numpy's temporaries)."""
    for p in range(a.shape[0]):
        for c in range(a.shape[1]):
            if not math.isfinite(a[p, c]):
                return False
    return True


@njit(cache=True)
def plant_advance(icmd, cmd, state, tables, dt, nsub, free, sensing):
    """One sample period of the plant in one call: the (n,nc) commands ``icmd`` (checked finite
    by the caller) copied into the plant's held command ``cmd``, :func:`plant_step`, then the
    sensors' readings of the new state (sensors.sense; ``sensing`` holds this sample's
    deviates, drawn by the caller). Per-call overhead of one dispatch instead of three."""
    cmd[:, :] = icmd
    plant_step(cmd, state, tables, dt, nsub, free)
    sense(state[4], state[12], sensing)
