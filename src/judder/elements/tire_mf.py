"""Magic Formula tyre: a wheel body on the road (ground), forces from a ``.tir`` file.

Geometry (single point contact, ISO/TYDEX W axes): the road height and slopes at the point below the
wheel centre C give a local road plane with normal n (two passes: the second at the contact point
found by the first). With the wheel spin axis a (pointing to the left of the heading),
``x_c = a x n`` (heading in the road plane), ``y_c = n x x_c``, wheel-plane "down" ``d = a x x_c``,
inclination ``sin(gamma) = a . n``. Loaded radius ``Rl`` = distance from C along d to the plane,
contact point ``P = C + Rl d``, deflection ``rho = R_omega - Rl``.

Vertical load: the MF loaded-radius relation (``Q_FZ1``, ``Q_FZ2``, ``Q_V2``, ``PFZ1``; MF 6.2 with
its camber terms) without the ``Q_FCX``/``Q_FCY`` terms (they would make Fz depend on Fx, Fy: an
algebraic loop), plus ``VERTICAL_DAMPING`` times the deflection rate; zero when ``rho <= 0`` and
never negative (lift-off, no adhesion).

Slips: ``vx`` = wheel-centre velocity along x_c, ``vsx = vx - omega Re`` (omega = wheel angular
velocity about a, Re the MF effective rolling radius at the load), ``vsy`` = velocity of the wheel
material point at P along y_c; all relative to the road surface. ``slip: transient`` (default):
first-order relaxation states (``judder.tire.transient``), regular at standstill. ``slip: steady``:
``kappa = -vsx / max(|vx|, VXLOW)``, ``tan(alpha) = vsy/|vx|`` reduced below VXLOW as MF-Tyre does.

Forces Fx x_c + Fy y_c + Fz n and moments Mx x_c + My y_c + Mz n act on the wheel at P, the
reaction on ground. Mounted on the side opposite to the file's ``TYRESIDE`` (default LEFT) the
characteristics are mirrored (``Fy, Mx, Mz`` of ``-alpha, -gamma`` negated) unless
``mirror_side: false``. ``ring_residual: true``: the contact of a rigid-ring tyre, ``wheel`` its belt
(``judder.elements.tire_ring``), with the residual stiffnesses of ``judder.tire.ring``. See
docs/tyres.md.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from judder.elements._geom import apply_contact, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.errors import ModelError
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Dir3, Number, Q
from judder.model.schema import GROUND, PointRef, Strict
from judder.tire import _layout as L
from judder.tire.contact import cross, road_plane, road_velocity
from judder.tire.mf import MODE_TRANSIENT, mf_steady
from judder.tire.radii import _fz62
from judder.tire.road import FlatRoad, RoadSpec, pack_road
from judder.tire.transient import slip_derivatives

OUTPUTS = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "kappa", "alpha", "gamma", "vx", "vsx", "vsy", "omega",
           "Re", "Rl", "deflection", "cp_x", "cp_y", "cp_z", "mu", "s"]
UNITS = ["N", "N", "N", "N*m", "N*m", "N*m", "", "rad", "rad", "m/s", "m/s", "m/s", "rad/s", "m", "m", "m",
         "m", "m", "m", "", "m"]
N_OUT = len(OUTPUTS)
SIZE = L.SIZE
MF_N_OUT = L.N_OUT     # a scratch size: a literal global


class GroundContact(Strict):
    """What every tyre contact element shares (``tire``, ``tire_brush``): its wheel (or a ring
    tyre's belt) on the ground, ``center`` the wheel centre at the design pose, ``spin_axis`` and
    ``forward`` ground directions there (the spin axis may point either way; its side of
    ``forward`` says whether the wheel is a left or right one), the road and a friction scale."""
    wheel: str
    center: PointRef
    spin_axis: Dir3 = (0.0, 1.0, 0.0)
    forward: Dir3 = (1.0, 0.0, 0.0)
    road: RoadSpec = Field(default_factory=FlatRoad)
    friction: Number = 1.0

    @model_validator(mode="after")
    def _friction_not_negative(self):
        if self.friction < 0:
            raise ValueError("friction must not be negative")
        return self

    def input_refs(self) -> list[str]:
        return self.road.input_refs()

    @property
    def i(self) -> str:
        return GROUND

    @property
    def j(self) -> str:
        return self.wheel


class TireSpec(GroundContact):
    """``tir``: a ``.tir`` file (``{file: ...}`` or a path); the rest: ``GroundContact``."""
    type: Literal["tire"]
    tir: str
    pressure: Q("pressure") = 0.0         # <= 0: the file's INFLPRES
    slip: Literal["transient", "steady"] = "transient"
    vertical_damping: Damping | None = None
    mirror_side: bool = True
    parameters: dict[str, float] = Field(default_factory=dict)   # overrides of .tir values (SI)
    # the contact of a rigid-ring tyre (``wheel`` is the belt, docs/tyres.md): the residual springs in
    # series with the ring (judder.tire.ring), so ring + contact keep the file's static stiffnesses
    ring_residual: bool = False

    @model_validator(mode="after")
    def _check(self):
        if self.vertical_damping is not None and self.vertical_damping < 0:
            raise ValueError("vertical_damping must not be negative")
        return self


def side_of(spin_axis, forward) -> tuple[np.ndarray, str]:
    """(the spin axis turned to point left of ``forward``, 'LEFT' or 'RIGHT' for the given one)."""
    a = np.asarray(spin_axis, float)
    f = np.asarray(forward, float)
    if np.linalg.norm(a) < 1e-12 or np.linalg.norm(f) < 1e-12:
        raise ValueError("spin_axis and forward must not be zero")
    a = a / np.linalg.norm(a)
    s = float(np.cross(a, [0.0, 0.0, 1.0]) @ f)
    if abs(s) < 1e-6 * np.linalg.norm(f):
        raise ValueError("the spin axis must not be vertical or along 'forward'")
    return (a if s > 0 else -a), ("LEFT" if s > 0 else "RIGHT")


def pack(spec: TireSpec, ctx) -> Packed:
    from judder.tire.params import load_tir
    field = f"elements.{ctx.element_name}"
    P = load_tir(spec.tir)
    if spec.parameters:
        P = P.replace(**spec.parameters)
    try:
        a_left, side = side_of(spec.spin_axis, spec.forward)
    except ValueError as exc:
        raise ModelError(str(exc), field=field + ".spin_axis") from None
    R0 = ctx.poses[spec.wheel][1]
    s = ctx.local_point(spec.wheel, ctx.point(spec.center))
    tyreside = str(P.strings.get("TYRESIDE", "LEFT")).strip().upper()
    mirror = spec.mirror_side and tyreside in ("LEFT", "RIGHT") and tyreside != side
    try:
        road = pack_road(spec.road)
    except ModelError as exc:
        exc.field = exc.field or field + ".road"
        raise
    ins = [spec.road.height_input, *spec.road.velocity_inputs, spec.road.height_rate_input]
    transient = spec.slip == "transient"
    c = P["VERTICAL_DAMPING"] if spec.vertical_damping is None else spec.vertical_damping
    vscale = 1.0
    if spec.ring_residual:
        from judder.tire.ring import ring_parameters
        r = ring_parameters(P)
        # tangential: the relaxation lengths K/C from the residual C (series with the ring's k_x, k_y);
        # vertical: the file's load law at a deflection scaled by k_res_z/Cz (exact for a linear law,
        # the nominal-load tangent otherwise); Re keeps the file's Cz
        P = P.replace(LONGITUDINAL_STIFFNESS=r.residual[0], LATERAL_STIFFNESS=r.residual[1])
        vscale = r.residual[2] / P["VERTICAL_STIFFNESS"]
    ip = [0, SIZE, int(transient), int(mirror)] + [ctx.input(n) if n else -1 for n in ins]
    fp = list(s) + list(R0.T @ a_left) + [spec.friction, spec.pressure, c, vscale]
    return Packed(ip=ip, fp=fp, n_states=2 if transient else 0,
                  state_names=["u_kappa", "v_tan_alpha"] if transient else [],
                  outputs=list(OUTPUTS), output_units=list(UNITS), tab=list(P.p) + road,
                  tab_slots=[0, 1], nonsmooth=True)


@njit(cache=False)
def vertical_force(p, rho, rho_dot, rl, rw, gamma, omega, dpi, c):
    """Elastic MF load for deflection rho plus damping; 0 when rho <= 0, never negative."""
    if rho <= 0.0:
        return 0.0
    if p[L.FITTYP] == 62:
        fz = _fz62(p, rl, 0.0, 0.0, gamma, omega, rw, dpi)
    else:
        x = rho / p[L.UNLOADED_RADIUS]
        fz = ((p[L._QFZ1] * x + p[L.Q_FZ2] * x * x)
              * (1.0 + p[L.Q_V2] * p[L.UNLOADED_RADIUS] * abs(omega) / p[L.LONGVL])
              * (1.0 + p[L.PFZ1] * dpi) * p[L.FNOMIN])
    return max(fz + c * rho_dot, 0.0)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    C = scratch(3)
    vC = scratch(3)
    aC = scratch(3)
    pl = scratch(SIZE)
    mf = scratch(MF_N_OUT)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        op = ip[e, N_COMMON]
        orr = ip[e, N_COMMON + 1]
        transient = ip[e, N_COMMON + 2] == 1
        msign = -1.0 if ip[e, N_COMMON + 3] == 1 else 1.0
        k = ip[e, N_COMMON + 4]
        dh = u[k] if k >= 0 else 0.0
        vb0, vb1, vb2 = road_velocity(tab, orr, ip, e, N_COMMON + 4, u)
        pl[:] = tab[op:op + SIZE]
        body_point(kin, bj, f[0:3], C, vC, aC)
        R = kin[bj, 3:12]
        a0 = R[0] * f[3] + R[1] * f[4] + R[2] * f[5]
        a1 = R[3] * f[3] + R[4] * f[4] + R[5] * f[5]
        a2 = R[6] * f[3] + R[7] * f[4] + R[8] * f[5]
        # contact geometry: local road plane at the point below C, then at the contact point
        ok, px, py, rl, cosg, mu, n0, n1, n2, x0, x1, x2, d0, d1, d2 = road_plane(tab, orr, C, a0, a1, a2, t, dh)
        o = ip[e, IP_OUT]
        st = ip[e, IP_STATE]
        if not ok:   # wheel lying flat: no contact, relaxation states decay
            for q in range(N_OUT):
                eout[o + q] = 0.0
            if transient:
                ydot[st] = -y[st]
                ydot[st + 1] = -y[st + 1]
            continue
        y0, y1, y2 = cross(n0, n1, n2, x0, x1, x2)
        gamma = math.asin(min(max(a0 * n0 + a1 * n1 + a2 * n2, -1.0), 1.0))
        w0, w1, w2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
        omega = w0 * a0 + w1 * a1 + w2 * a2
        # velocities relative to the road surface
        vc0, vc1, vc2 = vC[0] - vb0, vC[1] - vb1, vC[2] - vb2
        vx = vc0 * x0 + vc1 * x1 + vc2 * x2
        r0_, r1_, r2_ = aC[0] + rl * d0, aC[1] + rl * d1, aC[2] + rl * d2   # COM -> contact point
        c0, c1, c2 = cross(w0, w1, w2, r0_, r1_, r2_)
        vsy = ((kin[bj, 12] + c0 - vb0) * y0 + (kin[bj, 13] + c1 - vb1) * y1
               + (kin[bj, 14] + c2 - vb2) * y2)
        # vertical load and radii
        pres = f[7] if f[7] > 0.0 else pl[L.INFLPRES]
        dpi = (pres - pl[L.NOMPRES]) / pl[L.NOMPRES]
        r0 = pl[L.UNLOADED_RADIUS]
        fz0 = pl[L.FNOMIN]
        rw = r0 * (pl[L.Q_RE0] + pl[L.Q_V1] * (omega * r0 / pl[L.LONGVL]) ** 2)
        rho = rw - rl
        rho_dot = -(vc0 * n0 + vc1 * n1 + vc2 * n2) / cosg
        if f[9] != 1.0:   # a ring tyre's residual spring: the load law at the scaled deflection
            fz = vertical_force(pl, f[9] * rho, rho_dot, rw - f[9] * rho, rw, gamma, omega, dpi, f[8])
        else:
            fz = vertical_force(pl, rho, rho_dot, rl, rw, gamma, omega, dpi, f[8])
        cz = pl[L.VERTICAL_STIFFNESS] * (1.0 + pl[L.PFZ1] * dpi)
        re = rw - (fz0 / cz) * (pl[L.DREFF] * math.atan(pl[L.BREFF] * fz / fz0) + pl[L.FREFF] * fz / fz0)
        vsx = vx - omega * re
        avx = abs(vx)
        if transient:
            uu, vv = y[st], y[st + 1]
            du, dv = slip_derivatives(pl, uu, vv, fz, vx, vsx, vsy, gamma, f[7])
            ydot[st] = du
            ydot[st + 1] = dv
            kappa, alpha = uu, math.atan(vv)
        else:
            vxlow = pl[L.VXLOW]
            kappa = -vsx / max(avx, vxlow)
            alpha = math.atan2(vsy, avx)
            if avx + abs(vsy) < vxlow:
                alpha *= (avx + abs(vsy)) / vxlow
        sc = f[6] * mu
        pl[L.LMUX] *= sc
        pl[L.LMUY] *= sc
        mf_steady(pl, fz, kappa, msign * alpha, msign * gamma, vx, f[7], omega, MODE_TRANSIENT, mf)
        fx, fy, mx, my, mz = mf[L.O_FX], msign * mf[L.O_FY], msign * mf[L.O_MX], mf[L.O_MY], msign * mf[L.O_MZ]
        pz = C[2] + rl * d2
        apply_contact(F, kin, bi, bj, fx, fy, fz, mx, my, mz, x0, x1, x2, y0, y1, y2, n0, n1, n2,
                      r0_, r1_, r2_, px, py, pz)
        vals = (fx, fy, fz, mx, my, mz, kappa, alpha, gamma, vx, vsx, vsy, omega, re, rl, rho, px, py, pz,
                sc, px - tab[orr + 7] * t)
        for q in range(N_OUT):
            eout[o + q] = vals[q]


FAMILY = Family(name="tire", tags=("tire",), schema=TireSpec, kernel=kernel, pack=pack,
                n_ip=8, n_fp=10, doc=__doc__, role="tyre")
