"""The brush contact of paper S's brush-and-ring tyre in time (BRIT): tread elements with their own
deflection states, on a wheel or on a ring tyre's belt, from a ``type: brush_ring`` file.

Geometry, road and vertical load as the Magic Formula ``tire`` (``judder.tire.contact``; the load
law is the file's ``vertical`` block, ``Fz = C_z rho + C_z2 rho^2 + d_z rho_dot`` with ``rho = R0 -
Rl``). The patch (half length ``a``, half width ``b`` from the load, as BRST) holds ``rows`` lateral
rows of ``elements`` nodes at the cell centres ``x_k = a - (k + 1/2) 2a/elements`` (normalised
positions: the nodes stretch with the patch). Each node carries the tread deflection ``e = (e_x,
e_y)`` of the element passing there (an Eulerian grid), so the tread obeys the transport equation

    de/dt = De/Dt + V (e_up - e) / dl,        V = omega Re (the belt's speed through the patch),

with ``De/Dt`` the element law of ``judder.tire.brush`` (stick, or slide on the falling friction
law), ``e_up`` the upstream node (zero at the leading edge: an element enters undeflected) and
``dl`` the distance to it (upwind). Over a step of the integrator, ``e_k = a_k + beta de/dt`` at the
new time is one backward-Euler element step from ``(a_k/beta + V e_up/dl) / (1/beta + V/dl)`` of
length ``1 / (1/beta + V/dl)``: marched from the leading edge, every node is solved once, directly,
however many cells an element crosses in the step (no sub-cycling is needed; the upwind scheme is
stable for any step). In steady state the march is BRST's, node for node, so the dynamic tyre run to
steady state equals BRST on the same grid (the stationary twin, ``judder.tire.brst``). The sliding
flag of the hysteresis is carried along the march as in BRST (no state of its own).

These states are always solved by the element over the step (``Family.always_local``: there are
``2 rows elements`` of them and their time scale, ``dl/V``, is far below the step); the body
columns of the Jacobian carry their tangent. Statics and linearisation (``loc[0] = 0``) see them as
ordinary ODE states, the rate taken as that of a backward-Euler step of ``ODE_STEP`` (1e-7 s,
below every time scale of the tread: ``dl/V`` is 5e-5 s at 30 m/s).

Base slip of a node at ``(x, y)``: ``(vx - omega Re - psi y, vsy + psi x)``, ``vsy`` the lateral
velocity of the wheel material at the contact point, ``psi`` the base's turn rate about the normal:
the wheel carrier's yaw rate plus the camber spin ``omega (Re/R0) sin(gamma) (1 - eps_gamma)`` (BRST's
``V_c/R0``). Forces on the wheel at the contact point as the ``tire`` element: Fx, Fy from the
stresses, Fz, ``Mx = sum y dFz``, ``My = -sum x dFz`` (no rolling resistance: the brush has none),
``Mz = sum ((x + e_x) tau_y - (y + e_y) tau_x) dx``. ``Re = R0 - rho/3`` as BRST.
Friction: a road friction map is read under every element (its ground position in the patch); a
uniform road's friction is the contact point's. Reductions (docs/tyres.md): the road's height and
slope are the contact point's (a cleat is enveloped only by the ramp of its edges), no rolling
resistance, the nodes follow the patch length quasi-statically.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from judder.elements._geom import apply_contact, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.tire_mf import GroundContact
from judder.errors import ModelError
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.tire import brst as S
from judder.tire import brush as B
from judder.tire.contact import cross, road_plane, road_velocity
from judder.tire.road import pack_road, road_eval

OUTPUTS = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "kappa", "alpha", "gamma", "vx", "vsx", "vsy", "omega",
           "Re", "Rl", "deflection", "cp_x", "cp_y", "cp_z", "mu", "s", "half_length", "half_width", "adhesion",
           "non_unique"]
UNITS = ["N", "N", "N", "N*m", "N*m", "N*m", "", "rad", "rad", "m/s", "m/s", "m/s", "rad/s", "m", "m", "m",
         "m", "m", "m", "", "m", "m", "m", "", ""]
N_OUT = len(OUTPUTS)
B_N_OUT, B_N_FRICTION = B.N_OUT, B.N_FRICTION    # scratch sizes: literal globals
ODE_STEP = 1e-7          # s: the tread's rate outside the integrator (statics, linearisation)
N_IP = 10                # bp offset, road offset, elements, rows, 4 inputs, node outputs, friction map (0/1)
# per node with ``node_outputs`` (brst.PROF_NAMES: the per-element view of BRST's profile)
NODE_UNITS = ("m", "m", "m", "m", "N/m", "N/m", "", "N/m", "m/s", "")
N_FP = 9                 # centre (3), spin axis (3), friction scale, vertical damping, ODE step


class TireBrushSpec(GroundContact):
    """``file``: a ``type: brush_ring`` YAML file; or ``tir``: a ``.tir`` file whose fit
    ``<stem>.brush.yaml`` beside it is the file (the naming ``judder tire fit`` ships). ``elements``,
    ``rows``: the grid in time (default the file's). ``ring_residual``: the contact of a ring tyre
    (``wheel`` the belt): the vertical law softened so that ring and contact in series keep the
    file's vertical stiffness (the file's ring block gives the ring's). The rest: ``GroundContact``."""
    type: Literal["tire_brush"]
    file: str | None = None
    tir: str | None = None
    elements: int | None = Field(default=None, ge=2, le=400)
    rows: int | None = Field(default=None, ge=1, le=9)
    ring_residual: bool = False
    node_outputs: bool = False        # per node: position, deflection, stress, sliding, load, speed, mu

    @model_validator(mode="after")
    def _check(self):
        if (self.file is None) == (self.tir is None):
            raise ValueError("give one of 'file' (a brush_ring file) or 'tir' (its <stem>.brush.yaml is used)")
        return self


def brush_path(spec: TireBrushSpec) -> Path:
    if spec.file is not None:
        return Path(spec.file)
    t = Path(spec.tir)
    return t.with_name(t.stem + ".brush.yaml")


def pack(spec: TireBrushSpec, ctx) -> Packed:
    from judder.elements.tire_mf import side_of
    from judder.tire.brush_file import load_brush
    field = f"elements.{ctx.element_name}"
    path = brush_path(spec)
    if not path.is_file():
        raise ModelError(f"brush tyre file {str(path)!r} not found" + ("" if spec.file else
                         f" (tir: looks for {path.name} beside the .tir; run judder tire fit)"),
                         field=field + (".file" if spec.file else ".tir"))
    tire = load_brush(path)
    bp = tire.bp.copy()
    bp[S.K_YAW] = bp[S.K_CAMBER] = 0.0     # the ring is a body here, not BRST's steady turn
    if spec.elements is not None:
        bp[S.NX] = spec.elements
    if spec.rows is not None:
        bp[S.NROWS] = spec.rows
    if spec.ring_residual:
        if tire.ring is None:
            raise ModelError(f"{path.name} has a rigid ring: ring_residual needs its ring block", field=field
                             + ".ring_residual")
        kz = tire.ring["stiffness"]["vertical"]
        if not kz > bp[S.CZ]:
            raise ModelError(f"the ring's vertical stiffness {kz:g} N/m must exceed the file's {bp[S.CZ]:g} N/m",
                             field=field + ".ring_residual")
        sc = kz / (kz - bp[S.CZ])          # 1/C_res = 1/C - 1/k_ring; the quadratic term alike
        bp[S.CZ] *= sc
        bp[S.CZ2] *= sc
    try:
        a_left, _ = side_of(spec.spin_axis, spec.forward)
    except ValueError as exc:
        raise ModelError(str(exc), field=field + ".spin_axis") from None
    R0 = ctx.poses[spec.wheel][1]
    s = ctx.local_point(spec.wheel, ctx.point(spec.center))
    try:
        road = pack_road(spec.road)
    except ModelError as exc:
        exc.field = exc.field or field + ".road"
        raise
    ins = [spec.road.height_input, *spec.road.velocity_inputs, spec.road.height_rate_input]
    nx, nr = int(bp[S.NX]), int(bp[S.NROWS])
    fmap = not isinstance(spec.road.friction, (int, float))   # a friction map: read under every element
    ip = [0, len(bp), nx, nr] + [ctx.input(n) if n else -1 for n in ins] + [int(spec.node_outputs), int(fmap)]
    fp = list(s) + list(R0.T @ a_left) + [spec.friction, tire.spec.vertical.damping, ODE_STEP]
    names = [f"r{j}_n{k}_e{c}" for j in range(nr) for k in range(nx) for c in "xy"]
    outputs, units = list(OUTPUTS), list(UNITS)
    if spec.node_outputs:
        outputs += [f"r{j}_n{k}_{q}" for j in range(nr) for k in range(nx) for q in S.PROF_NAMES]
        units += list(NODE_UNITS) * (nr * nx)
    return Packed(ip=ip, fp=fp, n_states=len(names), state_names=names, outputs=outputs,
                  output_units=units, tab=list(bp) + road, tab_slots=[0, 1], nonsmooth=True)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout, loc):
    C = scratch(3)
    vC = scratch(3)
    aC = scratch(3)
    res = scratch(B_N_OUT)
    el = scratch(4)
    fr = scratch(B_N_FRICTION)
    pn = scratch(400)          # the line load per node (elements <= 400), the same in every row
    limn = scratch(400)        # its static friction limit mu(0, p) p
    dmn = scratch(400)         # p min(dmu/ds(0), 0): the slide speed's uniqueness bound
    beta = loc[0]
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        ob = ip[e, N_COMMON]
        orr = ip[e, N_COMMON + 1]
        nx = ip[e, N_COMMON + 2]
        nr = ip[e, N_COMMON + 3]
        bp = tab[ob:ob + S.SIZE]
        k = ip[e, N_COMMON + 4]
        dh = u[k] if k >= 0 else 0.0
        vb0, vb1, vb2 = road_velocity(tab, orr, ip, e, N_COMMON + 4, u)
        body_point(kin, bj, fp[e, 0:3], C, vC, aC)
        R = kin[bj, 3:12]
        a0 = R[0] * fp[e, 3] + R[1] * fp[e, 4] + R[2] * fp[e, 5]
        a1 = R[3] * fp[e, 3] + R[4] * fp[e, 4] + R[5] * fp[e, 5]
        a2 = R[6] * fp[e, 3] + R[7] * fp[e, 4] + R[8] * fp[e, 5]
        ok, px, py, rl, cosg, mu, n0, n1, n2, x0, x1, x2, d0, d1, d2 = road_plane(tab, orr, C, a0, a1, a2, t, dh)
        o = ip[e, IP_OUT]
        st = ip[e, IP_STATE]
        ns = 2 * nx * nr
        h_ = beta if beta > 0.0 else fp[e, 8]
        r0 = bp[S.R0]
        rho = r0 - rl
        if not ok or rho <= 0.0:   # off the road (or lying flat): the tread relaxes to zero at once
            n_o = N_OUT + (len(S.PROF_NAMES) * nx * nr if ip[e, N_COMMON + 8] == 1 else 0)
            for q in range(n_o):
                eout[o + q] = 0.0
            for q in range(ns):
                ydot[st + q] = -(loc[1 + st + q] if beta > 0.0 else y[st + q]) / h_
            if ok:
                eout[o + 14] = rl
                eout[o + 15] = rho
            continue
        y0, y1, y2 = cross(n0, n1, n2, x0, x1, x2)
        sg = min(max(a0 * n0 + a1 * n1 + a2 * n2, -1.0), 1.0)
        gamma = math.asin(sg)
        w0, w1, w2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
        omega = w0 * a0 + w1 * a1 + w2 * a2
        wn = w0 * n0 + w1 * n1 + w2 * n2
        vc0, vc1, vc2 = vC[0] - vb0, vC[1] - vb1, vC[2] - vb2
        vx = vc0 * x0 + vc1 * x1 + vc2 * x2
        r0_, r1_, r2_ = aC[0] + rl * d0, aC[1] + rl * d1, aC[2] + rl * d2   # COM -> contact point
        c0, c1, c2 = cross(w0, w1, w2, r0_, r1_, r2_)
        vsy = ((kin[bj, 12] + c0 - vb0) * y0 + (kin[bj, 13] + c1 - vb1) * y1
               + (kin[bj, 14] + c2 - vb2) * y2)
        rho_dot = -(vc0 * n0 + vc1 * n1 + vc2 * n2) / cosg
        fz = max(bp[S.CZ] * rho + bp[S.CZ2] * rho * rho + fp[e, 7] * rho_dot, 0.0)
        ha, hb = S.patch_size(bp, rho)
        re = r0 - rho / 3.0
        vbelt = omega * re
        vsx = vx - vbelt
        psi = wn - omega * sg + omega * (re / r0) * sg * (1.0 - bp[S.EPS_GAMMA])
        wrow = 1.0 / nr
        el[B.EL_CX] = bp[S.CPX] * wrow
        el[B.EL_CY] = bp[S.CPY] * wrow
        el[B.EL_DX] = bp[S.DPX] * wrow
        el[B.EL_DY] = bp[S.DPY] * wrow
        sc = fp[e, 6] * mu
        for q in range(B.N_FRICTION):
            fr[q] = bp[S.FR + q]
        fr[B.F_MU_ST] *= sc
        fr[B.F_MU_SL] *= sc
        fr[B.F_P_REF] = bp[S.P_REF] * 2.0 * hb * wrow
        dx = 2.0 * ha / nx
        nodes = ip[e, N_COMMON + 8] == 1
        fmap = ip[e, N_COMMON + 9] == 1
        fwd = vbelt >= 0.0
        av = abs(vbelt)
        for kn in range(nx):
            pk = fz * S.shape(bp, (ha - (kn + 0.5) * dx) / ha) / ha * wrow
            pn[kn] = pk
            mu0, dmu0, _ = B.friction(0.0, max(pk, 0.0), fr)
            limn[kn] = mu0 * pk
            dmn[kn] = pk * min(dmu0, 0.0)
        ry = fr[B.F_R_Y]
        hyst = 1.0 - fr[B.F_HYST]
        # the step's weights: the first node is half a cell from the edge, the others a cell apart
        ih = 1.0 / h_
        rr0 = av / (0.5 * dx)
        rr1 = av / dx
        heff0 = 1.0 / (ih + rr0)
        heff1 = 1.0 / (ih + rr1)
        kx0 = el[B.EL_CX] * heff0 + el[B.EL_DX]
        ky0 = el[B.EL_CY] * heff0 + el[B.EL_DY]
        kx1 = el[B.EL_CX] * heff1 + el[B.EL_DX]
        ky1 = el[B.EL_CY] * heff1 + el[B.EL_DY]
        kmin0 = min(kx0, ky0 / (ry * ry))
        kmin1 = min(kx1, ky1 / (ry * ry))
        fxs = fys = mzs = mxs = mys = 0.0
        stick = 0.0
        n_nu = 0
        for j in range(nr):
            yj = -hb + (2.0 * j + 1.0) * hb * wrow
            eux = 0.0      # an element enters undeflected at the leading edge
            euy = 0.0
            sl = 0.0
            x_prev = ha if fwd else -ha
            for kk in range(nx):
                kn = kk if fwd else nx - 1 - kk
                x = ha - (kn + 0.5) * dx
                xm = 0.5 * (x + x_prev)
                p = pn[kn]
                i = st + 2 * (j * nx + kn)
                if beta > 0.0:
                    ax_ = loc[1 + i]
                    ay_ = loc[2 + i]
                else:
                    ax_ = y[i]
                    ay_ = y[i + 1]
                rr = rr0 if kk == 0 else rr1
                heff = heff0 if kk == 0 else heff1
                e0x = (ax_ * ih + rr * eux) * heff
                e0y = (ay_ * ih + rr * euy) * heff
                vsn_x = vsx - psi * yj
                vsn_y = vsy + psi * xm
                # most elements stick: the element step's stick branch written out (its numbers to
                # the bit), the full step only for those that slide or might (brush.element_step)
                kx = kx0 if kk == 0 else kx1
                ky = ky0 if kk == 0 else ky1
                tx = el[B.EL_CX] * e0x - kx * vsn_x
                ty = el[B.EL_CY] * e0y - ky * vsn_y
                t1 = ty / ry
                tn = math.sqrt(tx * tx + t1 * t1)
                lim0 = limn[kn]
                dm = dmn[kn]
                if fmap:     # the road's friction under this element, not at the contact point
                    gx = px + x * x0 + yj * y0
                    gy = py + x * x1 + yj * y1
                    scn = fp[e, 6] * road_eval(tab, orr, gx, gy, t, dh)[3]
                    fr[B.F_MU_ST] = bp[S.FR + B.F_MU_ST] * scn
                    fr[B.F_MU_SL] = bp[S.FR + B.F_MU_SL] * scn
                    mu0, dmu0, _ = B.friction(0.0, max(p, 0.0), fr)
                    lim0 = mu0 * p
                    dm = p * min(dmu0, 0.0)
                if p > 0.0 and tn <= lim0 and (sl == 0.0 or tn == 0.0
                                               or (kmin0 if kk == 0 else kmin1) + dm > 0.0):
                    eux = e0x - heff * vsn_x
                    euy = e0y - heff * vsn_y
                    sl = 1.0 if (sl != 0.0 and tn >= hyst * lim0) else 0.0
                    spd = 0.0
                    mun = lim0 / p
                else:
                    status = B.element_step_noscan(e0x, e0y, sl, vsn_x, vsn_y, heff, p, el, fr, res)
                    if status == B.NON_UNIQUE:
                        n_nu += 1
                    eux = res[B.E_X]
                    euy = res[B.E_Y]
                    sl = res[B.SLIDING]
                    tx = res[B.TAU_X]
                    ty = res[B.TAU_Y]
                    spd = res[B.SPEED]
                    mun = res[B.MU]
                ydot[i] = (eux - ax_) / h_
                ydot[i + 1] = (euy - ay_) / h_
                fxs += dx * tx
                fys += dx * ty
                mzs += dx * ((x + eux) * ty - (yj + euy) * tx)
                mxs += dx * yj * p
                mys -= dx * x * p
                if sl == 0.0:
                    stick += dx * wrow
                if nodes:
                    q = o + N_OUT + len(S.PROF_NAMES) * (j * nx + kn)
                    eout[q] = x
                    eout[q + 1] = yj
                    eout[q + 2] = eux
                    eout[q + 3] = euy
                    eout[q + 4] = tx
                    eout[q + 5] = ty
                    eout[q + 6] = sl
                    eout[q + 7] = p
                    eout[q + 8] = spd
                    eout[q + 9] = mun
                x_prev = x
        pz = C[2] + rl * d2
        apply_contact(F, kin, bi, bj, fxs, fys, fz, mxs, mys, mzs, x0, x1, x2, y0, y1, y2, n0, n1, n2,
                      r0_, r1_, r2_, px, py, pz)
        kappa = -vsx / max(abs(vx), 0.1)
        alpha = math.atan2(vsy, max(abs(vx), 0.1))
        vals = (fxs, fys, fz, mxs, mys, mzs, kappa, alpha, gamma, vx, vsx, vsy, omega, re, rl, rho, px, py, pz,
                sc, px - tab[orr + 7] * t, ha, hb, stick / (2.0 * ha), float(n_nu))
        for q in range(N_OUT):
            eout[o + q] = vals[q]


FAMILY = Family(name="tire_brush", tags=("tire_brush",), schema=TireBrushSpec, kernel=kernel, pack=pack,
                n_ip=N_IP, n_fp=N_FP, doc=__doc__, role="tyre", local=True, always_local=True)


def __getattr__(name):     # the sample element of judder.bench / the element contract, on first use
    if name == "BENCH_SPEC":
        from judder.tire import default_tire_path
        return {"type": "tire_brush", "wheel": "b", "tir": str(default_tire_path()), "center": [0, 0, 0.29],
                "elements": 20, "rows": 2}
    raise AttributeError(name)
