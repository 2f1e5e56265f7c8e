"""Small compiled helpers shared by element kernels: points, velocities and frames of bodies."""

from __future__ import annotations

import math

from judder.jit import njit


@njit(inline="always")
def body_point(kin, b, s, p, vp, a):
    """Ground position p, velocity vp and lever arm a = R s of the point s (body coordinates) of body b."""
    R = kin[b, 3:12]
    a[0] = R[0] * s[0] + R[1] * s[1] + R[2] * s[2]
    a[1] = R[3] * s[0] + R[4] * s[1] + R[5] * s[2]
    a[2] = R[6] * s[0] + R[7] * s[1] + R[8] * s[2]
    w0, w1, w2 = kin[b, 15], kin[b, 16], kin[b, 17]
    for k in range(3):
        p[k] = kin[b, k] + a[k]
    vp[0] = kin[b, 12] + w1 * a[2] - w2 * a[1]
    vp[1] = kin[b, 13] + w2 * a[0] - w0 * a[2]
    vp[2] = kin[b, 14] + w0 * a[1] - w1 * a[0]


@njit(inline="always")
def body_frame(kin, b, A, M):
    """Ground axes M = R A (3x3, row-major flat) of a frame A fixed in body b."""
    R = kin[b, 3:12]
    for r in range(3):
        for c in range(3):
            M[3 * r + c] = R[3 * r] * A[c] + R[3 * r + 1] * A[3 + c] + R[3 * r + 2] * A[6 + c]


@njit(inline="always")
def add_force(F, b, f0, f1, f2, a0, a1, a2):
    """Add force f at lever arm a (from the centre of mass of b) to body b."""
    F[b, 0] += f0
    F[b, 1] += f1
    F[b, 2] += f2
    F[b, 3] += a1 * f2 - a2 * f1
    F[b, 4] += a2 * f0 - a0 * f2
    F[b, 5] += a0 * f1 - a1 * f0


@njit(inline="always")
def add_torque(F, b, t0, t1, t2):
    F[b, 3] += t0
    F[b, 4] += t1
    F[b, 5] += t2


@njit(inline="always")
def line(kin, bi, bj, si, sj, w, ai, aj):
    """The line from point ``si`` on body bi to ``sj`` on bj: unit vector (n0, n1, n2), length L
    and its rate; ``ai``/``aj`` receive the lever arms from each centre of mass. ``w``: 12 floats."""
    body_point(kin, bi, si, w[0:3], w[6:9], ai)
    body_point(kin, bj, sj, w[3:6], w[9:12], aj)
    d0, d1, d2 = w[3] - w[0], w[4] - w[1], w[5] - w[2]
    L = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) + 1e-300
    n0, n1, n2 = d0 / L, d1 / L, d2 / L
    Ld = n0 * (w[9] - w[6]) + n1 * (w[10] - w[7]) + n2 * (w[11] - w[8])
    return n0, n1, n2, L, Ld


@njit(inline="always")
def apply_contact(F, kin, bi, bj, fx, fy, fz, mx, my, mz, x0, x1, x2, y0, y1, y2, n0, n1, n2,
                  r0, r1, r2, px, py, pz):
    """Forces ``(fx, fy, fz)`` and moments along (heading, lateral, normal) at the contact point on
    the wheel body ``bj`` (lever ``r`` from its centre of mass), the reaction on ``bi`` (ground)."""
    g0 = fx * x0 + fy * y0 + fz * n0
    g1 = fx * x1 + fy * y1 + fz * n1
    g2 = fx * x2 + fy * y2 + fz * n2
    m0 = mx * x0 + my * y0 + mz * n0
    m1 = mx * x1 + my * y1 + mz * n1
    m2 = mx * x2 + my * y2 + mz * n2
    add_force(F, bj, g0, g1, g2, r0, r1, r2)
    add_torque(F, bj, m0, m1, m2)
    add_force(F, bi, -g0, -g1, -g2, px - kin[bi, 0], py - kin[bi, 1], pz - kin[bi, 2])
    add_torque(F, bi, -m0, -m1, -m2)
