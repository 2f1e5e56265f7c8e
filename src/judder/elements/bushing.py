"""Linear 6-DOF bushing (Kelvin-Voigt) in its own frame, full 6x6 stiffness and damping, preload.

Deflection: translation ``dx = M_i^T (p_j - p_i)`` in the bushing frame on body i (``p_j`` the point on
j, ``M_i`` the frame on i, both coincident at the design pose) and the rotation vector ``theta`` of
``M_i^T M_j``. The force on j is ``-(K [dx; theta] + C [dx'; theta'] - preload)``. Forces derive from
the potential ``1/2 [dx; theta]^T K [dx; theta]`` including the frame-rotation torque on i and the
SO(3) tangent map, so an undamped bushing conserves energy at finite rotations (|theta| < pi).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numba import njit
from pydantic import field_validator

from judder.elements._geom import add_force, add_torque, body_frame, body_point
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.mbs.rotations import jr_inv_apply, jr_inv_T_apply, relative_rotvec
from judder.model.quantity import Damp3, Force3, RotDamp3, RotStiff3, Stiff3, Torque3
from judder.model.schema import Orientation, PointRef, Strict

OUTPUTS = ["fx", "fy", "fz", "tx", "ty", "tz", "dx", "dy", "dz", "rx", "ry", "rz"]
UNITS = ["N"] * 3 + ["N*m"] * 3 + ["m"] * 3 + ["rad"] * 3


class BushingSpec(Strict):
    """A linear bushing between bodies ``i`` and ``j`` at ``position`` with axes ``orientation``.

    Diagonal terms by ``stiffness``/``rot_stiffness``/``damping``/``rot_damping``; a full symmetric
    6x6 (SI, order x y z rx ry rz) by ``stiffness_matrix``/``damping_matrix`` replaces them.
    ``preload`` is the force (and ``preload_torque`` the torque) the bushing exerts on j at zero
    deflection, in the bushing frame."""
    type: Literal["bushing"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None
    stiffness: Stiff3 = (0.0, 0.0, 0.0)
    rot_stiffness: RotStiff3 = (0.0, 0.0, 0.0)
    damping: Damp3 = (0.0, 0.0, 0.0)
    rot_damping: RotDamp3 = (0.0, 0.0, 0.0)
    stiffness_matrix: list[list[float]] | None = None
    damping_matrix: list[list[float]] | None = None
    preload: Force3 = (0.0, 0.0, 0.0)
    preload_torque: Torque3 = (0.0, 0.0, 0.0)

    @field_validator("stiffness_matrix", "damping_matrix")
    @classmethod
    def _six(cls, m):
        if m is None:
            return m
        a = np.asarray(m, float)
        if a.shape != (6, 6):
            raise ValueError("must be a 6x6 matrix")
        if not np.allclose(a, a.T, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(a).max())):
            raise ValueError("must be symmetric (a non-symmetric stiffness is not conservative)")
        if np.linalg.eigvalsh(a).min() < -1e-9 * max(1.0, np.abs(a).max()):
            raise ValueError("must be positive semi-definite")
        return a.tolist()

    @field_validator("stiffness", "rot_stiffness", "damping", "rot_damping")
    @classmethod
    def _nonneg(cls, v):
        if min(v) < 0:
            raise ValueError(f"must not be negative, got {list(v)}")
        return v

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        K = (np.asarray(self.stiffness_matrix) if self.stiffness_matrix is not None
             else np.diag([*self.stiffness, *self.rot_stiffness]))
        C = (np.asarray(self.damping_matrix) if self.damping_matrix is not None
             else np.diag([*self.damping, *self.rot_damping]))
        return K.astype(float), C.astype(float)


def frame_fp(spec, ctx) -> list[float]:
    """Points and frames on i and j (shared by bushing-like families): s_i, s_j, A_i, A_j = 24 floats."""
    p = ctx.point(spec.position)
    A = spec.orientation.matrix() if spec.orientation is not None else np.eye(3)
    out = []
    out += list(ctx.local_point(spec.i, p))
    out += list(ctx.local_point(spec.j, p))
    out += list(ctx.local_frame(spec.i, A).ravel())
    out += list(ctx.local_frame(spec.j, A).ravel())
    return out


def pack(spec: BushingSpec, ctx) -> Packed:
    K, C = spec.matrices()
    fp = frame_fp(spec, ctx) + list(K.ravel()) + list(C.ravel()) + [*spec.preload, *spec.preload_torque]
    return Packed(ip=[], fp=fp, outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(inline="always")
def deflection(kin, bi, bj, f, x, xd, Mi, Mj, pj, aj, ai_, vi, vj, tmp):
    """Bushing deflection x = [dx; theta] and its rate xd, frames Mi, Mj (ground), point data.

    ``f`` is the fp row (s_i, s_j, A_i, A_j first). On return ``pj``/``aj`` are the point on j and its
    lever arm; ``tmp[0:3]`` holds p_j - r_i (lever arm of the reaction on i)."""
    body_point(kin, bi, f[0:3], tmp[3:6], vi, ai_)
    body_point(kin, bj, f[3:6], pj, vj, aj)
    body_frame(kin, bi, f[6:15], Mi)
    body_frame(kin, bj, f[15:24], Mj)
    d0 = pj[0] - tmp[3]
    d1 = pj[1] - tmp[4]
    d2 = pj[2] - tmp[5]
    wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
    # rate of d seen from the rotating frame i: d' - w_i x d
    e0 = vj[0] - vi[0] - (wi1 * d2 - wi2 * d1)
    e1 = vj[1] - vi[1] - (wi2 * d0 - wi0 * d2)
    e2 = vj[2] - vi[2] - (wi0 * d1 - wi1 * d0)
    for k in range(3):
        x[k] = Mi[k] * d0 + Mi[3 + k] * d1 + Mi[6 + k] * d2
        xd[k] = Mi[k] * e0 + Mi[3 + k] * e1 + Mi[6 + k] * e2
    th = x[3:6]
    relative_rotvec(Mi, Mj, th)   # of Rrel = Mi^T Mj
    # relative angular velocity in frame j, then theta' = Jr^-1 w_rel
    dw0 = kin[bj, 15] - wi0
    dw1 = kin[bj, 16] - wi1
    dw2 = kin[bj, 17] - wi2
    wr = tmp[6:9]
    for k in range(3):
        wr[k] = Mj[k] * dw0 + Mj[3 + k] * dw1 + Mj[6 + k] * dw2
    jr_inv_apply(th[0], th[1], th[2], wr, xd[3:6])
    tmp[0] = pj[0] - kin[bi, 0]
    tmp[1] = pj[1] - kin[bi, 1]
    tmp[2] = pj[2] - kin[bi, 2]


@njit(inline="always")
def apply_generalised(F, bi, bj, g, Mi, Mj, x, aj, tmp):
    """Apply the generalised force g = dV/d[dx; theta] (bushing frame) to bodies i and j."""
    f0 = Mi[0] * g[0] + Mi[1] * g[1] + Mi[2] * g[2]
    f1 = Mi[3] * g[0] + Mi[4] * g[1] + Mi[5] * g[2]
    f2 = Mi[6] * g[0] + Mi[7] * g[1] + Mi[8] * g[2]
    add_force(F, bj, -f0, -f1, -f2, aj[0], aj[1], aj[2])
    add_force(F, bi, f0, f1, f2, tmp[0], tmp[1], tmp[2])
    m = tmp[9:12]
    jr_inv_T_apply(x[3], x[4], x[5], g[3:6], m)
    t0 = Mj[0] * m[0] + Mj[1] * m[1] + Mj[2] * m[2]
    t1 = Mj[3] * m[0] + Mj[4] * m[1] + Mj[5] * m[2]
    t2 = Mj[6] * m[0] + Mj[7] * m[1] + Mj[8] * m[2]
    add_torque(F, bj, -t0, -t1, -t2)
    add_torque(F, bi, t0, t1, t2)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    x = np.empty(6)
    xd = np.empty(6)
    g = np.empty(6)
    Mi = np.empty(9)
    Mj = np.empty(9)
    pj = np.empty(3)
    aj = np.empty(3)
    ai_ = np.empty(3)
    vi = np.empty(3)
    vj = np.empty(3)
    tmp = np.empty(12)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        deflection(kin, bi, bj, f, x, xd, Mi, Mj, pj, aj, ai_, vi, vj, tmp)
        for r in range(6):
            s = -f[96 + r]
            for c in range(6):
                s += f[24 + 6 * r + c] * x[c] + f[60 + 6 * r + c] * xd[c]
            g[r] = s
        apply_generalised(F, bi, bj, g, Mi, Mj, x, aj, tmp)
        o = ip[e, IP_OUT]
        for k in range(6):
            eout[o + k] = -g[k]
            eout[o + 6 + k] = x[k]


FAMILY = Family(name="bushing", tags=("bushing",), schema=BushingSpec, kernel=kernel, pack=pack,
                n_ip=0, n_fp=102, doc=__doc__)
