"""Rate-dependent Jiles-Atherton hysteresis of the clutch's magnetic circuit (paper eq. 1-2).

Per clutch, per internal substep:

1. Ampere / eq. 1 (lumped): applied field ``H = N * i / l_path`` (A/m).
2. Eq. 2: ``H_eff = H - lambda * dB/dt`` with ``B = mu0 * (H_eff + M)``. Since
   ``dB/dt = mu0 * (1 + dM/dH_eff) * dH_eff/dt`` this is the first-order lag
   ``dH_eff/dt = (H - H_eff) / (lambda * mu0 * (1 + dM/dH_eff))``, integrated by an exact
   exponential update per substep (its time constant shrinks to ``lambda*mu0`` at saturation,
   so an explicit step would be unstable). ``lambda`` is the eddy-current form
   ``sigma * d**2 / 12`` (Modelica FluxTubes GenericHysteresis).
3. ``B in B(H_eff)``: a Jiles-Atherton operator (the paper's ref. [22]) sheared by the fluid gaps:
   ``alpha_eff = alpha_material - N_demag < 0``. With the JA effective field
   ``H_e = H_eff + alpha_eff * M``:

       M_an = Ms * L(H_e / a)                       (Langevin, series near 0)
       dM_irr/dH_e = delta_M * (M_an - M_irr) / k   (delta_M fix: 0 when (M_an - M_irr)*dH < 0)
       M = c * M_an + (1 - c) * M_irr
       chi_e = dM/dH_e = c * dM_an/dH_e + (1 - c) * dM_irr/dH_e  >= 0
       dM/dH_eff = chi_e / (1 - alpha_eff * chi_e)   (well conditioned for alpha_eff < 0)

   The state is (H_e, M_irr); ``M`` and ``H_eff(H_e, M_irr) = H_e - alpha_eff * M`` follow
   algebraically, and each substep takes the Newton step on ``H_eff`` towards its target, so
   the JA state never drifts from the eq. 2 state. ``M_irr`` relaxes towards ``M_an`` with the
   exact exponential of its linear ODE (it cannot overshoot ``M_an``).

Everything here is numba-compiled scalar code called from the plant kernel (model/kernel.py).
"""
from __future__ import annotations

import math

from ..jit import njit

MU0 = 4e-7 * math.pi  # H/m


@njit(cache=True, inline="always", fastmath=True)
def langevin(x):
    """(L(x), L'(x)) with L(x) = coth(x) - 1/x; series for |x| < 1e-2, asymptote for |x| > 30."""
    ax = abs(x)
    if ax < 1e-2:
        x2 = x * x
        return x * (1.0 / 3.0 - x2 / 45.0 + 2.0 * x2 * x2 / 945.0), \
            1.0 / 3.0 - x2 / 15.0 + 2.0 * x2 * x2 / 189.0
    if ax > 30.0:
        s = 1.0 if x > 0.0 else -1.0
        return s - 1.0 / x, 1.0 / (x * x)
    e = math.exp(-2.0 * ax)
    coth = (1.0 + e) / (1.0 - e)
    csch2 = 4.0 * e / ((1.0 - e) * (1.0 - e))
    s = 1.0 if x > 0.0 else -1.0
    return s * coth - 1.0 / x, 1.0 / (x * x) - csch2


@njit(cache=True, inline="always", fastmath=True)
def magnetic_substep(h_app, hx, he, mirr, ms, a, k, c, alpha, lam, dts):
    """Advance one clutch's circuit by ``dts`` toward the applied field ``h_app`` (A/m).

    State: ``hx`` = H_eff of eq. 2 (A/m), ``he`` = JA effective field (A/m), ``mirr`` (A/m).
    Returns (hx, he, mirr, b_t) after the substep.
    """
    delta = 1.0 if h_app >= hx else -1.0
    lan, dlan = langevin(he / a)
    man = ms * lan
    dman = ms / a * dlan
    diff = man - mirr
    dmirr = diff / k if diff * delta > 0.0 else 0.0
    if dmirr < 0.0:
        dmirr = -dmirr
    chi = c * dman + (1.0 - c) * dmirr
    denom = 1.0 - alpha * chi
    dmdh = chi / denom
    # eq. 2 as an exponential lag toward h_app
    tau = lam * MU0 * (1.0 + dmdh)
    if tau > 0.0:
        hx = h_app + (hx - h_app) * math.exp(-dts / tau)
    else:
        hx = h_app
    # JA: Newton step on H_eff(H_e, M_irr) = H_e - alpha*M toward hx
    m_now = c * man + (1.0 - c) * mirr
    dhe = (hx - (he - alpha * m_now)) / denom
    man_mid = man + 0.5 * dman * dhe
    d2 = man_mid - mirr
    if d2 * dhe > 0.0:
        mirr = man_mid - d2 * math.exp(-abs(dhe) / k)
    he = he + dhe
    man_new = man + dman * dhe
    m_new = c * man_new + (1.0 - c) * mirr
    b = MU0 * (hx + m_new)
    return hx, he, mirr, b


@njit(cache=True, fastmath=True)
def anhysteretic_b_t(h_app, ms, a, alpha):
    """Gap flux density on the anhysteretic curve at applied field ``h_app`` (A/m), T.

    Solves H_e = h + alpha*Ms*L(H_e/a) by bisection (monotone for alpha < 0); B = mu0*(h + M_an).
    Used for the clutch capacity (torque at the current limit, the loop tip).
    """
    lo = -abs(h_app) - abs(alpha) * ms - a
    hi = abs(h_app) + abs(alpha) * ms + a
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lan, _ = langevin(mid / a)
        f = mid - h_app - alpha * ms * lan
        if f > 0.0:
            hi = mid
        else:
            lo = mid
    he = 0.5 * (lo + hi)
    lan, _ = langevin(he / a)
    return MU0 * (h_app + ms * lan)


def eddy_lambda(conductivity_s_m: float, thickness_m: float) -> float:
    """lambda of eq. 2 from the eddy-current field H_eddy = (sigma*d^2/12)*dB/dt, A*s/(m*T)."""
    return conductivity_s_m * thickness_m ** 2 / 12.0
