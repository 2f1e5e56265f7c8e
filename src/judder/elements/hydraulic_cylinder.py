"""Hydraulic cylinder: a piston between body ``i`` (barrel, ``point_i``) and body ``j`` (rod,
``point_j``) acting along the line between the two points, driven by the pressures of the
hydraulic chambers it names.

``chamber`` is the chamber that extension enlarges (the cap side): its pressure p pushes the ends
apart with A p. ``opposite`` (optional) is the chamber that extension shrinks (the rod side, area
``opposite_area``, default ``area``: a double-rod cylinder such as a steering rack's), pulling the
ends together with A_o p_o. Force (extension positive) f = A p - A_o p_o, on j along the line from i
to j and opposite on i.

The cylinder owns no state: it reads the chambers' pressures (``Packed.reads``), and each chamber
computes the flow of the pistons that name it from their bodies' motion (``hydraulic_chamber``), so
both kernels stay independent of the order they run in and the Jacobian follows the declaration.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._geom import add_force, line
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, N_COMMON, Family, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Q
from judder.model.schema import PointRef, Strict


class HydraulicCylinderSpec(Strict):
    type: Literal["hydraulic_cylinder"]
    i: str
    j: str
    point_i: PointRef
    point_j: PointRef
    area: Q("area")
    chamber: str
    opposite: str | None = None
    opposite_area: Q("area") | None = None

    @model_validator(mode="after")
    def _check(self):
        if not self.area > 0:
            raise ValueError("area must be positive")
        if self.opposite_area is not None and not self.opposite_area > 0:
            raise ValueError("opposite_area must be positive")
        if self.opposite is not None and self.opposite == self.chamber:
            raise ValueError("chamber and opposite must be two different chambers")
        return self

    def chamber_areas(self) -> list[tuple[str, float]]:
        """(chamber, signed area): the rate of the chamber's volume is the signed area times the
        rate of the length."""
        out = [(self.chamber, self.area)]
        if self.opposite is not None:
            out.append((self.opposite, -(self.opposite_area or self.area)))
        return out


def pack(spec: HydraulicCylinderSpec, ctx) -> Packed:
    pi, pj, L = ctx.line(spec)
    two = spec.opposite is not None
    a_o = (spec.opposite_area or spec.area) if two else 0.0
    fp = list(ctx.local_point(spec.i, pi)) + list(ctx.local_point(spec.j, pj)) + [spec.area, a_o]
    reads = [f"{spec.chamber}.pressure"] + ([f"{spec.opposite}.pressure"] if two else [])
    return Packed(ip=[-1, -1, 1 if two else 0], fp=fp, reads=reads, read_slots=[0, 1][:len(reads)],
                  outputs=["length", "velocity", "force", "pressure", "opposite_pressure"],
                  output_units=["m", "m/s", "N", "Pa", "Pa"])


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
        p = y[ip[e, N_COMMON]]
        po = y[ip[e, N_COMMON + 1]] if ip[e, N_COMMON + 2] == 1 else 0.0
        s = f[6] * p - f[7] * po            # pushing the ends apart
        add_force(F, bj, s * n0, s * n1, s * n2, aj[0], aj[1], aj[2])
        add_force(F, bi, -s * n0, -s * n1, -s * n2, ai[0], ai[1], ai[2])
        o = ip[e, IP_OUT]
        eout[o] = L
        eout[o + 1] = Ld
        eout[o + 2] = s
        eout[o + 3] = p
        eout[o + 4] = po


FAMILY = Family(name="hydraulic_cylinder", tags=("hydraulic_cylinder",), schema=HydraulicCylinderSpec,
                kernel=kernel, pack=pack, n_ip=3, n_fp=8, doc=__doc__)
