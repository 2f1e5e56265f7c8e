"""Steering-column bearing: friction torque and end stops about an axis between bodies i and j.

Axis: z of the frame (``position``, ``orientation``) fixed in i. The relative angle phi is an internal
state integrating (w_j - w_i) . z (no wrapping: a column turns more than one revolution lock to lock).

- friction: ``T_f = T_c tanh(w / w_s) + c w`` against the relative rate w. The tanh regularisation
  (velocity scale ``velocity_scale``, default 0.01 rad/s) keeps the right-hand side smooth for the
  implicit integrator; below w_s it acts as a stiff viscous damper, i.e. a slow creep instead of true
  stiction, which is harmless for a column driven by the road and the hands;
- end stops at ``stop_angles`` (min, max), measured from the design pose: beyond them the progressive
  torque ``k1 p + k2 p^2 + k3 p^3`` (p the overtravel in rad) plus ``stop_damping`` times the rate,
  faded in over the first ``stop_fade`` of overtravel so the torque stays continuous at contact.

Defaults: 0.5 N*m Coulomb (a column with two ball bearings and seals); stops off. Default stop
coefficients (0, 1e5, 1e6) reach about 400 N*m at 3 deg of overtravel, a stiff rack end stop seen at
the wheel.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import model_validator

from judder.elements._axial import axial_torque, axis_rate, poly_stop, smooth_coulomb
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, Family, Packed
from judder.elements.bushing import frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Angle, Q, RotDamping, Torque
from judder.model.schema import Orientation, PointRef, Strict

AngularVelocity = Q("angular_velocity")
_OFF = 1e9


class ColumnBearingSpec(Strict):
    type: Literal["column_bearing"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None
    friction_torque: Torque = 0.5
    velocity_scale: AngularVelocity = 0.01
    viscous: RotDamping = 0.0
    stop_angles: tuple[Angle, Angle] | None = None
    stop_coefficients: tuple[float, float, float] = (0.0, 1e5, 1e6)
    stop_damping: RotDamping = 20.0
    stop_fade: Angle = 1e-3

    @model_validator(mode="after")
    def _check(self):
        if self.friction_torque < 0 or self.viscous < 0 or self.stop_damping < 0:
            raise ValueError("friction, viscous and stop damping must not be negative")
        if self.velocity_scale <= 0 or self.stop_fade <= 0:
            raise ValueError("velocity_scale and stop_fade must be positive")
        if self.stop_angles is not None and not self.stop_angles[0] < 0 < self.stop_angles[1]:
            raise ValueError("stop_angles must be (min < 0, max > 0) about the design pose")
        if min(self.stop_coefficients) < 0:
            raise ValueError("stop coefficients must not be negative")
        return self


def pack(spec: ColumnBearingSpec, ctx) -> Packed:
    lo, hi = spec.stop_angles if spec.stop_angles is not None else (-_OFF, _OFF)
    fp = frame_fp(spec, ctx) + [spec.friction_torque, spec.velocity_scale, spec.viscous, lo, hi,
                                *spec.stop_coefficients, spec.stop_damping, spec.stop_fade,
                                0.0]   # a torque added to the law's (the integrator's unit-torque evaluation)
    return Packed(ip=[], fp=fp, n_states=1, state_names=["angle"], y0=[0.0], state_scales=[1e-7],  # 0.1 m lever
                  outputs=["angle", "rate", "friction_torque", "stop_torque", "torque", "stiffness", "damping"],
                  output_units=["rad", "rad/s", "N*m", "N*m", "N*m", "N*m/rad", "N*m*s/rad"],
                  tangent=(0, 0, 1, 5, 6, 34))   # the torque's slopes, tracked by the integrator


@njit(inline="always")
def stop_torque(phi, w, lo, hi, c1, c2, c3, cd, fade):
    """Restoring torque of the end stops (positive when pushing towards +phi)."""
    if phi > hi:
        p = phi - hi
        return -(poly_stop(p, c1, c2, c3) + cd * w * min(p / fade, 1.0))
    if phi < lo:
        p = lo - phi
        return poly_stop(p, c1, c2, c3) - cd * w * min(p / fade, 1.0)
    return 0.0


@njit(inline="always")
def stop_slopes(phi, w, lo, hi, c1, c2, c3, cd, fade):
    """d stop_torque / d phi and d stop_torque / d w."""
    if phi > hi:
        p = phi - hi
        r = 1.0 / fade if p < fade else 0.0
        return -(c1 + p * (2.0 * c2 + 3.0 * c3 * p) + cd * w * r), -cd * min(p / fade, 1.0)
    if phi < lo:
        p = lo - phi
        r = 1.0 / fade if p < fade else 0.0
        return -(c1 + p * (2.0 * c2 + 3.0 * c3 * p)) + cd * w * r, -cd * min(p / fade, 1.0)
    return 0.0, 0.0


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        w = axis_rate(kin, bi, bj, f[6:15], a)
        k = ip[e, IP_STATE]
        ydot[k] = w
        phi = y[k]
        tf = smooth_coulomb(w, f[24], f[25]) + f[26] * w
        ts = stop_torque(phi, w, f[27], f[28], f[29], f[30], f[31], f[32], f[33])
        T = ts - tf + f[34]               # on j about the axis
        axial_torque(F, bi, bj, T, a)
        ks, cs = stop_slopes(phi, w, f[27], f[28], f[29], f[30], f[31], f[32], f[33])
        ct = f[26]
        if f[24] != 0.0:
            th = math.tanh(w / f[25])
            ct += f[24] / f[25] * (1.0 - th * th)
        o = ip[e, IP_OUT]
        eout[o] = phi
        eout[o + 1] = w
        eout[o + 2] = tf
        eout[o + 3] = ts
        eout[o + 4] = T
        eout[o + 5] = ks
        eout[o + 6] = cs - ct


FAMILY = Family(name="column_bearing", tags=("column_bearing",), schema=ColumnBearingSpec, kernel=kernel,
                pack=pack, n_ip=0, n_fp=35, doc=__doc__)
