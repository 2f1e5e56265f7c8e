"""Zero-mass links (paper S pp. 444-447; docs/architecture.md, "Zero-mass links"): the check that
each is held by its elements (a free spin about its own axis gets a small regularising damping, any
other free direction is an error naming the body), and their condensation out of a linear model.

A zero-mass link's velocity rows are the balance of its elements' forces and moments
(``judder.mbs.bodies.massless_dynamics_one``). The integrator solves them with everything else (the
Newton matrix's diagonal is 0 on them); the linear model eliminates them (a Schur complement), so
A is an ordinary state matrix whose modes are those of the bodies with mass.
"""

from __future__ import annotations

import numpy as np

from judder.errors import ModelError
from judder.mbs.bodies import I_REF, M_REF, massless_bodies

_L = 0.1          # m: a rotation counts as the displacement it gives at this radius
_TAU = 1e-3       # s: a damping counts as the stiffness it gives at this time scale
_FREE = 1e-7      # a direction is free when its stiffness and damping are below this share of the largest
_REG = 1e-4       # the regularising damping's share of the largest (at 1e-6 Newton took 3.3 iterations a step)


def _scaled_balance(A: np.ndarray, nb: int, b: int) -> tuple[np.ndarray, np.ndarray]:
    """The stiffness and damping of link b's balance in its own pose and velocity, in comparable units
    (N/m: rotations at radius _L, moments over _L, damping times 1/_TAU)."""
    rows = 6 * nb + 6 * b + np.arange(6)
    s = np.array([M_REF] * 3 + [I_REF] * 3)[:, None]        # rows back to force and moment
    D = np.diag([1.0, 1.0, 1.0, 1.0 / _L, 1.0 / _L, 1.0 / _L])
    K = -s * A[np.ix_(rows, 6 * b + np.arange(6))]
    C = -s * A[np.ix_(rows, 6 * nb + 6 * b + np.arange(6))]
    return D @ K @ D, D @ C @ D / _TAU


def support_massless(cm) -> None:
    """Check at compile time (the model's Jacobian at the initial pose, at rest) that each zero-mass
    link's elements can balance every force and moment on it: no direction of its balance rows is
    left without stiffness or damping (the left null space of [K, C]). A link that no element can
    turn about one axis (a rod between two ball joints: the joints act at points on its axis, so
    nothing gives a moment about it) gets a regularising damping about that axis in its ``bp`` row:
    its balance would otherwise be singular in the Newton matrix, and the spin rate it fixes (~0)
    acts on nothing. Any other free direction is an error naming the body. Recorded in
    ``cm.extra["massless_spin"]`` (body -> axis in body axes, damping N m s/rad)."""
    from judder.solve.linearize import reduced_jacobian
    nb = cm.nb
    bp = cm.M.bodies
    y = cm.y0.copy()
    for b in range(nb):            # at rest: a joint's damping force turning with a link is no support
        y[13 * b + 7:13 * b + 13] = 0.0
    A = reduced_jacobian(cm, y)
    spin = {}
    for b in massless_bodies(bp, nb):
        name = cm.body_names[b]
        Ks, Cs = _scaled_balance(A, nb, b)
        U, sv, _ = np.linalg.svd(np.hstack([Ks, Cs]))
        smax = sv[0]
        free = U[:, sv <= _FREE * smax].T if smax > 0 else np.eye(6)
        if len(free) == 0:
            continue
        mom = free[0, 3:] if len(free) == 1 else np.zeros(3)
        if len(free) > 1 or np.linalg.norm(mom) < 0.1:
            raise ModelError(f"massless body {name!r} is free in {len(free)} direction(s) (no stiffness nor "
                             "damping from its elements): a zero-mass link must be held in all six but a spin "
                             "about its own axis", file=cm.file, field=f"bodies.{name}")
        e = mom / np.linalg.norm(mom)
        c = _REG * smax * _TAU * _L * _L
        bp[b, 11:14] = e
        bp[b, 14] = c
        spin[name] = (e.tolist(), float(c))
    cm.extra["massless_spin"] = spin


def condense(cm, A, B, C, D, y_ref, t, out_idx):
    """Eliminate the zero-mass links' velocities from the linear model in the layout of
    ``judder.solve.linearize``: their rows are the balance 0 = A_aa v_a + A_ar x_r + B_a u, so
    v_a = L x_r + L_u u (a Schur complement; A_aa is the links' damping). The other rows take
    that in; the v_a rows become v_a' = L x_r' (their columns are zero: the 6 zero eigenvalues
    they add have no pose or mass in them, and ``modes`` skips them); the outputs read v_a through
    L and a link's acceleration through v_a' (its rows of ydot are forces). The acceleration's
    part L_u u' of an input that acts on a link directly is left out."""
    nb = cm.nb
    ml = massless_bodies(cm.M.bodies, nb)
    a = np.array([6 * nb + 6 * b + k for b in ml for k in range(6)], dtype=int)
    r = np.setdiff1d(np.arange(A.shape[0]), a)
    Aaa = A[np.ix_(a, a)]
    sv = np.linalg.svd(Aaa, compute_uv=False)
    if sv[-1] <= 1e-12 * sv[0]:
        worst = min(ml, key=lambda b: np.linalg.svd(A[np.ix_(6 * nb + 6 * b + np.arange(6),
                                                              6 * nb + 6 * b + np.arange(6))],
                                                    compute_uv=False)[-1])
        name = cm.body_names[worst]
        raise ModelError(f"massless body {name!r} has no damping in some direction: its velocity is not fixed by "
                         "its force balance, and the linear model cannot condense it (give its elements damping "
                         "in every direction)", file=cm.file, field=f"bodies.{name}")
    L = -np.linalg.solve(Aaa, A[np.ix_(a, r)])
    Lu = -np.linalg.solve(Aaa, B[a]) if B.shape[1] else np.zeros((len(a), 0))
    A2 = np.zeros_like(A)
    A2[np.ix_(r, r)] = A[np.ix_(r, r)] + A[np.ix_(r, a)] @ L
    A2[np.ix_(a, r)] = L @ A2[np.ix_(r, r)]
    B2 = np.zeros_like(B)
    B2[r] = B[r] + A[np.ix_(r, a)] @ Lu
    B2[a] = L @ B2[r]
    if len(out_idx) == 0:
        return A2, B2, C, D
    # outputs: d(output)/d(ydot on the links' rows), exact (the sensors are linear in ydot)
    W = cm.work()
    yd = cm.f(t, y_ref, W=W)
    out = np.empty(len(cm.channel_names))
    cm.call("sensors_of", np.ascontiguousarray(y_ref), W, yd, cm.chi, cm.chf, out)
    o0 = out[out_idx].copy()
    rows = np.array([13 * b + 7 + k for b in ml for k in range(6)], dtype=int)
    E = np.empty((len(out_idx), len(a)))
    for k, i in enumerate(rows):
        yd1 = yd.copy()
        yd1[i] += 1.0
        cm.call("sensors_of", np.ascontiguousarray(y_ref), W, yd1, cm.chi, cm.chf, out)
        E[:, k] = out[out_idx] - o0
    Cc = C + E @ (A2[a] - A[a])
    Dc = D + E @ (B2[a] - B[a])
    C2 = Cc.copy()
    C2[:, r] += Cc[:, a] @ L
    C2[:, a] = 0.0
    return A2, B2, C2, Dc + Cc[:, a] @ Lu
