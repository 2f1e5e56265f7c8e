"""Coil spring with bump and rebound stops, point to point between a point on i and a point on j.

Spring: linear, ``F = k (L0 - L)`` (compression positive), L0 from ``free_length`` or from ``preload``
(the compressive force at the design length) or, with neither, the design length. Optional damping
``c`` acts along the line (coil internal damping; normally 0, the damper is its own element).

Stops, measured from the design length L_d (so gaps read like a jounce/rebound travel sheet):
bump stop when the spring is shortened by more than ``bump_gap`` (penetration p = L_d - bump_gap - L),
rebound stop when lengthened by more than ``rebound_gap`` (p = L - L_d - rebound_gap); each pushes
with the progressive polynomial ``c1 p + c2 p^2 + c3 p^3``. The default coefficients start at p^2 so
the force and its slope are continuous at contact (an implicit integrator steps smoothly onto the stop).
A gap of ``None`` disables that stop.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import poly_stop
from judder.elements._geom import add_force, line
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Force, Length, Stiffness
from judder.model.schema import PointRef, Strict

_OFF = 1e9  # a gap this large never closes


class CoilSpringSpec(Strict):
    """Defaults for the stops: a polyurethane bump stop reaching about 8 kN at 20 mm
    (c2 = 1e7 N/m^2, c3 = 5e8 N/m^3) and a stiffer rebound stop (c2 = 5e7, c3 = 1e9); engineering
    estimates of the usual shape (soft onset, steep end), to be replaced by measured curves."""
    type: Literal["coil_spring"]
    i: str
    j: str
    point_i: PointRef
    point_j: PointRef
    stiffness: Stiffness
    damping: Damping = 0.0
    free_length: Length | None = None
    preload: Force | None = None
    bump_gap: Length | None = None
    bump_coefficients: tuple[float, float, float] = (0.0, 1e7, 5e8)
    rebound_gap: Length | None = None
    rebound_coefficients: tuple[float, float, float] = (0.0, 5e7, 1e9)

    @model_validator(mode="after")
    def _check(self):
        if self.stiffness < 0 or self.damping < 0:
            raise ValueError("stiffness and damping must not be negative")
        if self.free_length is not None and self.preload is not None:
            raise ValueError("give free_length or preload, not both")
        if self.preload is not None and self.stiffness <= 0:
            raise ValueError("a preload needs a positive stiffness")
        for g in (self.bump_gap, self.rebound_gap):
            if g is not None and g < 0:
                raise ValueError("stop gaps must not be negative")
        if min(self.bump_coefficients) < 0 or min(self.rebound_coefficients) < 0:
            raise ValueError("stop coefficients must not be negative")
        return self


def pack(spec: CoilSpringSpec, ctx) -> Packed:
    pi, pj, L = ctx.line(spec)
    L0 = ctx.free_length(spec, L)
    bg = _OFF if spec.bump_gap is None else spec.bump_gap
    rg = _OFF if spec.rebound_gap is None else spec.rebound_gap
    fp = (list(ctx.local_point(spec.i, pi)) + list(ctx.local_point(spec.j, pj))
          + [spec.stiffness, spec.damping, L0, L, bg, *spec.bump_coefficients, rg, *spec.rebound_coefficients])
    return Packed(ip=[], fp=fp, outputs=["length", "velocity", "spring_force", "bump_force", "rebound_force",
                                         "force"], output_units=["m", "m/s", "N", "N", "N", "N"])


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
        fs = f[6] * (f[8] - L)
        fb = poly_stop(f[9] - f[10] - L, f[11], f[12], f[13])
        fr = poly_stop(L - f[9] - f[14], f[15], f[16], f[17])
        fc = fs + fb - fr - f[7] * Ld           # compression positive: pushes i and j apart
        add_force(F, bj, fc * n0, fc * n1, fc * n2, aj[0], aj[1], aj[2])
        add_force(F, bi, -fc * n0, -fc * n1, -fc * n2, ai[0], ai[1], ai[2])
        o = ip[e, IP_OUT]
        eout[o] = L
        eout[o + 1] = Ld
        eout[o + 2] = fs
        eout[o + 3] = fb
        eout[o + 4] = fr
        eout[o + 5] = fc


FAMILY = Family(name="coil_spring", tags=("coil_spring",), schema=CoilSpringSpec, kernel=kernel, pack=pack,
                n_ip=0, n_fp=18, doc=__doc__)
