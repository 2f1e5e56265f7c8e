"""Disc brake between the knuckle (i) and the wheel (j): a dry-friction torque about the spin axis
(z of the frame fixed in the knuckle); the reaction goes into the knuckle, the judder path.

Torque capacity (paper J Eq. 14-15 plus DTV), never negative:
  ``M = value + scale u[input] + sum_k dM_k sin(phi_k) + mu r_eff faces sum_k dF_k sin(n_k theta + ph_k)``
- BTV, ``btv_mode: order`` (default): ``phi_k = n_k theta + phase_k``, theta the wheel's turn relative
  to the knuckle (an internal state integrating the relative spin rate: any number of turns), so the
  excitation follows wheel speed and stops with the wheel; ``btv_mode: time``: ``phi_k = 2 pi f_k t +
  phase_k``, the paper's fixed-frequency form. Left and right wheels differ by ``phase``.
- ``btv_reference`` (a torque; default none): the BTV follows the mean torque, each ``dM_k``
  multiplied by ``(value + scale u) / btv_reference``, so ``dM_k`` is the amplitude at that mean
  torque and the ratio dM/M stays the same while the mean torque changes (a thickness variation's
  torque variation is proportional to the clamp force);
- DTV: a pad-force variation ``dF_k sin(n_k theta + phase_k)`` times the friction coefficient, the
  effective radius and the number of friction faces (2 for a floating calliper).

Friction: LuGre-type bristle state z (rad of stick deflection), without the Stribeck term:
  ``z' = w - sigma0 |w| z / M``,  ``T = sigma0 z + sigma1 exp(-(w/w_d)^2) z' + sigma2 w`` (against
  the spin). The bristle damping sigma1 fades out with slip speed (w_d = ``stick_velocity``, as
  Canudas de Wit et al. suggest): in sliding z' ~ M'/sigma0 would otherwise add a quadrature torque
  sigma1 M'/sigma0 to the BTV (4 % at 15 Hz with the defaults); w_d = 1 rad/s (1 km/h) keeps the
  bristle damped while a stopping wheel springs back on its stick deflection.
While sliding, z settles at M/sigma0 sign(w) within M/(sigma0 |w|) seconds and T = M sign(w): the
torque follows the capacity without chatter and without a sign switch. At standstill z' = w: the
bristle is a stiff torsion spring (sigma0) with damping (sigma1), so a braked wheel under an
external torque below M holds still at a deflection T/sigma0 (no drift for a constant load, no
chattering torque). A tanh-regularised Coulomb law cannot do this: it lets a stopped wheel creep.
Defaults: sigma0 = 1e5 N*m/rad (1 mrad of stick deflection per 100 N*m, pad shear and calliper
compliance), sigma1 = 300 N*m*s/rad (about 0.5 of critical for a 1 kg*m^2 wheel on sigma0).
Brake force distribution: ``judder.elements.brake_system.brake_system``.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import axial_torque, axis_rate
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.bushing import frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Angle, Force, Length, Number, Q, RotDamping, RotStiffness, Torque
from judder.model.schema import Orientation, PointRef, Strict
from judder.units import to_si

MAX_TERMS = 4
O_REF = 32 + 7 * MAX_TERMS   # fp column of btv_reference
_EPS = 1e-3   # N*m added to the capacity so z' stays defined with the brake released


class BTVTerm(Strict):
    order: Number = 1.0
    amplitude: Torque
    phase: Angle = 0.0
    frequency: Q("frequency") = 0.0   # btv_mode "time" only


class DTVTerm(Strict):
    order: Number = 1.0
    amplitude: Force
    phase: Angle = 0.0


class DiscBrakeSpec(Strict):
    type: Literal["disc_brake"]
    i: str                  # knuckle
    j: str                  # wheel
    position: PointRef
    orientation: Orientation | None = None
    value: Any = 0.0
    input: str | None = None
    scale: Number = 1.0
    btv: list[BTVTerm] = []
    btv_mode: Literal["order", "time"] = "order"
    btv_reference: Torque | None = None
    dtv: list[DTVTerm] = []
    friction_coefficient: Number = 0.4
    effective_radius: Length = 0.11
    faces: Number = 2.0
    stick_stiffness: RotStiffness = 1e5
    stick_damping: RotDamping = 300.0
    stick_velocity: Q("angular_velocity") = 1.0
    viscous: RotDamping = 0.0

    @model_validator(mode="after")
    def _check(self):
        if len(self.btv) > MAX_TERMS or len(self.dtv) > MAX_TERMS:
            raise ValueError(f"at most {MAX_TERMS} BTV and {MAX_TERMS} DTV terms")
        if self.btv_reference is not None and self.btv_reference <= 0:
            raise ValueError("btv_reference must be a positive torque")
        if self.stick_stiffness <= 0 or self.stick_damping < 0 or self.viscous < 0 or self.stick_velocity <= 0:
            raise ValueError("stick_stiffness must be positive, damping not negative")
        try:
            self.__dict__["value"] = to_si(self.value, "torque")
        except Exception as exc:
            raise ValueError(getattr(exc, "reason", str(exc))) from None
        return self

    def input_refs(self) -> list[str]:
        return [self.input] if self.input else []


def pack(spec: DiscBrakeSpec, ctx) -> Packed:
    fp = frame_fp(spec, ctx) + [spec.value, spec.scale, 1.0 if spec.btv_mode == "time" else 0.0,
                                spec.friction_coefficient * spec.effective_radius * spec.faces,
                                spec.stick_stiffness, spec.stick_damping, spec.viscous, spec.stick_velocity]
    for k in range(MAX_TERMS):
        b = spec.btv[k] if k < len(spec.btv) else None
        fp += [b.order, b.amplitude, b.phase, 2 * math.pi * b.frequency] if b else [0.0] * 4
    for k in range(MAX_TERMS):
        d = spec.dtv[k] if k < len(spec.dtv) else None
        fp += [d.order, d.amplitude, d.phase] if d else [0.0] * 3
    fp += [spec.btv_reference or 0.0]
    ip = [ctx.input(spec.input) if spec.input else -1, len(spec.btv), len(spec.dtv)]
    lever = max(spec.effective_radius, 1e-3)
    return Packed(ip=ip, fp=fp, n_states=2, state_names=["theta", "bristle"], y0=[0.0, 0.0],
                  state_scales=[1e-8 / lever, 1e-8 / lever],
                  outputs=["theta", "spin_rate", "capacity", "torque", "bristle"],
                  output_units=["rad", "rad/s", "N*m", "N*m", "rad"], nonsmooth=True)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        w = axis_rate(kin, bi, bj, f[6:15], a)
        s = ip[e, IP_STATE]
        th = y[s]
        z = y[s + 1]
        M = f[24]
        m = ip[e, N_COMMON]
        if m >= 0:
            M += f[25] * u[m]
        timed = f[26] > 0.5
        g = 1.0
        if f[O_REF] > 0.0:       # BTV proportional to the mean torque
            g = max(M, 0.0) / f[O_REF]
        for k in range(ip[e, N_COMMON + 1]):
            o = 32 + 4 * k
            phi = f[o + 3] * t + f[o + 2] if timed else f[o] * th + f[o + 2]
            M += g * f[o + 1] * math.sin(phi)
        for k in range(ip[e, N_COMMON + 2]):
            o = 32 + 4 * MAX_TERMS + 3 * k
            M += f[27] * f[o + 1] * math.sin(f[o] * th + f[o + 2])
        if M < 0.0:
            M = 0.0
        zd = w - f[28] * abs(w) * z / (M + _EPS)
        r = w / f[31]
        T = f[28] * z + f[29] * math.exp(-r * r) * zd + f[30] * w
        ydot[s] = w
        ydot[s + 1] = zd
        axial_torque(F, bi, bj, -T, a)
        q = ip[e, IP_OUT]
        eout[q] = th
        eout[q + 1] = w
        eout[q + 2] = M
        eout[q + 3] = T
        eout[q + 4] = z


FAMILY = Family(name="disc_brake", tags=("disc_brake",), schema=DiscBrakeSpec, kernel=kernel, pack=pack,
                n_ip=3, n_fp=33 + 7 * MAX_TERMS, doc=__doc__, role="brake")

