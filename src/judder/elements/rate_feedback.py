"""Rate feedback: a torque between two bodies proportional to their relative rate about an axis,
``T = -gain (w_j - w_i) . a`` on j (and ``+T`` on i), ``a`` the z axis of the frame fixed in i.

A positive ``gain`` is a rotary viscous damper. Unlike the dampers and bushings, whose damping must
not be negative, the gain may have either sign: a negative gain feeds energy in, as an active
system's rate feedback with the wrong sign or too much phase lag does (an EPS's damping
compensation, ``eps_assist``), and it is how a stability analysis is shown to find an instability
made on purpose (a car file with one between the rack housing and the pinion, ``judder car
stability --model FILE``; docs/analysis.md, tests/test_stability_unstable.py). Units: ``gain``
N*m*s/rad.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from judder.elements._axial import axial_torque, axis_rate
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.elements.bushing import FRAME, frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import RotDamping
from judder.model.schema import Orientation, PointRef, Strict

O_GAIN = FRAME.size


class RateFeedbackSpec(Strict):
    type: Literal["rate_feedback"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None     # z: the axis
    gain: RotDamping


def pack(spec: RateFeedbackSpec, ctx) -> Packed:
    return Packed(ip=[], fp=frame_fp(spec, ctx) + [spec.gain], outputs=["rate", "torque"],
                  output_units=["rad/s", "N*m"])


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        w = axis_rate(kin, bi, bj, fp[e, 6:15], a)
        T = -fp[e, O_GAIN] * w
        axial_torque(F, bi, bj, T, a)
        q = ip[e, IP_OUT]
        eout[q] = w
        eout[q + 1] = T


FAMILY = Family(name="rate_feedback", tags=("rate_feedback",), schema=RateFeedbackSpec, kernel=kernel, pack=pack,
                n_ip=0, n_fp=FRAME.size + 1, doc=__doc__)

BENCH_SPEC = {"type": "rate_feedback", "i": "a", "j": "b", "position": [0, 0, 0],
              "orientation": {"z_axis": [0, 1, 0], "x_axis": [1, 0, 0]}, "gain": -0.5}
