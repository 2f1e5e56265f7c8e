"""Wheel bearing: the wheel (j) spins on the knuckle (i) about the z axis of the bearing frame, with
stiff other directions, bearing drag and optional axial play.

- radial: ``k_r`` on the x and y offsets of the wheel centre in the knuckle's bearing frame;
- tilt: ``k_t`` on x_i . z_j and y_i . z_j (as the revolute ``joint``: products of axes need no angle,
  so the wheel may spin for ever);
- axial: ``k_a`` on the z offset; with ``axial_play`` e the force is zero for |dz| < e/2 and
  ``k_a p^2 / (p + p0)`` beyond it (p the overtravel, p0 = 1 um: force and slope continuous, slope
  k_a once p >> p0);
- drag: ``T = T_0 tanh(w / w_s) + c w`` against the spin rate (seals and rolling resistance of a hub
  unit, about 0.5-1 N*m; default 0.5 N*m, w_s = 0.1 rad/s).

Defaults: k_r = k_a = 1e8 N/m, k_t = 2e5 N*m/rad (a hub bearing unit: radial 1e8-5e8 N/m, tilt
1e3-3e3 N*m/deg = 0.6e5-1.7e5 N*m/rad and above; the translational value matches the ``joint``
default chosen for the implicit integrator's conditioning). Damping 1e3 N*s/m and 10 N*m*s/rad keep
the bearing's own kHz modes damped.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import axial_torque, smooth_coulomb
from judder.elements._geom import add_force, add_torque, body_frame, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.elements.bushing import frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Length, Q, RotDamping, RotStiffness, Stiffness, Torque
from judder.model.schema import Orientation, PointRef, Strict

_P0 = 1e-6


class WheelBearingSpec(Strict):
    type: Literal["wheel_bearing"]
    i: str                  # knuckle
    j: str                  # wheel
    position: PointRef
    orientation: Orientation | None = None
    radial_stiffness: Stiffness = 1e8
    axial_stiffness: Stiffness = 1e8
    tilt_stiffness: RotStiffness = 2e5
    damping: Damping = 1e3
    tilt_damping: RotDamping = 10.0
    axial_play: Length = 0.0
    drag_torque: Torque = 0.5
    velocity_scale: Q("angular_velocity") = 0.1
    viscous: RotDamping = 0.0

    @model_validator(mode="after")
    def _check(self):
        vals = (self.radial_stiffness, self.axial_stiffness, self.tilt_stiffness, self.damping,
                self.tilt_damping, self.axial_play, self.drag_torque, self.viscous)
        if min(vals) < 0:
            raise ValueError("stiffness, damping, play and drag must not be negative")
        if self.velocity_scale <= 0:
            raise ValueError("velocity_scale must be positive")
        return self


def pack(spec: WheelBearingSpec, ctx) -> Packed:
    fp = frame_fp(spec, ctx) + [spec.radial_stiffness, spec.axial_stiffness, spec.tilt_stiffness,
                                spec.damping, spec.tilt_damping, 0.5 * spec.axial_play, spec.drag_torque,
                                spec.velocity_scale, spec.viscous]
    return Packed(ip=[], fp=fp, outputs=["fx", "fy", "fz", "tilt_x", "tilt_y", "drag_torque", "spin_rate"],
                  output_units=["N", "N", "N", "N*m", "N*m", "N*m", "rad/s"])


@njit(inline="always")
def play_force(z, half, k):
    """Axial force for offset z with a dead band of +-half (C1 at the band edge)."""
    if z > half:
        p = z - half
        return k * p * p / (p + _P0)
    if z < -half:
        p = -half - z
        return -k * p * p / (p + _P0)
    return 0.0


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    Mi = scratch(9)
    Mj = scratch(9)
    pi = scratch(3)
    pj = scratch(3)
    vi = scratch(3)
    vj = scratch(3)
    ai = scratch(3)
    aj = scratch(3)
    g = scratch(3)
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        body_point(kin, bi, f[0:3], pi, vi, ai)
        body_point(kin, bj, f[3:6], pj, vj, aj)
        body_frame(kin, bi, f[6:15], Mi)
        body_frame(kin, bj, f[15:24], Mj)
        kr, ka, kt, c, ct, half, T0, ws, cv = f[24], f[25], f[26], f[27], f[28], f[29], f[30], f[31], f[32]
        d0, d1, d2 = pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]
        wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
        e0 = vj[0] - vi[0] - (wi1 * d2 - wi2 * d1)
        e1 = vj[1] - vi[1] - (wi2 * d0 - wi0 * d2)
        e2 = vj[2] - vi[2] - (wi0 * d1 - wi1 * d0)
        for k in range(3):   # offsets and rates in the knuckle's bearing frame
            xk = Mi[k] * d0 + Mi[3 + k] * d1 + Mi[6 + k] * d2
            xdk = Mi[k] * e0 + Mi[3 + k] * e1 + Mi[6 + k] * e2
            g[k] = (kr * xk if k < 2 else play_force(xk, half, ka)) + c * xdk
        f0 = Mi[0] * g[0] + Mi[1] * g[1] + Mi[2] * g[2]
        f1 = Mi[3] * g[0] + Mi[4] * g[1] + Mi[5] * g[2]
        f2 = Mi[6] * g[0] + Mi[7] * g[1] + Mi[8] * g[2]
        add_force(F, bj, -f0, -f1, -f2, aj[0], aj[1], aj[2])
        add_force(F, bi, f0, f1, f2, pj[0] - kin[bi, 0], pj[1] - kin[bi, 1], pj[2] - kin[bi, 2])
        dw0, dw1, dw2 = kin[bj, 15] - wi0, kin[bj, 16] - wi1, kin[bj, 17] - wi2
        o = ip[e, IP_OUT]
        b0, b1, b2 = Mj[2], Mj[5], Mj[8]            # spin axis of the wheel
        for m in range(2):                           # tilt: x_i . z_j = y_i . z_j = 0
            a0, a1, a2 = Mi[m], Mi[3 + m], Mi[6 + m]
            cc = a0 * b0 + a1 * b1 + a2 * b2
            n0, n1, n2 = b1 * a2 - b2 * a1, b2 * a0 - b0 * a2, b0 * a1 - b1 * a0
            s = kt * cc + ct * (dw0 * n0 + dw1 * n1 + dw2 * n2)
            add_torque(F, bi, s * n0, s * n1, s * n2)
            add_torque(F, bj, -s * n0, -s * n1, -s * n2)
            eout[o + 3 + m] = -s
        a[0], a[1], a[2] = Mi[2], Mi[5], Mi[8]
        w = dw0 * a[0] + dw1 * a[1] + dw2 * a[2]
        td = smooth_coulomb(w, T0, ws) + cv * w
        axial_torque(F, bi, bj, -td, a)
        eout[o] = -g[0]
        eout[o + 1] = -g[1]
        eout[o + 2] = -g[2]
        eout[o + 5] = td
        eout[o + 6] = w


FAMILY = Family(name="wheel_bearing", tags=("wheel_bearing",), schema=WheelBearingSpec, kernel=kernel,
                pack=pack, n_ip=0, n_fp=33, doc=__doc__)
