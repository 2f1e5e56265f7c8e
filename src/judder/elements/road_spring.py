"""Road spring: a vertical spring-damper between a point of a body and the road under it.

The simplest tyre (a point follower, as in a quarter-car model): the vertical force is
``k (L0 - (z_p - z_road)) - c (dz_p/dt - dz_road/dt)`` on the body, pushing up; with ``lift_off`` the
force is never negative (the wheel leaves the road). ``z_road`` comes from a model input (road height,
positive up), so linearisation gives the response to road height. The road velocity term is taken
as zero (a prescribed displacement input without its derivative): give the damper as tyre damping only.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from judder.elements._geom import add_force, body_point
from judder.elements.base import IP_BJ, IP_OUT, N_COMMON, Family, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Length, Stiffness
from judder.model.schema import GROUND, PointRef, Strict


class RoadSpringSpec(Strict):
    type: Literal["road_spring"]
    body: str
    point: PointRef
    stiffness: Stiffness
    damping: Damping = 0.0
    free_length: Length | None = None
    road_height: Length = 0.0
    input: str | None = None
    lift_off: bool = True

    def input_refs(self) -> list[str]:
        return [self.input] if self.input else []

    @property
    def i(self) -> str:
        return GROUND

    @property
    def j(self) -> str:
        return self.body


def pack(spec: RoadSpringSpec, ctx) -> Packed:
    p = ctx.point(spec.point)
    L0 = spec.free_length if spec.free_length is not None else p[2] - spec.road_height
    ip = [ctx.input(spec.input) if spec.input else -1, 1 if spec.lift_off else 0]
    fp = list(ctx.local_point(spec.body, p)) + [spec.stiffness, spec.damping, L0, spec.road_height]
    return Packed(ip=ip, fp=fp, outputs=["force", "deflection"], output_units=["N", "m"], nonsmooth=spec.lift_off)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    p = scratch(3)
    vp = scratch(3)
    a = scratch(3)
    for e in range(ip.shape[0]):
        bj = ip[e, IP_BJ]
        f = fp[e]
        body_point(kin, bj, f[0:3], p, vp, a)
        zr = f[6]
        k = ip[e, N_COMMON]
        if k >= 0:
            zr += u[k]
        defl = f[5] - (p[2] - zr)
        fz = f[3] * defl - f[4] * vp[2]
        if ip[e, N_COMMON + 1] == 1 and (defl <= 0.0 or fz < 0.0):
            fz = 0.0
        add_force(F, bj, 0.0, 0.0, fz, a[0], a[1], a[2])
        o = ip[e, IP_OUT]
        eout[o] = fz
        eout[o + 1] = defl


FAMILY = Family(name="road_spring", tags=("road_spring",), schema=RoadSpringSpec, kernel=kernel, pack=pack,
                n_ip=2, n_fp=7, doc=__doc__)
