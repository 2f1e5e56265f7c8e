"""Rack-and-pinion mesh with backlash (paper J Eq. 9-13), between the pinion (i) and the rack (j).

The pinion turns on a revolute joint in the rack housing and the rack slides in a translational
joint of the housing; this element is the tooth contact between them, so the pinion angle and the
rack travel are separate degrees of freedom. Frame (``position``, ``orientation``), fixed in the rack:
z = pinion axis, x = rack axis, oriented so that a positive pinion turn about z drives the rack to +x.

- pinion angle theta: an internal state integrating (w_pinion - w_rack) . z (the rack cannot turn in
  its housing beyond joint compliance, so this is the pinion's turn in the housing); any number of
  turns, no wrapping;
- rack travel x = (p_rack - c_pinion) . x_axis (points coincident at the design pose, centre of mesh);
- relative tooth displacement q = R_p theta - x; contact when |q| >= d/2 (Eq. 10), penetration
  p = |q| - d/2 and force along q (Eq. 13):
  ``F = K (p/(d/2))^n + C dV (p/(d/2))^(n+1)``, dV the penetration rate; F is kept >= 0 (teeth push,
  never pull while separating).

The force derives from the potential V(q): on the rack +F x_axis at its point (plus the couple that
keeps angular momentum), on the pinion -F x_axis at its centre and the torque -R_p F about z. The
housing takes the reaction through the pinion bearing and the rack guide (the joints).

Defaults: Table 2's K = 100 N and C = 20 N s/m give 0.8 N at a full backlash of penetration, far
below any rack load (the rack would pass through the teeth). A steel tooth pair has about
14 N/(mm um) per mm face width (ISO 6336 single-pair stiffness c'), ~2e8 N/m for a 15 mm rack; in
series with pinion-shaft bending and the rack yoke the mesh gives 1e7-1e8 N/m. The default takes the
soft end, 1e7 N/m as the secant stiffness at p = d/2 (K = k_mesh d/2 = 1250 N), with n = 1.5 so
force and slope start at zero (smooth contact onsets for the implicit integrator) and C = 5e3 N s/m.
Give ``K`` (and ``n``, ``C``) to use the paper's values.

**Spring-loaded yoke** (``yoke_preload`` above 0; ``backlash`` must then be 0): the yoke presses the
rack into the pinion with the preload P, so both tooth flanks stay in mesh; the tangential tooth
force's separating component ``F tan(alpha)`` (alpha the pressure angle) pushes the rack back against
the yoke. Quasi-static, massless yoke (its travel y, 0 <= y <= c the yoke clearance), per flank the
tangential mesh stiffness k (``mesh_stiffness``):
- both flanks in mesh while |F| <= P / tan(alpha): ``F = 2 k q`` (up to ``q_s = P / (2 k tan(alpha))``);
- beyond, the unloaded flank lifts, the yoke moves back over its clearance, the loaded flank follows
  the wedge: slope ``k_p = (k_y / tan^2 alpha) k / (k_y / tan^2 alpha + k)`` (k_y ``yoke_stiffness``)
  over ``w = c tan(alpha)`` of tooth travel;
- the yoke on its plug (y = c): one flank, slope k. The free play between the flanks is then the
  gear's real clearance ``2 c tan(alpha)`` (0.01-0.06 mm for c = 0.013-0.076 mm), not a free gap.
The kinks are rounded over ``0.05 min(q_s, w)`` (odd, C-infinity: the implicit integrator's Newton
sees no switch); the damping is ``(C / k) dF/dq`` times the tooth rate (proportional to the local
stiffness: both flanks damp in mesh, little while the yoke moves). Output ``yoke_lift`` is y.

**Rack friction** (``friction_force``, or ``preload_torque`` = the pinion turning torque of the
service manuals, giving ``friction_force = preload_torque / pinion_radius``): the yoke's and the
rack bushing's Coulomb friction on the rack's travel against the pinion centre (the housing),
``-F_f tanh(x' / v_s)`` (v_s ``friction_velocity``), reacted at the pinion centre: a steady rack
travel needs F_f, turning the pinion needs F_f R_p. Below v_s it acts as a stiff viscous damper
(the linear model sees F_f / v_s), as the column bearing's friction. The integrator tracks it as
a second law in its Newton matrix (outputs ``rack_rate``, ``friction_slope`` = dF/dx'), beside the
tooth force. Defaults: no yoke, no friction (the backlash law above, unchanged).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._geom import add_force, add_torque, body_frame, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.bushing import frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Angle, Damping, Force, Length, Number, Stiffness, Torque, Velocity
from judder.model.schema import Orientation, PointRef, Strict


class RackPinionSpec(Strict):
    type: Literal["rack_pinion"]
    i: str                      # pinion
    j: str                      # rack
    position: PointRef
    orientation: Orientation | None = None
    pinion_radius: Length = 0.016606
    backlash: Length = 0.25e-3
    mesh_stiffness: Stiffness = 1e7
    K: Force | None = None      # paper's force coefficient; replaces mesh_stiffness * d/2
    n: Number = 1.5
    C: Damping = 5e3
    yoke_preload: Force = 0.0              # 0: no yoke (the backlash law)
    yoke_clearance: Length = 0.05e-3
    yoke_stiffness: Stiffness = 1e5
    pressure_angle: Angle = 0.3490658503988659    # 20 deg
    friction_force: Force | None = None
    preload_torque: Torque | None = None
    friction_velocity: Velocity = 1e-3

    @model_validator(mode="after")
    def _check(self):
        if self.yoke_preload < 0:
            raise ValueError("yoke_preload must not be negative (0: no yoke)")
        if self.yoke_preload > 0:
            if self.yoke_clearance <= 0 or self.yoke_stiffness < 0:
                raise ValueError("yoke_clearance must be positive and yoke_stiffness not negative")
            if self.backlash != 0:
                raise ValueError("with a yoke the backlash must be 0: the yoke clearance sets the play")
            if not 0.05 < self.pressure_angle < 0.8:
                raise ValueError("pressure_angle must lie between 3 and 45 deg")
        if self.friction_force and self.preload_torque:
            raise ValueError("give friction_force or preload_torque, not both")
        if min(self.friction_force or 0.0, self.preload_torque or 0.0) < 0 or self.friction_velocity <= 0:
            raise ValueError("friction must not be negative and friction_velocity must be positive")
        if self.pinion_radius <= 0 or self.backlash < 0:
            raise ValueError("pinion_radius must be positive and backlash not negative")
        if self.n < 1:
            raise ValueError("n must be >= 1")
        if self.C < 0 or self.mesh_stiffness <= 0 or (self.K is not None and self.K <= 0):
            raise ValueError("stiffness must be positive and C not negative")
        return self

    def force_coefficient(self) -> float:
        return self.K if self.K is not None else self.mesh_stiffness * 0.5 * self.backlash

    def rack_friction(self) -> float:
        """Breakaway (Coulomb) friction force on the rack [N]."""
        if self.preload_torque:
            return self.preload_torque / self.pinion_radius
        return self.friction_force or 0.0

    def yoke_law(self) -> dict[str, float]:
        """The yoke's tooth-force law: dual-flank limit q_s, end of the yoke travel q_e, slopes."""
        import math
        k, ta = self.mesh_stiffness, math.tan(self.pressure_angle)
        q_s = self.yoke_preload / (2 * k * ta)
        w = self.yoke_clearance * ta
        kw = self.yoke_stiffness / ta ** 2
        kp = kw * k / (kw + k) if kw > 0 else 0.0
        return dict(k=k, kp=kp, q_s=q_s, q_e=q_s + w, eps=0.05 * min(q_s, w), tan=ta,
                    force_dual=self.yoke_preload / ta)


def yoke_force(q, law: dict[str, float]):
    """The yoke law's tooth force at q (NumPy; the kernel's smooth form, for tests and figures)."""
    q = np.asarray(q, float)
    e = law["eps"]

    def r(x):
        return 0.5 * (x + np.sqrt(x * x + e * e))
    k, kp, qs, qe = law["k"], law["kp"], law["q_s"], law["q_e"]
    return 2 * k * q - (2 * k - kp) * (r(q - qs) - r(-q - qs)) + (k - kp) * (r(q - qe) - r(-q - qe))


def pack(spec: RackPinionSpec, ctx) -> Packed:
    half = 0.5 * spec.backlash
    ref = half if half > 0 else 1e-3  # with no backlash the law needs some length scale
    fp = frame_fp(spec, ctx) + [spec.pinion_radius, half, ref, spec.force_coefficient(), spec.n, spec.C]
    yoke = spec.yoke_preload > 0
    ff = spec.rack_friction()
    law = spec.yoke_law() if yoke else dict.fromkeys(("k", "kp", "q_s", "q_e", "eps", "tan"), 0.0)
    fp += [law["k"], law["kp"], law["q_s"], law["q_e"], law["eps"], law["tan"], ff, spec.friction_velocity]
    # forces added to the tooth force and to the friction (the integrator's unit-force evaluations)
    fp += [0.0, 0.0]
    # dx_rate and the law's slopes dF/d(dx), dF/d(dx_rate): the integrator tracks them in its Newton
    # matrix between Jacobians (Packed.tangent; a closing tooth contact's stiffness jumps); with
    # friction also the rack's rate and the friction's slope, a second tracked law (it acts along the
    # rack alone, without the tooth force's pinion torque: its own B), whose slope falls from F_f/v_s
    # to almost nothing as the rack breaks away
    outputs = ["theta", "x_rack", "dx", "penetration", "force", "pinion_torque", "dx_rate", "mesh_stiffness",
               "mesh_damping"]
    units = ["rad", "m", "m", "m", "N", "N*m", "m/s", "N/m", "N*s/m"]
    extended = yoke or ff > 0
    if extended:
        outputs, units = outputs + ["yoke_lift", "friction"], units + ["m", "N"]
    laws = [(0, 2, 6, 7, 8, 38)]
    if ff > 0:
        outputs, units = outputs + ["rack_rate", "friction_slope"], units + ["m/s", "N*s/m"]
        laws.append((0, 1, 11, -1, 12, 39))     # F(x, x'): no slope in x (-1)
    return Packed(ip=[int(yoke) + 2 * int(extended) + 4 * int(ff > 0)], fp=fp, n_states=1, state_names=["theta"],
                  y0=[0.0], state_scales=[1e-8 / spec.pinion_radius], outputs=outputs, output_units=units,
                  nonsmooth=not yoke, tangent=laws if ff > 0 else laws[0])


@njit(inline="always")
def _ramp(x, e):
    """Smooth ramp max(x, 0) rounded over e, and its slope."""
    h = math.sqrt(x * x + e * e)
    return 0.5 * (x + h), 0.5 * (1.0 + x / h)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    pc = scratch(3)
    pr = scratch(3)
    vc = scratch(3)
    vr = scratch(3)
    ac = scratch(3)
    ar = scratch(3)
    M = scratch(9)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        body_point(kin, bi, f[0:3], pc, vc, ac)      # pinion centre
        body_point(kin, bj, f[3:6], pr, vr, ar)      # rack point
        body_frame(kin, bj, f[15:24], M)             # rack frame: x = rack axis, z = pinion axis
        ex0, ex1, ex2 = M[0], M[3], M[6]
        az0, az1, az2 = M[2], M[5], M[8]
        d0, d1, d2 = pr[0] - pc[0], pr[1] - pc[1], pr[2] - pc[2]
        w0, w1, w2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
        x = d0 * ex0 + d1 * ex1 + d2 * ex2
        # x' = (v_r - v_c) . e + d . (w_r x e)
        xd = ((vr[0] - vc[0]) * ex0 + (vr[1] - vc[1]) * ex1 + (vr[2] - vc[2]) * ex2
              + d0 * (w1 * ex2 - w2 * ex1) + d1 * (w2 * ex0 - w0 * ex2) + d2 * (w0 * ex1 - w1 * ex0))
        wrel = (kin[bi, 15] - w0) * az0 + (kin[bi, 16] - w1) * az1 + (kin[bi, 17] - w2) * az2
        k = ip[e, IP_STATE]
        ydot[k] = wrel
        Rp, half, ref, K, n, C = f[24], f[25], f[26], f[27], f[28], f[29]
        q = Rp * y[k] - x
        qd = Rp * wrel - xd
        Fq = 0.0
        kq = 0.0                 # dFq/dq and dFq/dq'
        cq = 0.0
        mode = ip[e, N_COMMON]
        lift = 0.0
        if mode & 1:
            # spring-loaded yoke: both flanks in mesh up to q_s, the yoke's travel to q_e, one flank beyond
            km, kp, qs, qe, eps, ta = f[30], f[31], f[32], f[33], f[34], f[35]
            r1, s1 = _ramp(q - qs, eps)
            r2, s2 = _ramp(-q - qs, eps)
            r3, s3 = _ramp(q - qe, eps)
            r4, s4 = _ramp(-q - qe, eps)
            Fq = 2.0 * km * q - (2.0 * km - kp) * (r1 - r2) + (km - kp) * (r3 - r4)
            slope = 2.0 * km - (2.0 * km - kp) * (s1 + s2) + (km - kp) * (s3 + s4)
            Fq += C / km * slope * qd
            kq = slope                           # the damping term's change with q left out
            cq = C / km * slope
            lift = (r1 + r2 - r3 - r4) / ta      # yoke travel y = tooth travel past q_s over tan(alpha)
            pen = 0.0
        else:
            pen = abs(q) - half
            if pen > 0.0:
                sg = 1.0 if q > 0.0 else -1.0
                r = pen / ref
                mag = K * r ** n + C * (sg * qd) * r ** (n + 1.0)
                if mag > 0.0:
                    Fq = sg * mag
                    kq = (K * n * r ** (n - 1.0) + C * (sg * qd) * (n + 1.0) * r ** n) / ref
                    cq = C * r ** (n + 1.0)
            else:
                pen = 0.0
        Fq += f[38]
        Ft = Fq
        fr = 0.0
        fs = 0.0
        if f[36] > 0.0:          # rack friction against the pinion centre (the housing)
            th = math.tanh(xd / f[37])
            fr = -f[36] * th + f[39]
            fs = -f[36] / f[37] * (1.0 - th * th)      # dfr/dx'
            Ft = Fq + fr
        # generalised force F = dV/dq: rack +F e at its point, pinion -F e at its centre and -Rp F about z
        add_force(F, bj, Ft * ex0, Ft * ex1, Ft * ex2, ar[0], ar[1], ar[2])
        add_force(F, bi, -Ft * ex0, -Ft * ex1, -Ft * ex2, ac[0], ac[1], ac[2])
        T = Rp * Fq
        add_torque(F, bi, -T * az0, -T * az1, -T * az2)
        # on the rack: +Rp F about z and F e x d (balances the offset of the force pair)
        add_torque(F, bj, T * az0 + Ft * (ex1 * d2 - ex2 * d1), T * az1 + Ft * (ex2 * d0 - ex0 * d2),
                   T * az2 + Ft * (ex0 * d1 - ex1 * d0))
        o = ip[e, IP_OUT]
        eout[o] = y[k]
        eout[o + 1] = x
        eout[o + 2] = q
        eout[o + 3] = pen
        eout[o + 4] = Fq
        eout[o + 5] = -T
        eout[o + 6] = qd
        eout[o + 7] = kq
        eout[o + 8] = cq
        if mode & 2:
            eout[o + 9] = lift
            eout[o + 10] = fr
        if mode & 4:
            eout[o + 11] = xd
            eout[o + 12] = fs


FAMILY = Family(name="rack_pinion", tags=("rack_pinion",), schema=RackPinionSpec, kernel=kernel, pack=pack,
                n_ip=1, n_fp=40, doc=__doc__)
