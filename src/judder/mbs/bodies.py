"""Rigid-body kinematics and Newton-Euler equations, compiled.

State of body b at ``y[13 b : 13 b + 13]``: centre-of-mass position r (ground), unit quaternion q
(body -> ground), velocity v (ground), angular velocity w (body axes). ``bp`` rows: mass, inertia
about the centre of mass in body axes (9), its inverse (9).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from judder.mbs.rotations import quat_to_matrix

NBS = 13          # states per body
NBP = 19          # floats per body parameter row


@njit(cache=False)
def body_kinematics_one(y, b, kin, R):
    """Fill ``kin`` row b (r, R row-major, v, w ground, w body) from the states of body b."""
    o = NBS * b
    quat_to_matrix(y[o + 3], y[o + 4], y[o + 5], y[o + 6], R)
    for k in range(3):
        kin[b, k] = y[o + k]
        kin[b, 12 + k] = y[o + 7 + k]
        kin[b, 18 + k] = y[o + 10 + k]
    for r in range(3):
        for c in range(3):
            kin[b, 3 + 3 * r + c] = R[r, c]
    w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
    for r in range(3):
        kin[b, 15 + r] = R[r, 0] * w0 + R[r, 1] * w1 + R[r, 2] * w2


@njit(cache=False)
def body_kinematics(y, nb, kin):
    """Fill ``kin`` rows for every body; the last row is ground."""
    R = np.empty((3, 3))
    for b in range(nb):
        body_kinematics_one(y, b, kin, R)
    g = nb
    for k in range(21):
        kin[g, k] = 0.0
    kin[g, 3] = 1.0
    kin[g, 7] = 1.0
    kin[g, 11] = 1.0


@njit(cache=False)
def body_dynamics_one(y, b, bp, grav, kin, F, ydot):
    """Derivatives of the states of body b from the summed element forces ``F`` (ground axes)."""
    o = NBS * b
    m = bp[b, 0]
    for k in range(3):
        ydot[o + k] = y[o + 7 + k]
        ydot[o + 7 + k] = F[b, k] / m + grav[k]
    q0, q1, q2, q3 = y[o + 3], y[o + 4], y[o + 5], y[o + 6]
    w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
    ydot[o + 3] = 0.5 * (-q1 * w0 - q2 * w1 - q3 * w2)
    ydot[o + 4] = 0.5 * (q0 * w0 + q2 * w2 - q3 * w1)
    ydot[o + 5] = 0.5 * (q0 * w1 + q3 * w0 - q1 * w2)
    ydot[o + 6] = 0.5 * (q0 * w2 + q1 * w1 - q2 * w0)
    # torque to body axes: tau_b = R^T tau
    t0 = kin[b, 3] * F[b, 3] + kin[b, 6] * F[b, 4] + kin[b, 9] * F[b, 5]
    t1 = kin[b, 4] * F[b, 3] + kin[b, 7] * F[b, 4] + kin[b, 10] * F[b, 5]
    t2 = kin[b, 5] * F[b, 3] + kin[b, 8] * F[b, 4] + kin[b, 11] * F[b, 5]
    # inertia and its inverse read in place (slices of bp would cost reference-count updates)
    h0 = bp[b, 1] * w0 + bp[b, 2] * w1 + bp[b, 3] * w2
    h1 = bp[b, 4] * w0 + bp[b, 5] * w1 + bp[b, 6] * w2
    h2 = bp[b, 7] * w0 + bp[b, 8] * w1 + bp[b, 9] * w2
    # J w' = tau_b - w x (J w)
    r0 = t0 - (w1 * h2 - w2 * h1)
    r1 = t1 - (w2 * h0 - w0 * h2)
    r2 = t2 - (w0 * h1 - w1 * h0)
    ydot[o + 10] = bp[b, 10] * r0 + bp[b, 11] * r1 + bp[b, 12] * r2
    ydot[o + 11] = bp[b, 13] * r0 + bp[b, 14] * r1 + bp[b, 15] * r2
    ydot[o + 12] = bp[b, 16] * r0 + bp[b, 17] * r1 + bp[b, 18] * r2


@njit(cache=False)
def body_dynamics(y, nb, bp, grav, kin, F, ydot):
    """Derivatives of every body's states."""
    for b in range(nb):
        body_dynamics_one(y, b, bp, grav, kin, F, ydot)
