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
from pydantic import field_validator

from judder.elements._geom import add_force, add_torque
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, N_COMMON, Family, Layout, Packed
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.mbs.rotations import jr_inv_mul3, rotvec3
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


# the head of every bushing-like family's row: the point on i and on j, the frame on i and on j
FRAME = Layout(point_i=3, point_j=3, frame_i=9, frame_j=9)
O_SI, O_SJ, O_AI, O_AJ = FRAME.point_i, FRAME.point_j, FRAME.frame_i, FRAME.frame_j
TAIL = Layout(K=36, C=36, preload=6)        # after the frame: 6x6 stiffness and damping, preload
O_K, O_C, O_PRE = FRAME.size + TAIL.K, FRAME.size + TAIL.C, FRAME.size + TAIL.preload


def frame_fp(spec, ctx) -> list[float]:
    """Points and frames on i and j (shared by bushing-like families): the ``FRAME`` layout."""
    p = ctx.point(spec.position)
    A = spec.orientation.matrix() if spec.orientation is not None else np.eye(3)
    return FRAME.row(point_i=ctx.local_point(spec.i, p), point_j=ctx.local_point(spec.j, p),
                     frame_i=ctx.local_frame(spec.i, A), frame_j=ctx.local_frame(spec.j, A))


def pack(spec: BushingSpec, ctx) -> Packed:
    K, C = spec.matrices()
    fp = frame_fp(spec, ctx) + TAIL.row(K=K, C=C, preload=[*spec.preload, *spec.preload_torque])
    # diagonal K and C (the usual case): the kernel skips the off-diagonal products, which add exact zeros
    diagonal = not (np.any(K - np.diag(np.diag(K))) or np.any(C - np.diag(np.diag(C))))
    return Packed(ip=[int(diagonal)], fp=fp, outputs=list(OUTPUTS), output_units=list(UNITS))


# Scratch floats of the kernels: x = [dx; theta] (0:6), its rate (6:12), the generalised force g
# (12:18). A kernel allocates one such array per call. Frames and lever arms travel as scalars
# (the tuple ``geo`` of ``deflection``): slicing or passing small arrays into inlined helpers costs
# Numba reference-count updates, which took about half of a bushing's time.
W_X, W_XD, W_G = 0, 6, 12
N_WORK = 18


@njit(inline="always")
def lever(kin, b, s0, s1, s2):
    """Lever arm a = R s of the point s (body coordinates) of body b (as ``body_point``)."""
    return (kin[b, 3] * s0 + kin[b, 4] * s1 + kin[b, 5] * s2,
            kin[b, 6] * s0 + kin[b, 7] * s1 + kin[b, 8] * s2,
            kin[b, 9] * s0 + kin[b, 10] * s1 + kin[b, 11] * s2)


@njit(inline="always")
def frame(kin, b, fp, e, o):
    """Ground axes M = R A (row-major, 9 scalars) of the frame A = fp[e, o:o + 9] fixed in body b
    (as ``body_frame``)."""
    r0, r1, r2, r3, r4, r5, r6, r7, r8 = (kin[b, 3], kin[b, 4], kin[b, 5], kin[b, 6], kin[b, 7], kin[b, 8],
                                          kin[b, 9], kin[b, 10], kin[b, 11])
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = (fp[e, o], fp[e, o + 1], fp[e, o + 2], fp[e, o + 3], fp[e, o + 4],
                                          fp[e, o + 5], fp[e, o + 6], fp[e, o + 7], fp[e, o + 8])
    return (r0 * a0 + r1 * a3 + r2 * a6, r0 * a1 + r1 * a4 + r2 * a7, r0 * a2 + r1 * a5 + r2 * a8,
            r3 * a0 + r4 * a3 + r5 * a6, r3 * a1 + r4 * a4 + r5 * a7, r3 * a2 + r4 * a5 + r5 * a8,
            r6 * a0 + r7 * a3 + r8 * a6, r6 * a1 + r7 * a4 + r8 * a7, r6 * a2 + r7 * a5 + r8 * a8)


@njit(inline="always")
def deflection(kin, bi, bj, fp, e, w):
    """Bushing deflection x = [dx; theta] and its rate into ``w`` (W_X, W_XD) for element row e of
    ``fp`` (s_i, s_j, A_i, A_j first). Returns ``geo``: the frames Mi, Mj (ground, row-major) and the
    lever arms of the point p_j on j from the centre of mass of j and from that of i (p_j - r_i: the
    reaction on i acts at p_j), 24 scalars."""
    i0, i1, i2, i3, i4, i5, i6, i7, i8 = frame(kin, bi, fp, e, O_AI)
    j0, j1, j2, j3, j4, j5, j6, j7, j8 = frame(kin, bj, fp, e, O_AJ)
    ai0, ai1, ai2 = lever(kin, bi, fp[e, O_SI], fp[e, O_SI + 1], fp[e, O_SI + 2])
    aj0, aj1, aj2 = lever(kin, bj, fp[e, O_SJ], fp[e, O_SJ + 1], fp[e, O_SJ + 2])
    wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
    wj0, wj1, wj2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
    pj0, pj1, pj2 = kin[bj, 0] + aj0, kin[bj, 1] + aj1, kin[bj, 2] + aj2
    d0 = pj0 - (kin[bi, 0] + ai0)
    d1 = pj1 - (kin[bi, 1] + ai1)
    d2 = pj2 - (kin[bi, 2] + ai2)
    # rate of d seen from the rotating frame i: d' - w_i x d
    e0 = (kin[bj, 12] + wj1 * aj2 - wj2 * aj1) - (kin[bi, 12] + wi1 * ai2 - wi2 * ai1) - (wi1 * d2 - wi2 * d1)
    e1 = (kin[bj, 13] + wj2 * aj0 - wj0 * aj2) - (kin[bi, 13] + wi2 * ai0 - wi0 * ai2) - (wi2 * d0 - wi0 * d2)
    e2 = (kin[bj, 14] + wj0 * aj1 - wj1 * aj0) - (kin[bi, 14] + wi0 * ai1 - wi1 * ai0) - (wi0 * d1 - wi1 * d0)
    w[W_X] = i0 * d0 + i3 * d1 + i6 * d2
    w[W_X + 1] = i1 * d0 + i4 * d1 + i7 * d2
    w[W_X + 2] = i2 * d0 + i5 * d1 + i8 * d2
    w[W_XD] = i0 * e0 + i3 * e1 + i6 * e2
    w[W_XD + 1] = i1 * e0 + i4 * e1 + i7 * e2
    w[W_XD + 2] = i2 * e0 + i5 * e1 + i8 * e2
    # rotation vector of Rrel = Mi^T Mj (as ``relative_rotvec``), entries r_rc = Mi[:, r] . Mj[:, c]
    th0, th1, th2 = rotvec3(i0 * j0 + i3 * j3 + i6 * j6, i1 * j1 + i4 * j4 + i7 * j7, i2 * j2 + i5 * j5 + i8 * j8,
                            (i2 * j1 + i5 * j4 + i8 * j7) - (i1 * j2 + i4 * j5 + i7 * j8),
                            (i0 * j2 + i3 * j5 + i6 * j8) - (i2 * j0 + i5 * j3 + i8 * j6),
                            (i1 * j0 + i4 * j3 + i7 * j6) - (i0 * j1 + i3 * j4 + i6 * j7))
    w[W_X + 3] = th0
    w[W_X + 4] = th1
    w[W_X + 5] = th2
    # relative angular velocity in frame j, then theta' = Jr^-1 w_rel
    dw0 = wj0 - wi0
    dw1 = wj1 - wi1
    dw2 = wj2 - wi2
    r0, r1, r2 = jr_inv_mul3(th0, th1, th2, j0 * dw0 + j3 * dw1 + j6 * dw2, j1 * dw0 + j4 * dw1 + j7 * dw2,
                             j2 * dw0 + j5 * dw1 + j8 * dw2, 1.0)
    w[W_XD + 3] = r0
    w[W_XD + 4] = r1
    w[W_XD + 5] = r2
    return (i0, i1, i2, i3, i4, i5, i6, i7, i8, j0, j1, j2, j3, j4, j5, j6, j7, j8,
            aj0, aj1, aj2, pj0 - kin[bi, 0], pj1 - kin[bi, 1], pj2 - kin[bi, 2])


@njit(inline="always")
def apply_generalised(F, bi, bj, w, geo):
    """Apply the generalised force g = dV/d[dx; theta] (bushing frame, ``w[W_G:W_G + 6]``) to bodies
    i and j, with the deflection in ``w`` and the frames and lever arms ``geo`` of ``deflection``."""
    g0, g1, g2, g3, g4, g5 = w[W_G], w[W_G + 1], w[W_G + 2], w[W_G + 3], w[W_G + 4], w[W_G + 5]
    f0 = geo[0] * g0 + geo[1] * g1 + geo[2] * g2
    f1 = geo[3] * g0 + geo[4] * g1 + geo[5] * g2
    f2 = geo[6] * g0 + geo[7] * g1 + geo[8] * g2
    add_force(F, bj, -f0, -f1, -f2, geo[18], geo[19], geo[20])
    add_force(F, bi, f0, f1, f2, geo[21], geo[22], geo[23])
    m0, m1, m2 = jr_inv_mul3(w[W_X + 3], w[W_X + 4], w[W_X + 5], g3, g4, g5, -1.0)
    t0 = geo[9] * m0 + geo[10] * m1 + geo[11] * m2
    t1 = geo[12] * m0 + geo[13] * m1 + geo[14] * m2
    t2 = geo[15] * m0 + geo[16] * m1 + geo[17] * m2
    add_torque(F, bj, -t0, -t1, -t2)
    add_torque(F, bi, t0, t1, t2)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    w = scratch(N_WORK)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        geo = deflection(kin, bi, bj, fp, e, w)
        if ip[e, N_COMMON] == 1:
            for r in range(6):
                w[W_G + r] = -fp[e, O_PRE + r] + (fp[e, O_K + 7 * r] * w[W_X + r] + fp[e, O_C + 7 * r] * w[W_XD + r])
        else:
            for r in range(6):
                s = -fp[e, O_PRE + r]
                for c in range(6):
                    s += fp[e, O_K + 6 * r + c] * w[W_X + c] + fp[e, O_C + 6 * r + c] * w[W_XD + c]
                w[W_G + r] = s
        apply_generalised(F, bi, bj, w, geo)
        o = ip[e, IP_OUT]
        for k in range(6):
            eout[o + k] = -w[W_G + k]
            eout[o + 6 + k] = w[W_X + k]


FAMILY = Family(name="bushing", tags=("bushing",), schema=BushingSpec, kernel=kernel, pack=pack,
                n_ip=1, n_fp=FRAME.size + TAIL.size, doc=__doc__)
