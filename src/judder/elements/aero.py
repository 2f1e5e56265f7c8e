"""Aerodynamic drag (and optional lift) on a body: ``F = -1/2 rho CdA |v| v`` at the centre of
pressure, ``v`` the point's velocity relative to still air; lift ``1/2 rho ClA |v|^2`` along
ground z (positive up). Rolling resistance comes from the tyres.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from judder.elements._geom import add_force, body_point
from judder.elements.base import IP_BJ, IP_OUT, Family, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Q
from judder.model.schema import GROUND, PointRef, Strict


class AeroSpec(Strict):
    type: Literal["aero_drag"]
    body: str
    point: PointRef
    cd_area: Q("area")                 # drag coefficient times frontal area [m^2]
    cl_area: Q("area") = 0.0           # lift coefficient times area [m^2], positive up
    air_density: Q("density") = 1.204         # kg/m^3 (dry air, 20 degC, sea level)

    @property
    def i(self) -> str:
        return GROUND

    @property
    def j(self) -> str:
        return self.body


def pack(spec: AeroSpec, ctx) -> Packed:
    s = ctx.local_point(spec.body, ctx.point(spec.point))
    fp = list(s) + [0.5 * spec.air_density * spec.cd_area, 0.5 * spec.air_density * spec.cl_area]
    return Packed(ip=[], fp=fp, outputs=["drag", "lift"], output_units=["N", "N"])


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    p = scratch(3)
    vp = scratch(3)
    a = scratch(3)
    for e in range(ip.shape[0]):
        bj = ip[e, IP_BJ]
        f = fp[e]
        body_point(kin, bj, f[0:3], p, vp, a)
        sp = math.sqrt(vp[0] ** 2 + vp[1] ** 2 + vp[2] ** 2)
        kd = f[3] * sp
        lift = f[4] * sp * sp
        add_force(F, bj, -kd * vp[0], -kd * vp[1], -kd * vp[2] + lift, a[0], a[1], a[2])
        o = ip[e, IP_OUT]
        eout[o] = kd * sp
        eout[o + 1] = lift


FAMILY = Family(name="aero_drag", tags=("aero_drag",), schema=AeroSpec, kernel=kernel, pack=pack,
                n_ip=0, n_fp=5, doc=__doc__)
