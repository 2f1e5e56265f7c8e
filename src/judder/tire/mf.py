"""Magic Formula steady state (MF 5.2, 6.1, 6.2): forces and moments as numba kernels (radii: ``radii``).

Equations: Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012), section 4.3.2 and appendix 3
("4.E.." below), and Besselink, Schmeitz, Pacejka (2010), Vehicle System Dynamics 48(S1)
("A.." below), with the choices public MF-Tyre-compatible implementations make; see docs/tyres.md.

Axis system: ISO/TYDEX W (x forward, y left, z up). Inputs: ``kappa = -Vsx/|Vx|``,
``tan(alpha) = Vsy/|Vx|`` (so a file with PKY1 < 0 gives Fy < 0 for alpha > 0, as TNO files do),
``gamma`` inclination angle [rad], ``vx`` wheel-centre forward speed [m/s], pressure [Pa]
(<= 0: INFLPRES), ``omega`` wheel spin [rad/s] (NaN: estimated from vx and kappa).
Turn slip is not modelled (phi = 0, all zeta = 1).
"""

from __future__ import annotations

import math

import numpy as np

from judder.jit import njit
from judder.tire import _layout as L
from judder.tire.radii import radii

EPS = 1e-6      # the book's epsilon (4.E6a), used with the sign of its neighbour
MODE_STEADY = 0     # kappa/alpha are kinematic slips: reduced below VXLOW like MF-Tyre
MODE_TRANSIENT = 1  # kappa/alpha come from relaxation states: used as they are

_jit = njit(cache=True, error_model="numpy")


@_jit
def _sgn1(x):
    """sign with sign(0) = +1 (keeps eps terms away from zero)."""
    return 1.0 if x >= 0.0 else -1.0


@_jit
def _cos_atan(x):
    """cos(atan x) without the two calls."""
    return 1.0 / math.sqrt(1.0 + x * x)


@_jit
def _mf_arg(b, e, x):
    """Bx - E(Bx - atan Bx), the argument of the outer atan; E = 0 (sparse files) needs no atan."""
    bx = b * x
    return bx - e * (bx - math.atan(bx)) if e != 0.0 else bx


@_jit
def _mf(b, c, d, e, x):
    """The Magic Formula D sin(C atan(Bx - E(Bx - atan Bx)))."""
    return d * math.sin(c * math.atan(_mf_arg(b, e, x)))


@_jit
def _wf(b, c, e, x):
    """Combined-slip weighting function cos(C atan(Bx - E(Bx - atan Bx))) (4.E52, 4.E62)."""
    y = _mf_arg(b, e, x)
    return _cos_atan(y) if c == 1.0 else math.cos(c * math.atan(y))


@_jit
def _kya_load(p, fz, g, dpi):
    """sin(PKY4 atan(Fz / (Fz0' (PKY2 + PKY5 g^2)(1 + PPY2 dpi)))), the load curve of Kya (4.E25);
    for PKY4 = 2 (MF 5.2, the book file) as sin(2 atan z) = 2z / (1 + z^2)."""
    z = (fz / (p[L.LFZO] * p[L.FNOMIN])) / ((p[L.PKY2] + p[L.PKY5] * g * g) * (1.0 + p[L.PPY2] * dpi))
    if p[L.PKY4] == 2.0:
        return 2.0 * z / (1.0 + z * z)
    return math.sin(p[L.PKY4] * math.atan(z))


@_jit
def _kya(p, g, dpi, kyl):
    """Cornering stiffness Kya (4.E25) from its load curve ``kyl`` (``_kya_load``)."""
    fz0p = p[L.LFZO] * p[L.FNOMIN]
    return p[L.PKY1] * fz0p * (1.0 + p[L.PPY1] * dpi) * (1.0 - p[L.PKY3] * abs(g)) * kyl * p[L.LKY]


@_jit
def _fy0(p, fz, alpha, g, dfz, dpi, ws, is52, kyl):
    """Pure lateral force (4.E19-4.E30). ``g`` is the (scaled) camber, ``kyl`` = ``_kya_load`` at g.
    Returns Fy0, muy, Kya, By, Cy, SHy, SVy."""
    kya = _kya(p, g, dpi, kyl)
    if is52:
        svyg = fz * (p[L.PVY3] + p[L.PVY4] * dfz) * g * p[L.LMUY]
        shy = (p[L.PHY1] + p[L.PHY2] * dfz) * p[L.LHY] + p[L.PHY3] * g
    else:
        svyg = fz * (p[L.PVY3] + p[L.PVY4] * dfz) * g * p[L.LKYC] * p[L.LMUY]
        kyg0 = fz * (p[L.PKY6] + p[L.PKY7] * dfz) * (1.0 + p[L.PPY5] * dpi) * p[L.LKYC]
        shy = (p[L.PHY1] + p[L.PHY2] * dfz) * p[L.LHY] + (kyg0 * g - svyg) / (kya + EPS * _sgn1(kya))
    svy = (fz * (p[L.PVY1] + p[L.PVY2] * dfz) * p[L.LVY] * p[L.LMUY] + svyg) * ws
    shy *= ws
    ay = alpha + shy
    cy = p[L.PCY1] * p[L.LCY]
    muy = ((p[L.PDY1] + p[L.PDY2] * dfz) * (1.0 + p[L.PPY3] * dpi + p[L.PPY4] * dpi * dpi)
           * (1.0 - p[L.PDY3] * g * g) * p[L.LMUY])
    dy = muy * fz
    ey = (p[L.PEY1] + p[L.PEY2] * dfz) * (1.0 + p[L.PEY5] * g * g - (p[L.PEY3] + p[L.PEY4] * g)
                                           * _sgn1(ay)) * p[L.LEY]
    ey = min(ey, 1.0)
    by = kya / (cy * dy + EPS * _sgn1(dy))
    return _mf(by, cy, dy, ey, ay) + svy, muy, kya, by, cy, shy, svy


@_jit
def mf_steady(p, fz, kappa, alpha, gamma, vx, pressure, omega, mode, out):
    """Evaluate the Magic Formula at one operating point; writes ``out[L.O_*]`` (SI, ISO W axes).

    ``mode``: MODE_STEADY or MODE_TRANSIENT (see module ``transient``). Below VXLOW the shifts,
    trail and residual torque fade with a cosine weight; in MODE_STEADY the slips also fade
    linearly, so standstill gives finite (zero-slip) forces with no division by vx.

    Written for speed (issue 5: < 1 us): transcendental calls dominate, so cos(atan x) and
    sin(2 atan x) are algebraic, terms whose factor is exactly zero are skipped, Fy0 at zero camber
    reuses the cambered one where equal. ``tests/tire_mf_reference.py`` is the plain form it must
    reproduce to round-off.
    """
    if p[L._LAYOUT_HASH] != L.LAYOUT_HASH:
        raise ValueError("tyre parameter array does not match this kernel's layout "
                         "(stale numba cache? delete src/judder/tire/__pycache__)")
    is52 = p[L.FITTYP] == 6
    fz0 = p[L.FNOMIN]
    r0 = p[L.UNLOADED_RADIUS]
    v0 = p[L.LONGVL]
    vxlow = p[L.VXLOW]
    fz_in = fz
    kappa_in = kappa
    fz = max(fz, 0.0)
    if pressure <= 0.0:
        pressure = p[L.INFLPRES]
    if p[L._USE_LIMITS] != 0.0:
        fz = min(fz, p[L.FZMAX])
        kappa = min(max(kappa, p[L.KPUMIN]), p[L.KPUMAX])
        alpha = min(max(alpha, p[L.ALPMIN]), p[L.ALPMAX])
        gamma = min(max(gamma, p[L.CAMMIN]), p[L.CAMMAX])
        pressure = min(max(pressure, p[L.PRESMIN]), p[L.PRESMAX])
    avx = abs(vx)
    ws = 1.0   # smooth low-speed weight of shifts and Mz terms (cosine, MF-Tyre)
    if avx < vxlow:
        ws = 0.5 * (1.0 - math.cos(math.pi * avx / vxlow))
        if mode == MODE_STEADY:
            kappa *= avx / vxlow
    tan_a = math.tan(alpha)
    vsy = tan_a * avx
    if mode == MODE_STEADY and avx + abs(vsy) < vxlow:
        alpha *= (avx + abs(vsy)) / vxlow
        tan_a = math.tan(alpha)
        vsy = tan_a * avx
    fz0p = p[L.LFZO] * fz0
    dfz = (fz - fz0p) / fz0p
    dpi = (pressure - p[L.NOMPRES]) / p[L.NOMPRES]
    lmux = p[L.LMUX]  # 4.E7; A_mu = 1 (4.E8) so lambda' = lambda*
    if p[L.LMUV] != 0.0:
        lmux /= 1.0 + p[L.LMUV] * math.sqrt((kappa * avx) ** 2 + vsy * vsy) / v0
    gx = gamma * p[L.LGAX] if is52 else gamma
    gy = gamma * p[L.LGAY] if is52 else gamma
    gz = gamma * p[L.LGAZ] if is52 else gamma
    cos_ap = vx / (math.sqrt(vx * vx + vsy * vsy) + EPS)  # cos(alpha'), 4.E6; < 0 when reversing

    # --- pure longitudinal (4.E9-4.E18) ---
    cx = p[L.PCX1] * p[L.LCX]
    mux = ((p[L.PDX1] + p[L.PDX2] * dfz) * (1.0 + p[L.PPX3] * dpi + p[L.PPX4] * dpi * dpi)
           * (1.0 - p[L.PDX3] * gx * gx) * lmux)
    dx = mux * fz
    kxk = fz * (p[L.PKX1] + p[L.PKX2] * dfz)
    if p[L.PKX3] != 0.0:
        kxk *= math.exp(p[L.PKX3] * dfz)
    kxk = kxk * (1.0 + p[L.PPX1] * dpi + p[L.PPX2] * dpi * dpi) * p[L.LKX]
    bx = kxk / (cx * dx + EPS * _sgn1(dx))
    shx = (p[L.PHX1] + p[L.PHX2] * dfz) * p[L.LHX] * ws
    svx = fz * (p[L.PVX1] + p[L.PVX2] * dfz) * p[L.LVX] * lmux * ws
    kx = kappa + shx
    ex = min((p[L.PEX1] + p[L.PEX2] * dfz + p[L.PEX3] * dfz * dfz)
             * (1.0 - p[L.PEX4] * np.sign(kx)) * p[L.LEX], 1.0)
    fx0 = _mf(bx, cx, dx, ex, kx) + svx

    # --- pure lateral; the gamma = 0 variant feeds the 6.x aligning torque (4.E32, 4.E74) ---
    kyl = _kya_load(p, fz, gy, dpi)
    fy0, muy, kya, by, cy, shy, svy = _fy0(p, fz, alpha, gy, dfz, dpi, ws, is52, kyl)
    fy0_g0 = fy0
    if not is52 and gy != 0.0:
        kyl0 = kyl if p[L.PKY5] == 0.0 else _kya_load(p, fz, 0.0, dpi)
        fy0_g0 = _fy0(p, fz, alpha, 0.0, dfz, dpi, ws, is52, kyl0)[0]

    # --- combined slip, cosine weighting functions (4.E50-4.E67); G(shift) = 1 for a zero shift ---
    exa = min(p[L.REX1] + p[L.REX2] * dfz, 1.0)
    shxa = p[L.RHX1]
    bxa = (p[L.RBX1] + p[L.RBX3] * gx * gx) * _cos_atan(p[L.RBX2] * kappa) * p[L.LXAL]
    gxa = _wf(bxa, p[L.RCX1], exa, alpha + shxa)
    if shxa != 0.0:
        gxa /= _wf(bxa, p[L.RCX1], exa, shxa)
    fx = gxa * fx0
    shyk = p[L.RHY1] + p[L.RHY2] * dfz
    eyk = min(p[L.REY1] + p[L.REY2] * dfz, 1.0)
    byk = (p[L.RBY1] + p[L.RBY4] * gy * gy) * _cos_atan(p[L.RBY2] * (alpha - p[L.RBY3])) * p[L.LYKA]
    gyk = _wf(byk, p[L.RCY1], eyk, kappa + shyk)
    if shyk != 0.0:
        gyk /= _wf(byk, p[L.RCY1], eyk, shyk)
    dvyk = muy * fz * (p[L.RVY1] + p[L.RVY2] * dfz + p[L.RVY3] * gy) * _cos_atan(p[L.RVY4] * alpha)
    svyk = 0.0
    if dvyk != 0.0:
        svyk = dvyk * math.sin(p[L.RVY5] * math.atan(p[L.RVY6] * kappa)) * p[L.LVYKA] * ws
    fy = gyk * fy0 + svyk
    # radii here: MF 6.2's loaded-radius solve is a long serial chain that can overlap the moments
    rw, re, rl, rho, om = radii(p, fz, fx, fy, gamma, omega, vx, kappa_in, dpi)

    # --- aligning torque: trail (A58, A60, 4.E41, 4.E44) and residual torque (4.E45-4.E47) ---
    lmuy = p[L.LMUY]
    sht = p[L.QHZ1] + p[L.QHZ2] * dfz + (p[L.QHZ3] + p[L.QHZ4] * dfz) * gz
    kya_p = kya + EPS * _sgn1(kya)
    alr = alpha + shy + svy / kya_p
    alt = alpha + sht
    dt = ((p[L.QDZ1] + p[L.QDZ2] * dfz) * (1.0 - p[L.PPZ1] * dpi)
          * (1.0 + p[L.QDZ3] * gz + p[L.QDZ4] * gz * gz) * fz * (r0 / fz0p) * p[L.LTR])
    bt = ((p[L.QBZ1] + p[L.QBZ2] * dfz + p[L.QBZ3] * dfz * dfz) * (1.0 + p[L.QBZ4] * gz + p[L.QBZ5] * abs(gz))
          * p[L.LKY] / lmuy)
    ct = p[L.QCZ1]
    qe = p[L.QEZ4] + p[L.QEZ5] * gz
    et = p[L.QEZ1] + p[L.QEZ2] * dfz + p[L.QEZ3] * dfz * dfz
    if qe != 0.0:
        et *= 1.0 + qe * (2.0 / math.pi) * math.atan(bt * ct * alt)
    et = min(et, 1.0)
    lkzc = 1.0 if is52 else p[L.LKZC]
    cos_a = _cos_atan(tan_a) if abs(alpha) <= 0.5 * math.pi else math.cos(alpha)
    dr = (fz * r0 * ((p[L.QDZ6] + p[L.QDZ7] * dfz) * p[L.LRES]
                     + ((p[L.QDZ8] + p[L.QDZ9] * dfz) * (1.0 + p[L.PPZ2] * dpi)
                        + (p[L.QDZ10] + p[L.QDZ11] * dfz) * abs(gz)) * gz * lkzc)
          * lmuy * _sgn1(vx) * cos_a)
    br = p[L.QBZ9] * p[L.LKY] / lmuy + p[L.QBZ10] * by * cy
    # equivalent slips combine alpha with kappa (A54, A55)
    kr = (kxk / kya_p) * kappa
    alr_eq = math.atan(math.sqrt(math.tan(alr) ** 2 + kr * kr)) * np.sign(alr)
    alt_eq = math.atan(math.sqrt(math.tan(alt) ** 2 + kr * kr)) * np.sign(alt)
    s = r0 * (p[L.SSZ1] + p[L.SSZ2] * fy / fz0 + (p[L.SSZ3] + p[L.SSZ4] * dfz) * gz) * p[L.LS]
    mzr = dr * _cos_atan(br * alr_eq) * ws
    trail = dt * _wf(bt, ct, et, alt_eq) * cos_ap * ws
    if is52:
        mz = -trail * (fy - svyk) + mzr + s * fx
    else:
        mz = -trail * gyk * fy0_g0 + mzr + s * fx

    # --- overturning moment (Besselink draft eq. 49, = A47 + QSX12..14) ---
    fyn = fy / fz0
    mxs = (p[L.QSX1] * p[L.LVMX] - p[L.QSX2] * gamma * (1.0 + p[L.PPMX1] * dpi)
           - p[L.QSX12] * gamma * abs(gamma) + p[L.QSX3] * fyn)
    if p[L.QSX4] != 0.0:
        mxs += (p[L.QSX4] * math.cos(p[L.QSX5] * math.atan((p[L.QSX6] * fz / fz0) ** 2))
                * math.sin(p[L.QSX7] * gamma + p[L.QSX8] * math.atan(p[L.QSX9] * fyn)))
    if p[L.QSX10] != 0.0:
        mxs += p[L.QSX10] * math.atan(p[L.QSX11] * fz / fz0) * gamma
    mx = r0 * fz * p[L.LMX] * mxs + r0 * fy * p[L.LMX] * (p[L.QSX13] + p[L.QSX14] * abs(gamma))

    # --- rolling resistance (A48); sign follows vx through a sine ramp below VXLOW ---
    vr = vx / v0
    my = (-r0 * fz0 * p[L.LMY] * (p[L.QSY1] + p[L.QSY2] * fx / fz0 + p[L.QSY3] * abs(vr) + p[L.QSY4] * vr ** 4
                                  + (p[L.QSY5] + p[L.QSY6] * fz / fz0) * gamma * gamma))
    my *= fz / fz0 if p[L.QSY7] == 1.0 else (fz / fz0) ** p[L.QSY7]
    if pressure == p[L.INFLPRES]:
        my *= p[L._MY_PRES]   # (INFLPRES/NOMPRES)^QSY8, from the loader
    elif p[L.QSY8] != 0.0:
        my *= (pressure / p[L.NOMPRES]) ** p[L.QSY8]
    if avx < vxlow:   # at and above VXLOW the ramp is sin(+-pi/2) = +-1 exactly
        my *= math.sin(0.5 * math.pi * min(max(vx / vxlow, -1.0), 1.0))
    elif vx < 0.0:
        my = -my

    sx, sy = _relax(p, fz, gamma, dfz, dpi, kxk, kya)
    out[L.O_FX] = fx
    out[L.O_FY] = fy
    out[L.O_FZ] = max(fz_in, 0.0)
    out[L.O_MX] = mx
    out[L.O_MY] = my
    out[L.O_MZ] = mz
    out[L.O_RE] = re
    out[L.O_RL] = rl
    out[L.O_RHO] = rho
    out[L.O_MUX] = mux
    out[L.O_MUY] = muy
    out[L.O_KXK] = kxk
    out[L.O_KYA] = kya
    out[L.O_TRAIL] = trail
    out[L.O_MZR] = mzr
    out[L.O_OMEGA] = om
    out[L.O_SIGMA_X] = sx
    out[L.O_SIGMA_Y] = sy


@_jit
def _relax(p, fz, gamma, dfz, dpi, kxk, kya):
    """Relaxation lengths: MF 6.x sigma = |K/C| (A19), MF 5.2 PTX/PTY formulas; fallback R0."""
    mode = p[L._RELAX_MODE]
    r0 = p[L.UNLOADED_RADIUS]
    fz0 = p[L.FNOMIN]
    if mode == 2:
        cxs = p[L.LONGITUDINAL_STIFFNESS] * (1.0 + p[L.PCFX1] * dfz + p[L.PCFX2] * dfz * dfz) \
            * (1.0 + p[L.PCFX3] * dpi)
        cys = p[L.LATERAL_STIFFNESS] * (1.0 + p[L.PCFY1] * dfz + p[L.PCFY2] * dfz * dfz) \
            * (1.0 + p[L.PCFY3] * dpi)
        return abs(kxk / cxs), abs(kya / cys)
    if mode == 1:
        fz0p = p[L.LFZO] * fz0
        sx = p[L.PTX1] + p[L.PTX2] * dfz
        if p[L.PTX3] != 0.0:
            sx *= math.exp(-p[L.PTX3] * dfz)
        sx = sx * p[L.LSGKP] * r0 * fz / fz0
        z = fz / (p[L.PTY2] * fz0p)
        sy = p[L.PTY1] * (2.0 * z / (1.0 + z * z)) * (1.0 - p[L.PKY3] * abs(gamma)) * r0 * p[L.LFZO] * p[L.LSGAL]
        return abs(sx), abs(sy)
    return r0, r0


@_jit
def _eval_many(p, fz, kappa, alpha, gamma, vx, pressure, omega, mode, out):
    row = np.empty(L.N_OUT)
    for i in range(fz.shape[0]):
        mf_steady(p, fz[i], kappa[i], alpha[i], gamma[i], vx[i], pressure[i], omega[i], mode, row)
        out[:, i] = row


def evaluate(params, fz, kappa=0.0, alpha=0.0, gamma=0.0, vx=16.7, pressure=0.0, omega=np.nan,
             mode: int = MODE_STEADY) -> dict[str, np.ndarray]:
    """Vectorised Magic Formula: broadcast the inputs, return a dict of arrays (see OUT_NAMES).

    ``params`` is a ``TireParameters`` or a flat ``p`` array. Units SI, angles rad, ISO W axes.
    """
    p = params.p if hasattr(params, "p") else np.asarray(params, dtype=np.float64)
    arrs = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in
                                 (fz, kappa, alpha, gamma, vx, pressure, omega)])
    shape = arrs[0].shape
    flat = [np.ascontiguousarray(a.ravel()) for a in arrs]
    out = np.empty((L.N_OUT, flat[0].size))
    args = (p, *flat, int(mode), out)
    from judder.mbs import aot  # the ahead-of-time build's when there is one: no Numba
    (aot.entry("mf_eval_many", args) or _eval_many)(*args)
    return {name: out[i].reshape(shape) for i, name in enumerate(L.OUT_NAMES)}


@_jit
def relaxation_lengths(p, fz, gamma, pressure):
    """(sigma_x, sigma_y) [m] at zero slip for load ``fz``, camber, pressure (<= 0: INFLPRES)."""
    is52 = p[L.FITTYP] == 6
    fz = max(fz, 0.0)
    if pressure <= 0.0:
        pressure = p[L.INFLPRES]
    fz0p = p[L.LFZO] * p[L.FNOMIN]
    dfz = (fz - fz0p) / fz0p
    dpi = (pressure - p[L.NOMPRES]) / p[L.NOMPRES]
    kxk = fz * (p[L.PKX1] + p[L.PKX2] * dfz)
    if p[L.PKX3] != 0.0:
        kxk *= math.exp(p[L.PKX3] * dfz)
    kxk = kxk * (1.0 + p[L.PPX1] * dpi + p[L.PPX2] * dpi * dpi) * p[L.LKX]
    g = gamma * p[L.LGAY] if is52 else gamma
    kya = _kya(p, g, dpi, _kya_load(p, fz, g, dpi))
    return _relax(p, fz, gamma, dfz, dpi, kxk, kya)
