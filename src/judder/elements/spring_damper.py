"""Point-to-point spring-damper: force along the line between a point on i and a point on j.

``f = k (L - L0) + c dL/dt`` in tension, acting on j towards i and on i towards j. ``free_length``
gives L0; ``preload`` (compression positive, at the design length) gives L0 = L_design + preload / k
instead; with neither, the spring is unloaded at the design pose.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._geom import add_force, line
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Force, Length, Stiffness
from judder.model.schema import PointRef, Strict


class SpringDamperSpec(Strict):
    type: Literal["spring_damper"]
    i: str
    j: str
    point_i: PointRef
    point_j: PointRef
    stiffness: Stiffness = 0.0
    damping: Damping = 0.0
    free_length: Length | None = None
    preload: Force | None = None

    @model_validator(mode="after")
    def _check(self):
        if self.stiffness < 0 or self.damping < 0:
            raise ValueError("stiffness and damping must not be negative")
        if self.free_length is not None and self.preload is not None:
            raise ValueError("give free_length or preload, not both")
        if self.preload is not None and self.stiffness <= 0:
            raise ValueError("a preload needs a positive stiffness")
        return self


def pack(spec: SpringDamperSpec, ctx) -> Packed:
    pi, pj, L = ctx.line(spec)
    L0 = ctx.free_length(spec, L)
    fp = list(ctx.local_point(spec.i, pi)) + list(ctx.local_point(spec.j, pj)) + [spec.stiffness,
                                                                                 spec.damping, L0]
    return Packed(ip=[], fp=fp, outputs=["length", "velocity", "force"], output_units=["m", "m/s", "N"])


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    w = scratch(12)
    ai = scratch(3)
    aj = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        n0, n1, n2, L, Ld = line(kin, bi, bj, f[0:3], f[3:6], w, ai, aj)
        s = f[6] * (L - f[8]) + f[7] * Ld
        add_force(F, bj, -s * n0, -s * n1, -s * n2, aj[0], aj[1], aj[2])
        add_force(F, bi, s * n0, s * n1, s * n2, ai[0], ai[1], ai[2])
        o = ip[e, IP_OUT]
        eout[o] = L
        eout[o + 1] = Ld
        eout[o + 2] = s


FAMILY = Family(name="spring_damper", tags=("spring_damper",), schema=SpringDamperSpec, kernel=kernel,
                pack=pack, n_ip=0, n_fp=9, doc=__doc__)
