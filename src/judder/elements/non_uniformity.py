"""Tyre non-uniformity: radial and lateral force variation (RFV, LFV) at wheel orders, a force on the
wheel at its contact point that follows the wheel's turn.

Between the knuckle (i) and the wheel (j), like the disc brake: ``theta`` is the wheel's turn
relative to the knuckle about the z axis of the frame fixed in the knuckle (an internal state
integrating the relative spin rate, from 0 at the start). With the brake's ``position`` and
``orientation`` it is the same angle as the brake's ``theta``, so an order-k non-uniformity and an
order-k BTV term keep a fixed phase to each other (``judder.maneuvers.excitations`` builds it so):

    F_r = sum_k A_k sin(n_k theta + phase_k),   F_l likewise with its own terms

(N; ``n_k`` integer wheel orders). ``F_r`` acts along the road normal (ground z) projected on the
wheel plane, positive pushing the wheel up (more tyre force on the wheel); ``F_l`` along the spin
axis (the frame's z) projected on the road plane (ground xy). Both act on the wheel at the point
``radius`` below its centre along the radial direction (the contact; ``radius: 0`` the hub), the
reaction in the road (ground). A uniformity machine measures these at a fixed loaded radius; here
they are added to whatever the tyre model gives, so the wheel-hop and steering paths filter them as
they filter the road.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import axis_rate
from judder.elements._geom import add_force
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.bushing import FRAME, frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Angle, Force, Length
from judder.model.schema import Orientation, PointRef, Strict

MAX_TERMS = 3
O_RADIUS = FRAME.size                   # 24
O_RAD = O_RADIUS + 1                    # radial terms: (order, amplitude, phase) x MAX_TERMS
O_LAT = O_RAD + 3 * MAX_TERMS           # lateral terms
N_FP = O_LAT + 3 * MAX_TERMS
OUTPUTS = ["theta", "radial", "lateral", "fx", "fy", "fz"]
UNITS = ["rad", "N", "N", "N", "N", "N"]


class ForceVariation(Strict):
    """Force variation at wheel orders: ``orders`` (integers 1, 2, ...), ``amplitudes`` (forces),
    ``phases`` (angles; default 0), one entry per order."""
    orders: list[int]
    amplitudes: list[Force]
    phases: list[Angle] | None = None

    @model_validator(mode="after")
    def _check(self):
        n = len(self.orders)
        if not 1 <= n <= MAX_TERMS:
            raise ValueError(f"give 1 to {MAX_TERMS} orders, got {n}")
        if any(k < 1 for k in self.orders) or len(set(self.orders)) != n:
            raise ValueError("orders must be distinct positive integers (wheel orders)")
        if len(self.amplitudes) != n or (self.phases is not None and len(self.phases) != n):
            raise ValueError(f"amplitudes and phases need one entry per order ({n})")
        if any(a < 0 for a in self.amplitudes):
            raise ValueError("amplitudes must not be negative (a sign is a phase of pi)")
        return self

    def terms(self) -> list[tuple[float, float, float]]:
        ph = self.phases or [0.0] * len(self.orders)
        return [(float(k), float(a), float(p)) for k, a, p in zip(self.orders, self.amplitudes, ph)]


class NonUniformity(Strict):
    """How much: radial and/or lateral force variation (also a maneuver setting per corner,
    ``judder.maneuvers.excitations``)."""
    radial: ForceVariation | None = None
    lateral: ForceVariation | None = None

    @model_validator(mode="after")
    def _amount(self):
        if self.radial is None and self.lateral is None:
            raise ValueError("give a radial or a lateral force variation (or both)")
        return self


class NonUniformitySpec(NonUniformity):
    type: Literal["non_uniformity"]
    i: str                  # knuckle (the angle's reference)
    j: str                  # wheel
    position: PointRef      # the wheel centre
    orientation: Orientation | None = None    # z: the spin axis (as the brake's)
    radius: Length = 0.0    # centre to contact

    @model_validator(mode="after")
    def _radius(self):
        if self.radius < 0:
            raise ValueError("radius must not be negative")
        return self


def _rows(v: ForceVariation | None) -> list[float]:
    t = v.terms() if v is not None else []
    out = []
    for k in range(MAX_TERMS):
        out += list(t[k]) if k < len(t) else [0.0, 0.0, 0.0]
    return out


def pack(spec: NonUniformitySpec, ctx) -> Packed:
    fp = frame_fp(spec, ctx) + [spec.radius] + _rows(spec.radial) + _rows(spec.lateral)
    ip = [len(spec.radial.orders) if spec.radial else 0, len(spec.lateral.orders) if spec.lateral else 0]
    lever = max(spec.radius, 1e-3)
    return Packed(ip=ip, fp=fp, n_states=1, state_names=["theta"], y0=[0.0], state_scales=[1e-8 / lever],
                  outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(inline="always")
def _series(f, o, n, th):
    s = 0.0
    for k in range(n):
        s += f[o + 3 * k + 1] * math.sin(f[o + 3 * k] * th + f[o + 3 * k + 2])
    return s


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
        ydot[s] = w
        fr = _series(f, O_RAD, ip[e, N_COMMON], th)
        fl = _series(f, O_LAT, ip[e, N_COMMON + 1], th)
        # radial: ground z less its part along the axis; lateral: the axis less its vertical part
        r0, r1, r2 = -a[2] * a[0], -a[2] * a[1], 1.0 - a[2] * a[2]
        nr = (r0 * r0 + r1 * r1 + r2 * r2) ** 0.5
        r0, r1, r2 = r0 / nr, r1 / nr, r2 / nr
        nl = (a[0] * a[0] + a[1] * a[1]) ** 0.5
        l0, l1 = a[0] / nl, a[1] / nl
        g0 = fr * r0 + fl * l0
        g1 = fr * r1 + fl * l1
        g2 = fr * r2
        # lever from the wheel's centre of mass: its point (the centre) less radius along the radial
        R = kin[bj, 3:12]
        p0, p1, p2 = f[3], f[4], f[5]
        c0 = R[0] * p0 + R[1] * p1 + R[2] * p2 - f[O_RADIUS] * r0
        c1 = R[3] * p0 + R[4] * p1 + R[5] * p2 - f[O_RADIUS] * r1
        c2 = R[6] * p0 + R[7] * p1 + R[8] * p2 - f[O_RADIUS] * r2
        add_force(F, bj, g0, g1, g2, c0, c1, c2)
        q = ip[e, IP_OUT]
        eout[q] = th
        eout[q + 1] = fr
        eout[q + 2] = fl
        eout[q + 3] = g0
        eout[q + 4] = g1
        eout[q + 5] = g2


FAMILY = Family(name="non_uniformity", tags=("non_uniformity",), schema=NonUniformitySpec, kernel=kernel,
                pack=pack, n_ip=2, n_fp=N_FP, doc=__doc__)

BENCH_SPEC = {"type": "non_uniformity", "i": "a", "j": "b", "position": [0, 0, 0],
              "orientation": {"z_axis": [0, 1, 0], "x_axis": [1, 0, 0]}, "radius": 0.29,
              "radial": {"orders": [1, 2], "amplitudes": [60.0, 20.0], "phases": [0.0, 0.5]},
              "lateral": {"orders": [1], "amplitudes": [30.0]}}
