"""The brush (tread element) core shared by the stationary brush tyre (BRST) and the dynamic one.

One tread element ("cleat", paper S) is a massless bristle between its base on the belt and its tip
on the road. Its deflection ``e = (e_x, e_y)`` (tip minus base, contact axes, ISO W) carries the shear
line load ``tau = c e + d de/dt`` [N/m] (``c`` [N/m^2] and ``d`` [N s/m^2] per unit length of the
element's row). The tip slides over the road at ``w = v_s + de/dt``, ``v_s`` being the slip velocity
of the base over the road; the road holds the tip with ``tau = -mu(|w|, p) p w/|w|`` while it slides
and with any ``|tau| <= mu(0, p) p`` while it sticks (``w = 0``). ``p`` is the normal line load of the
element [N/m]. ``tau`` is the force per unit length the road puts on the tyre.

Friction law (paper S Fig. 5 shape: a static level falling to a sliding level with sliding speed)::

    mu(s, p) = (mu_sl + (mu_st - mu_sl) exp(-s / v_d)) * (1 + k_p) / (1 + k_p p / p_ref)

``s`` the slide speed [m/s], ``v_d`` the decay speed; the pressure factor is 1 at ``p = p_ref`` and
falls with pressure for ``k_p > 0`` (the load degression of a real tread); ``k_p = 0`` turns it off.
Anisotropy: the limit is the ellipse ``|(tau_x, tau_y / r_y)| <= mu p`` (``r_y`` the lateral
friction ratio); the step is solved in the scaled stresses ``tau' = tau / r``, where it is isotropic.

One step ``element_step`` over ``h`` (backward Euler, ``de/dt = (e1 - e0)/h``):

1. trial stick: ``w = 0``, ``e1 = e0 - h v_s``, ``tau_t = c e1 - d v_s``;
2. if ``|tau_t'| <= mu(0) p`` (``tau' = tau / r``, the scaled stress): stick (unless the step is not
   unique and the element slid: below);
3. otherwise return to the friction limit: with ``K = c h + d``, ``tau = tau_t + K w`` and the slide
   law give ``w_i = -tau_t_i / (K_i + m)``, ``m = mu(s) p / s``, and the slide speed ``s`` solves
   ``sum_i (tau_t_i' / (K_i' s + mu(s) p))^2 = 1`` (safeguarded Newton on a bracket);
4. the consistent tangent ``d tau / d tau_t`` (2x2) and ``d tau / d p`` by implicit differentiation.

Uniqueness: a trial stress outside the static limit gives exactly one slide speed (``H`` below is
negative at ``s = 0``, positive at ``s_max = |tau_t'|/min K'`` and the exponential law is convex in
``s``). A trial stress inside the limit sticks; but when ``min K_i' < p max(-dmu/ds) = p (mu_st -
mu_sl)/v_d`` (a step short against the fall of friction, or too little tread damping) the element
may also slide on the falling branch: the step is then not unique. ``element_step`` detects that
(scanning ``H`` for a negative value), returns ``NON_UNIQUE`` and keeps the element on its branch:
stuck elements stick, sliding ones slide on (paper S's "bough" of the branching).
``slide_speed_unique`` is the bound (sufficient for uniqueness). The same bound with ``h -> 0``,
``d > p max|dmu/ds|``, is the stability condition of steady sliding of a massless bristle: below it
the continuous model itself stick-slips (``brst.unique_damping``).
With ``r_y != 1`` the law is evaluated at the scaled slide speed ``|(w_x, r_y w_y)|``.

Switch hysteresis: a sliding element is reported sticking again only when its trial stress falls
below ``(1 - hysteresis) mu(0) p``; between that and the limit it moves as a sticking one (no root
with ``s > 0`` exists) but keeps its sliding branch, so a stress hovering at the limit neither flips
the flag every step nor, where the slide speed is not unique, jumps between the roots.

How the dynamic kernel calls it: per element and (sub-)step it passes the element's state
(``e``, sliding flag), the base slip velocity from the belt motion at the element's position, the
line load ``p`` from the pressure distribution and the packed rows ``el`` (stiffness, damping) and
``fr`` (friction, ``pack_friction``); it takes ``out[E_X:E_Y+1]``, the flag ``out[SLIDING]`` as the
new state and ``out[TAU_X:TAU_Y+1]`` times the element's length as its force; for its Newton
iteration ``d tau / d v_s = J (-K)``, ``d tau / d e0 = J c`` and ``d tau / d p = out[DT_DP_*]``
(``J = out[J_XX..J_YY]``). Everything is floats and small float arrays (numba ``njit``).
"""

from __future__ import annotations

import math

import numpy as np

from judder.jit import njit

_jit = njit(cache=True, error_model="numpy")

# friction row (pack_friction)
F_MU_ST, F_MU_SL, F_V_D, F_K_P, F_P_REF, F_R_Y, F_HYST = range(7)
N_FRICTION = 7
# element row
EL_CX, EL_CY, EL_DX, EL_DY = range(4)
# outputs of element_step
E_X, E_Y, TAU_X, TAU_Y, SLIDING, SPEED, MU, J_XX, J_XY, J_YX, J_YY, DT_DP_X, DT_DP_Y = range(13)
N_OUT = 13
# status
OK, NON_UNIQUE, NOT_CONVERGED = 0, 1, 2

_N_GRID = 64     # scan for a sliding solution inside the limit


def pack_friction(static: float, sliding: float, decay_speed: float = 1.0, pressure_sensitivity: float = 0.0,
                  reference_pressure: float = 1.0, lateral_ratio: float = 1.0,
                  hysteresis: float = 0.02) -> np.ndarray:
    """The friction row ``fr`` for ``element_step`` (``reference_pressure`` as a line load, N/m)."""
    return np.array([static, sliding, decay_speed, pressure_sensitivity, reference_pressure, lateral_ratio,
                     hysteresis], dtype=np.float64)


@njit(cache=True, error_model="numpy", inline="always")
def friction(s, p, fr):
    """``(mu, dmu/ds, dmu/dp)`` of the falling friction law at slide speed ``s`` and line load ``p``."""
    mu_st = fr[F_MU_ST]
    mu_sl = fr[F_MU_SL]
    vd = fr[F_V_D]
    if vd > 0.0 and mu_st != mu_sl:
        ex = math.exp(-s / vd) if s > 0.0 else 1.0     # a sticking element: no exp
        mv = mu_sl + (mu_st - mu_sl) * ex
        dmv = -(mu_st - mu_sl) / vd * ex
    else:
        mv = mu_sl if s > 0.0 else mu_st
        dmv = 0.0
    kp = fr[F_K_P]
    if kp != 0.0:
        den = 1.0 + kp * p / fr[F_P_REF]
        fp = (1.0 + kp) / den
        dfp = -(1.0 + kp) * kp / fr[F_P_REF] / (den * den)
    else:
        fp = 1.0
        dfp = 0.0
    return mv * fp, dmv * fp, mv * dfp


@_jit
def min_slope(p, fr):
    """The most negative ``dmu/ds`` of the law at line load ``p`` (at ``s = 0`` for a falling law)."""
    return min(friction(0.0, p, fr)[1], 0.0)


@_jit
def slide_speed_unique(k_min, p, fr):
    """True when the slide speed of a step with ``K' = c h + d`` (scaled, smallest) is unique."""
    return k_min + p * min_slope(p, fr) > 0.0


@_jit
def _h_fun(s, t0, t1, k0, k1, p, fr):
    """``H(s) = (sum (t_i/D_i)^2)^(-1/2) - 1`` with ``D_i = k_i s + mu(s) p``, and ``dH/ds``; H grows
    through its root where the slide speed is unique, and is linear in ``s`` for constant friction."""
    mu, dmu, _ = friction(s, p, fr)
    d0 = k0 * s + mu * p
    d1 = k1 * s + mu * p
    sq = (t0 / d0) ** 2 + (t1 / d1) ** 2
    hval = 1.0 / math.sqrt(sq) - 1.0
    dsq = -2.0 * (t0 * t0 * (k0 + dmu * p) / d0 ** 3 + t1 * t1 * (k1 + dmu * p) / d1 ** 3)
    return hval, -0.5 * sq ** -1.5 * dsq


@_jit
def _refine(lo, hi, t0, t1, k0, k1, p, fr):
    """The root of H in ``[lo, hi]`` (``H(lo) < 0 <= H(hi)``): Newton kept inside the bracket."""
    s = hi if lo <= 0.0 else 0.5 * (lo + hi)
    # start from the Newton step off the lower end (exact for constant friction and isotropy)
    h_lo, dh_lo = _h_fun(lo, t0, t1, k0, k1, p, fr)
    if dh_lo > 0.0:
        s = min(max(lo - h_lo / dh_lo, lo), hi)
    for _ in range(100):
        hv, dh = _h_fun(s, t0, t1, k0, k1, p, fr)
        if hv < 0.0:
            lo = s
        else:
            hi = s
        if abs(hv) < 1e-14:
            return s, True
        s_new = s - hv / dh if dh > 0.0 else 0.5 * (lo + hi)
        if not (lo < s_new < hi):
            s_new = 0.5 * (lo + hi)
        if abs(s_new - s) <= 1e-15 * (1.0 + s) or hi - lo <= 1e-15 * (1.0 + hi):
            return s_new, True
        s = s_new
    return s, False


@njit(cache=True, error_model="numpy", inline="always")
def _step(e_x, e_y, sliding, vs_x, vs_y, h, p, el, fr, out, scan_sticking):
    """One implicit step of one tread element; writes ``out`` (slots above), returns the status.

    ``e_x, e_y`` the deflection at the step start [m], ``sliding`` its flag (0/1), ``vs`` the base's
    slip velocity over the road [m/s], ``h`` the step [s], ``p`` the line load [N/m] (<= 0: no
    contact, the element relaxes freely), ``el`` = ``[c_x, c_y, d_x, d_y]``, ``fr`` the friction row.
    """
    cx = el[EL_CX]
    cy = el[EL_CY]
    kx = cx * h + el[EL_DX]
    ky = cy * h + el[EL_DY]
    ttx = cx * e_x - kx * vs_x
    tty = cy * e_y - ky * vs_y
    ry = fr[F_R_Y]
    # scaled (isotropic-limit) quantities
    t0 = ttx
    t1 = tty / ry
    k0 = kx
    k1 = ky / (ry * ry)
    status = OK
    mu0, dmu0, _ = friction(0.0, max(p, 0.0), fr)
    if p <= 0.0:   # out of contact: no stress, the tip follows the base's spring and damper back
        for i in range(N_OUT):
            out[i] = 0.0
        wx = -ttx / kx if kx > 0.0 else 0.0
        wy = -tty / ky if ky > 0.0 else 0.0
        out[E_X] = e_x + h * (wx - vs_x)
        out[E_Y] = e_y + h * (wy - vs_y)
        out[SLIDING] = 1.0
        out[SPEED] = math.sqrt(wx * wx + wy * wy)
        sn = math.sqrt(t0 * t0 + t1 * t1)
        mu_s = friction(out[SPEED], 0.0, fr)[0]
        if sn > 0.0:   # the stress the first bit of load would carry
            out[DT_DP_X] = -mu_s * t0 / sn
            out[DT_DP_Y] = -mu_s * t1 / sn * ry
        out[MU] = mu_s
        return status
    tn = math.sqrt(t0 * t0 + t1 * t1)
    lim0 = mu0 * p
    unique = min(k0, k1) + p * min(dmu0, 0.0) > 0.0     # slide_speed_unique, with mu0's own slope
    s = 0.0
    if tn > lim0:
        # outside the static limit: slide; H(0) < 0 <= H(s_max), one root for the convex law
        s, ok = _refine(0.0, tn / min(k0, k1), t0, t1, k0, k1, p, fr)
        if not ok:
            status = NOT_CONVERGED
    elif not unique and tn > 0.0 and (sliding != 0.0 or scan_sticking):
        # inside the limit: sticking is a solution; with a steep fall of friction sliding may be one
        # too (H dips below zero). Scan up, on a grid fine near s = 0, for H < 0. A sticking
        # element sticks on whatever the scan finds: without ``scan_sticking`` only its report of
        # NON_UNIQUE is skipped (the 64 evaluations were most of a stuck element's cost).
        s_max = tn / min(k0, k1)
        s_neg = -1.0
        for k in range(1, _N_GRID + 1):
            sk = s_max * (k / _N_GRID) ** 2
            if _h_fun(sk, t0, t1, k0, k1, p, fr)[0] < 0.0:
                s_neg = sk
                break
        if s_neg > 0.0:
            status = NON_UNIQUE
            if sliding != 0.0:   # a sliding element stays on the sliding branch (paper S's "bough")
                s, ok = _refine(s_neg, s_max, t0, t1, k0, k1, p, fr)
                if not ok:
                    status = NOT_CONVERGED
    if s <= 0.0:   # stick: the trial state (every slot written: no zeroing pass, most elements stick)
        out[E_X] = e_x - h * vs_x
        out[E_Y] = e_y - h * vs_y
        out[TAU_X] = ttx
        out[TAU_Y] = tty
        out[SLIDING] = 1.0 if (sliding != 0.0 and tn >= (1.0 - fr[F_HYST]) * lim0) else 0.0
        out[SPEED] = 0.0
        out[MU] = mu0
        out[J_XX] = 1.0
        out[J_XY] = 0.0
        out[J_YX] = 0.0
        out[J_YY] = 1.0
        out[DT_DP_X] = 0.0
        out[DT_DP_Y] = 0.0
        return status
    mu, dmu, dmup = friction(s, p, fr)
    m = mu * p / s
    a0 = m / (k0 + m)
    a1 = m / (k1 + m)
    tau0 = t0 * a0           # scaled stresses on the limit
    tau1 = t1 * a1
    w0 = -t0 / (k0 + m)      # scaled slide velocity (w' = r w)
    w1 = -t1 / (k1 + m)
    wx = w0
    wy = w1 / ry
    out[E_X] = e_x + h * (wx - vs_x)
    out[E_Y] = e_y + h * (wy - vs_y)
    out[TAU_X] = tau0
    out[TAU_Y] = tau1 * ry
    out[SLIDING] = 1.0
    out[SPEED] = math.sqrt(wx * wx + wy * wy)
    out[MU] = mu
    # tangent: tau'_i = t_i m/(k_i + m), s(t, p) from G = sum t_i^2/D_i^2 - 1 = 0, D_i = s (k_i + m)
    d0 = s * (k0 + m)
    d1 = s * (k1 + m)
    dgs = t0 * t0 * (k0 + dmu * p) / d0 ** 3 + t1 * t1 * (k1 + dmu * p) / d1 ** 3   # -dG/ds / 2
    ds_t0 = (t0 / d0 ** 2) / dgs
    ds_t1 = (t1 / d1 ** 2) / dgs
    dm_s = (dmu * p - m) / s
    b0 = t0 * k0 / (k0 + m) ** 2
    b1 = t1 * k1 / (k1 + m) ** 2
    j00 = a0 + b0 * dm_s * ds_t0
    j01 = b0 * dm_s * ds_t1
    j10 = b1 * dm_s * ds_t0
    j11 = a1 + b1 * dm_s * ds_t1
    # back to unscaled: J = R J' R^-1, R = diag(1, r_y)
    out[J_XX] = j00
    out[J_XY] = j01 / ry
    out[J_YX] = j10 * ry
    out[J_YY] = j11
    dmp_direct = (mu + p * dmup) / s           # dm/dp at fixed s
    dgp = t0 * t0 * (mu + p * dmup) / d0 ** 3 + t1 * t1 * (mu + p * dmup) / d1 ** 3   # -dG/dp / 2
    ds_p = -dgp / dgs
    dm_p = dmp_direct + dm_s * ds_p
    out[DT_DP_X] = b0 * dm_p
    out[DT_DP_Y] = b1 * dm_p * ry
    return status


# BRST calls element_step, the dynamic tyre element_step_noscan (its stick branch written out)
@_jit
def element_step(e_x, e_y, sliding, vs_x, vs_y, h, p, el, fr, out):
    """``_step`` reporting every non-unique step (BRST's diagnostics)."""
    return _step(e_x, e_y, sliding, vs_x, vs_y, h, p, el, fr, out, True)


@_jit
def element_step_noscan(e_x, e_y, sliding, vs_x, vs_y, h, p, el, fr, out):
    """``_step`` with a stuck element's non-uniqueness not reported (the dynamic tyre, which calls it
    only for the few elements that slide or might: a call, compiled and cached once, rather than
    the whole step inlined into every model's generated code)."""
    return _step(e_x, e_y, sliding, vs_x, vs_y, h, p, el, fr, out, False)
