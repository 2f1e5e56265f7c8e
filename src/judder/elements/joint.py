"""Joints as stiff bushings ("almost kinematic" links, paper S): spherical, revolute, cylindrical,
translational, universal, fixed.

Translation: stiff along the joint frame's constrained axes (as the bushing, measured in the frame on
body i). Rotation: stiff on scalar products of frame axes, ``a_i . b_j = 0`` (e.g. a revolute about z
keeps ``x_i . z_j = y_i . z_j = 0``). Products of axes need no angle and no wrapping, so a wheel can
spin for ever on a revolute joint; each product is about one small angle, so the rotational stiffness
is in N*m/rad. Both parts derive from a potential: undamped joints conserve energy.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from judder.elements._geom import add_force, add_torque
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, N_COMMON, Family, Layout, Packed
from judder.elements.bushing import FRAME, O_AI, O_AJ, O_SI, O_SJ, frame, frame_fp, lever
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, RotDamping, RotStiffness, Stiffness
from judder.model.schema import Orientation, PointRef, Strict

# after the frame: translational stiffness and damping per axis, the rotational pair
TAIL = Layout(k=3, c=3, k_rot=1, c_rot=1)
O_KT, O_CT, O_KR, O_CR = (FRAME.size + TAIL.k, FRAME.size + TAIL.c, FRAME.size + TAIL.k_rot,
                          FRAME.size + TAIL.c_rot)

# kind -> (translations constrained in the frame of i, pairs (axis of i, axis of j) kept perpendicular)
KINDS: dict[str, tuple[tuple[int, int, int], tuple[tuple[int, int], ...]]] = {
    "spherical": ((1, 1, 1), ()),
    "revolute": ((1, 1, 1), ((0, 2), (1, 2))),
    "cylindrical": ((1, 1, 0), ((0, 2), (1, 2))),
    "translational": ((1, 1, 0), ((0, 2), (1, 2), (0, 1))),
    "universal": ((1, 1, 1), ((0, 1),)),
    "fixed": ((1, 1, 1), ((0, 2), (1, 2), (0, 1))),
}

OUTPUTS = ["fx", "fy", "fz", "c1", "c2", "c3"]
UNITS = ["N", "N", "N", "N*m", "N*m", "N*m"]


class JointSpec(Strict):
    """A joint between ``i`` and ``j`` at ``position``; the joint axis is the frame's z axis
    (revolute, cylindrical, translational); a universal joint's cross links x on i and y on j.

    Defaults (1e8 N/m, 1e6 N*m/rad, damping 1e3 N*s/m and 1e2 N*m*s/rad) put the joint's own modes
    far above the vehicle's (kHz for parts of a few kg) while keeping the implicit integrator's Newton
    iteration well conditioned; raise them for stiffer constraints."""
    type: Literal["joint"]
    kind: Literal["spherical", "revolute", "cylindrical", "translational", "universal", "fixed"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None
    stiffness: Stiffness = 1e8
    rot_stiffness: RotStiffness = 1e6
    damping: Damping = 1e3
    rot_damping: RotDamping = 1e2


def pack(spec: JointSpec, ctx) -> Packed:
    trans, pairs = KINDS[spec.kind]
    ip = [len(pairs)]
    for a, b in pairs:
        ip += [a, b]
    ip += [0] * (1 + 6 - len(ip))
    fp = frame_fp(spec, ctx) + TAIL.row(k=[spec.stiffness * t for t in trans], c=[spec.damping * t for t in trans],
                                        k_rot=spec.rot_stiffness, c_rot=spec.rot_damping)
    return Packed(ip=ip, fp=fp, outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    # frames in arrays (the axis pairs index their columns); points, fp and kin read in place:
    # slices cost reference-count updates
    Mi = scratch(9)
    Mj = scratch(9)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        ai0, ai1, ai2 = lever(kin, bi, fp[e, O_SI], fp[e, O_SI + 1], fp[e, O_SI + 2])
        aj0, aj1, aj2 = lever(kin, bj, fp[e, O_SJ], fp[e, O_SJ + 1], fp[e, O_SJ + 2])
        mi = frame(kin, bi, fp, e, O_AI)
        mj = frame(kin, bj, fp, e, O_AJ)
        for k in range(9):
            Mi[k] = mi[k]
            Mj[k] = mj[k]
        wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
        wj0, wj1, wj2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
        pj0, pj1, pj2 = kin[bj, 0] + aj0, kin[bj, 1] + aj1, kin[bj, 2] + aj2
        d0, d1, d2 = pj0 - (kin[bi, 0] + ai0), pj1 - (kin[bi, 1] + ai1), pj2 - (kin[bi, 2] + ai2)
        e0 = (kin[bj, 12] + wj1 * aj2 - wj2 * aj1) - (kin[bi, 12] + wi1 * ai2 - wi2 * ai1) - (wi1 * d2 - wi2 * d1)
        e1 = (kin[bj, 13] + wj2 * aj0 - wj0 * aj2) - (kin[bi, 13] + wi2 * ai0 - wi0 * ai2) - (wi2 * d0 - wi0 * d2)
        e2 = (kin[bj, 14] + wj0 * aj1 - wj1 * aj0) - (kin[bi, 14] + wi0 * ai1 - wi1 * ai0) - (wi0 * d1 - wi1 * d0)
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        o = ip[e, IP_OUT]
        for k in range(3):  # translational part: g_k = k_k dx_k + c_k dx_k'
            xk = Mi[k] * d0 + Mi[3 + k] * d1 + Mi[6 + k] * d2
            xdk = Mi[k] * e0 + Mi[3 + k] * e1 + Mi[6 + k] * e2
            gk = fp[e, O_KT + k] * xk + fp[e, O_CT + k] * xdk
            eout[o + k] = -gk
            f0 += Mi[3 * 0 + k] * gk
            f1 += Mi[3 * 1 + k] * gk
            f2 += Mi[3 * 2 + k] * gk
        add_force(F, bj, -f0, -f1, -f2, aj0, aj1, aj2)
        add_force(F, bi, f0, f1, f2, pj0 - kin[bi, 0], pj1 - kin[bi, 1], pj2 - kin[bi, 2])
        kr = fp[e, O_KR]
        cr = fp[e, O_CR]
        npair = ip[e, N_COMMON]
        dw0 = wj0 - wi0
        dw1 = wj1 - wi1
        dw2 = wj2 - wi2
        for m in range(3):
            eout[o + 3 + m] = 0.0
        for m in range(npair):
            ia = ip[e, N_COMMON + 1 + 2 * m]
            jb = ip[e, N_COMMON + 2 + 2 * m]
            a0, a1, a2 = Mi[ia], Mi[3 + ia], Mi[6 + ia]     # column ia of Mi: axis of i in ground
            b0, b1, b2 = Mj[jb], Mj[3 + jb], Mj[6 + jb]
            c = a0 * b0 + a1 * b1 + a2 * b2
            # n = b x a ; d(a.b)/dt = (w_j - w_i) . n
            n0 = b1 * a2 - b2 * a1
            n1 = b2 * a0 - b0 * a2
            n2 = b0 * a1 - b1 * a0
            s = kr * c + cr * (dw0 * n0 + dw1 * n1 + dw2 * n2)
            eout[o + 3 + m] = -s
            # torque on i: -s (a x b) = s n ; on j: -s (b x a) = -s n
            add_torque(F, bi, s * n0, s * n1, s * n2)
            add_torque(F, bj, -s * n0, -s * n1, -s * n2)


FAMILY = Family(name="joint", tags=("joint",), schema=JointSpec, kernel=kernel, pack=pack,
                n_ip=7, n_fp=FRAME.size + TAIL.size, doc=__doc__)
