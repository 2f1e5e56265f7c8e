"""Rigid-body kinematics and Newton-Euler equations, compiled.

State of body b at ``y[13 b : 13 b + 13]``: centre-of-mass position r (ground), unit quaternion q
(body -> ground), velocity v (ground), angular velocity w (body axes). ``bp`` rows: mass, inertia
about the centre of mass in body axes (9), its inverse (9).

A zero-mass link (docs/architecture.md, "Zero-mass links") has the row: reference mass M_REF,
I_REF times the identity, then MASSLESS (-1, where an inverse inertia's first entry is positive),
the body-axis unit vector of a free spin about its own axis (or 0) and the regularising damping
about it. Its velocity "rates" are then the force over M_REF and the body-axis moment over I_REF:
residuals of the balance M v' = F with M = 0, which the integrator solves for the velocity.
"""

from __future__ import annotations

import numpy as np

from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.mbs.rotations import quat_to_matrix

NBS = 13          # states per body
NBP = 19          # floats per body parameter row
MASSLESS = -1.0   # bp[b, 10] of a zero-mass link
M_REF = 1.0       # kg: the force row of a zero-mass link is F / M_REF (any scale: rows are rescaled by it)
I_REF = 0.01      # kg m^2: and its moment row tau / I_REF (radius 0.1 m)


def massless_row(axis=(0.0, 0.0, 0.0), c_reg: float = 0.0) -> np.ndarray:
    """The ``bp`` row of a zero-mass link; ``axis``/``c_reg``: a free spin and its damping."""
    row = np.zeros(NBP)
    row[0] = M_REF
    row[1:10] = (I_REF * np.eye(3)).ravel()
    row[10] = MASSLESS
    row[11:14] = axis
    row[14] = c_reg
    return row


def massless_bodies(bp: np.ndarray, nb: int) -> np.ndarray:
    """Indices of the zero-mass links."""
    return np.flatnonzero(bp[:nb, 10] == MASSLESS)


def velocity_flags(bp: np.ndarray, nb: int) -> np.ndarray:
    """Per velocity row (6 a body): 1 for a body with mass, 0 for a zero-mass link (the diagonal of
    the Newton matrix G = diag(flag) - beta J on those rows)."""
    f = np.ones(6 * nb)
    for b in massless_bodies(bp, nb):
        f[6 * b:6 * b + 6] = 0.0
    return f


def massless_workspace(bp: np.ndarray, nb: int, n: int) -> dict:
    """The Newton workspace's zero-mass-link arrays (``judder.solve.newton.NewtonWorkspace``)."""
    rows = [NBS * b + k for b in massless_bodies(bp, nb) for k in range(7, 13)]
    return {"vflag": velocity_flags(bp, nb), "mrows": np.asarray(rows, dtype=np.int64), "vdot": np.zeros(n)}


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
    R = scratch(9).reshape((3, 3))
    for b in range(nb):
        body_kinematics_one(y, b, kin, R)
    g = nb
    for k in range(21):
        kin[g, k] = 0.0
    kin[g, 3] = 1.0
    kin[g, 7] = 1.0
    kin[g, 11] = 1.0


@njit(inline="always")
def quaternion_rate(y, o, ydot):
    """q' = q (0, w) / 2 of the body whose states start at o; returns its body-axis w."""
    q0, q1, q2, q3 = y[o + 3], y[o + 4], y[o + 5], y[o + 6]
    w0, w1, w2 = y[o + 10], y[o + 11], y[o + 12]
    ydot[o + 3] = 0.5 * (-q1 * w0 - q2 * w1 - q3 * w2)
    ydot[o + 4] = 0.5 * (q0 * w0 + q2 * w2 - q3 * w1)
    ydot[o + 5] = 0.5 * (q0 * w1 + q3 * w0 - q1 * w2)
    ydot[o + 6] = 0.5 * (q0 * w2 + q1 * w1 - q2 * w0)
    return w0, w1, w2


@njit(inline="always")
def body_torque(kin, F, b):
    """The summed torque on body b (ground axes in F) in its body axes: R^T tau."""
    t0 = kin[b, 3] * F[b, 3] + kin[b, 6] * F[b, 4] + kin[b, 9] * F[b, 5]
    t1 = kin[b, 4] * F[b, 3] + kin[b, 7] * F[b, 4] + kin[b, 10] * F[b, 5]
    t2 = kin[b, 5] * F[b, 3] + kin[b, 8] * F[b, 4] + kin[b, 11] * F[b, 5]
    return t0, t1, t2


@njit(cache=False)
def body_dynamics_one(y, b, bp, grav, kin, F, ydot):
    """Derivatives of the states of body b from the summed element forces ``F`` (ground axes); a
    zero-mass link's are overwritten after (``massless_dynamics``), so this path stays as it was."""
    o = NBS * b
    m = bp[b, 0]
    for k in range(3):
        ydot[o + k] = y[o + 7 + k]
        ydot[o + 7 + k] = F[b, k] / m + grav[k]
    w0, w1, w2 = quaternion_rate(y, o, ydot)
    t0, t1, t2 = body_torque(kin, F, b)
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
def massless_dynamics_one(y, b, bp, kin, F, ydot):
    """A zero-mass link: pose rates from the velocities as for any body; the velocity rows hold the
    force (ground axes) over M_REF and the body-axis moment over I_REF, no gravity nor gyroscopic
    term (they scale with the mass), less the regularising damping about a free spin axis."""
    o = NBS * b
    mr = bp[b, 0]
    ir = bp[b, 1]
    for k in range(3):
        ydot[o + k] = y[o + 7 + k]
        ydot[o + 7 + k] = F[b, k] / mr
    w0, w1, w2 = quaternion_rate(y, o, ydot)
    t0, t1, t2 = body_torque(kin, F, b)
    cw = bp[b, 14] * (bp[b, 11] * w0 + bp[b, 12] * w1 + bp[b, 13] * w2)
    ydot[o + 10] = (t0 - cw * bp[b, 11]) / ir
    ydot[o + 11] = (t1 - cw * bp[b, 12]) / ir
    ydot[o + 12] = (t2 - cw * bp[b, 13]) / ir


@njit(cache=False)
def massless_dynamics(y, nb, bp, kin, F, ydot):
    """The rows of the zero-mass links (after ``body_dynamics_one`` of every body)."""
    for b in range(nb):
        if bp[b, 10] == MASSLESS:
            massless_dynamics_one(y, b, bp, kin, F, ydot)


@njit(cache=False)
def body_dynamics(y, nb, bp, grav, kin, F, ydot):
    """Derivatives of every body's states."""
    for b in range(nb):
        body_dynamics_one(y, b, bp, grav, kin, F, ydot)
    massless_dynamics(y, nb, bp, kin, F, ydot)
