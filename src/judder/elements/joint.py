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
from numba import njit

from judder.elements._geom import add_force, add_torque, body_frame, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, N_COMMON, Family, Packed
from judder.elements.bushing import frame_fp
from judder.model.quantity import Damping, RotDamping, RotStiffness, Stiffness
from judder.model.schema import Orientation, PointRef, Strict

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
    fp = frame_fp(spec, ctx) + [spec.stiffness * t for t in trans] + [spec.damping * t for t in trans]
    fp += [spec.rot_stiffness, spec.rot_damping]
    return Packed(ip=ip, fp=fp, outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    Mi = np.empty(9)
    Mj = np.empty(9)
    pi = np.empty(3)
    pj = np.empty(3)
    vi = np.empty(3)
    vj = np.empty(3)
    ai = np.empty(3)
    aj = np.empty(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        body_point(kin, bi, f[0:3], pi, vi, ai)
        body_point(kin, bj, f[3:6], pj, vj, aj)
        body_frame(kin, bi, f[6:15], Mi)
        body_frame(kin, bj, f[15:24], Mj)
        d0, d1, d2 = pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]
        wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
        e0 = vj[0] - vi[0] - (wi1 * d2 - wi2 * d1)
        e1 = vj[1] - vi[1] - (wi2 * d0 - wi0 * d2)
        e2 = vj[2] - vi[2] - (wi0 * d1 - wi1 * d0)
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        o = ip[e, IP_OUT]
        for k in range(3):  # translational part: g_k = k_k dx_k + c_k dx_k'
            xk = Mi[k] * d0 + Mi[3 + k] * d1 + Mi[6 + k] * d2
            xdk = Mi[k] * e0 + Mi[3 + k] * e1 + Mi[6 + k] * e2
            gk = f[24 + k] * xk + f[27 + k] * xdk
            eout[o + k] = -gk
            f0 += Mi[3 * 0 + k] * gk
            f1 += Mi[3 * 1 + k] * gk
            f2 += Mi[3 * 2 + k] * gk
        add_force(F, bj, -f0, -f1, -f2, aj[0], aj[1], aj[2])
        add_force(F, bi, f0, f1, f2, pj[0] - kin[bi, 0], pj[1] - kin[bi, 1], pj[2] - kin[bi, 2])
        kr = f[30]
        cr = f[31]
        npair = ip[e, N_COMMON]
        dw0 = kin[bj, 15] - wi0
        dw1 = kin[bj, 16] - wi1
        dw2 = kin[bj, 17] - wi2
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
                n_ip=7, n_fp=32, doc=__doc__)
