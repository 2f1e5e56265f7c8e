"""The switching laws in the Newton matrix (docs/architecture.md, "Switching laws in the Newton
matrix"): a tracked law's slopes taken into every Newton solve by a low-rank update of the
factorised matrix, and the check that none switched at a step's first iterate.

A template like ``judder.solve.kernels``: ``judder.mbs.codegen`` appends everything below the marker
to the generated model module, between the Newton solve and the integrator that call each other.
"""

from judder.jit import njit
from judder.solve.newton import schur_solve  # noqa: F401  (inlined)

f_eval = None  # judder.solve.kernels's, in the generated module

# --- BEGIN KERNELS ---

# --- switching laws in the Newton matrix (docs/architecture.md) ---------------------------------
# A tracked law (Packed.tangent) acts on the bodies only through its scalar force F(q, q'), so its
# part of J is B (k dq/dy + c dq'/dy) with B = d ydot / dF and the slopes k = dF/dq, c = dF/dq'.
# When a tooth contact closes, k jumps by orders of magnitude within a step: instead of renewing
# the Jacobian and refactorising, each Newton solve takes the present slopes by a rank-m update
# (Sherman-Morrison-Woodbury) of the factorised matrix. B comes from one evaluation with a unit
# force added to the law's; dq/dy and dq'/dy from the grouped Jacobian's evaluations (JG.TA).

@njit(inline="always")
def _slope(eout, i):
    """A law's slope from the element's outputs (index -1: a slope that is always 0)."""
    return eout[i] if i >= 0 else 0.0


@njit(cache=True)
def tangent_pending(W, NW):
    """The tracked laws' slopes at the state W was last evaluated at (the coming renewal's)."""
    eout = W[2]
    for m in range(NW.tg.shape[0]):
        NW.tgK[m, 4] = _slope(eout, NW.tg[m, 3])
        NW.tgK[m, 5] = _slope(eout, NW.tg[m, 4])


@njit(cache=True)
def tangent_renewed(t, y, M, W, du, f0, J, NW, JG, gsel, full):
    """After a renewal of all columns (``full``, at (t, y) with rates ``f0``) or of the groups
    ``gsel``: a law whose state column was renewed has the pending slopes in J. A full renewal also
    takes B = d ydot / dF: one evaluation with a unit force added to the law's (its offset
    parameter), exact since the rates are linear in the forces."""
    n = y.shape[0]
    for m in range(NW.tg.shape[0]):
        s = NW.tg[m, 0]
        renewed = full
        if not full:
            for g in gsel:
                for q in range(JG.gptr[g], JG.gptr[g + 1]):
                    if JG.gcols[q] == s:
                        renewed = True
        if not renewed:
            continue
        cnt = 0                        # where dq/dy or dq'/dy is not zero (the law's bodies, s)
        for q in range(n):
            if JG.TA[m, 0, q] != 0.0 or JG.TA[m, 1, q] != 0.0:
                cnt += 1
                NW.tgI[m, cnt] = q
        NW.tgI[m, 0] = cnt
        NW.tgK[m, 0] = NW.tgK[m, 4]
        NW.tgK[m, 1] = NW.tgK[m, 5]
        if full and cnt > 0:
            row, col = NW.tg[m, 5], NW.tg[m, 6]
            B = NW.tgB[m]
            M.fp[row, col] = 1.0
            f_eval(t, y, M, W, du, B)
            M.fp[row, col] = 0.0
            for i in range(n):
                B[i] -= f0[i]
            NW.tgK[m, 3] = 1.0


@njit(cache=True)
def tangent_factored(nb, NW, JG):
    """After a factorisation: u_m = G^-1 B_m and the products dq/dy . u_j, dq'/dy . u_j."""
    mt = NW.tg.shape[0]
    n = NW.tgU.shape[1]
    for m in range(mt):
        u = NW.tgU[m]
        for i in range(n):
            u[i] = NW.tgB[m, i]
        for i in NW.lidx:
            u[i] = 0.0
        if NW.tgK[m, 3] > 0.0:
            schur_solve(u, nb, NW)
    for i in range(mt):
        for j in range(mt):
            s0 = 0.0
            s1 = 0.0
            for p in range(1, NW.tgI[i, 0] + 1):
                q = NW.tgI[i, p]
                s0 += JG.TA[i, 0, q] * NW.tgU[j, q]
                s1 += JG.TA[i, 1, q] * NW.tgU[j, q]
            NW.tgAU[i, j, 0] = s0
            NW.tgAU[i, j, 1] = s1


@njit(cache=True)
def tangent_correct(x, W, NW, JG, beta):
    """x = G^-1 r becomes the solve with the laws' present slopes (in W's outputs) in the matrix:
    G' = G - beta B w^T, w = dk dq/dy + dc dq'/dy, dk and dc the slopes' changes since J. Left as
    it is where the update would dominate the matrix (a pivot of the small system under 0.05)."""
    mt = NW.tg.shape[0]
    n = x.shape[0]
    eout = W[2]
    S = NW.tgS
    moved = False                     # nothing to do (every law where J has it): no products either
    for i in range(mt):
        if NW.tgK[i, 3] > 0.0 and (_slope(eout, NW.tg[i, 3]) != NW.tgK[i, 0]
                                   or _slope(eout, NW.tg[i, 4]) != NW.tgK[i, 1]):
            moved = True
    if not moved:
        return
    for i in range(mt):
        dk = 0.0
        dc = 0.0
        if NW.tgK[i, 3] > 0.0:
            dk = _slope(eout, NW.tg[i, 3]) - NW.tgK[i, 0]
            dc = _slope(eout, NW.tg[i, 4]) - NW.tgK[i, 1]
        ax = 0.0
        avx = 0.0
        for p in range(1, NW.tgI[i, 0] + 1):
            q = NW.tgI[i, p]
            ax += JG.TA[i, 0, q] * x[q]
            avx += JG.TA[i, 1, q] * x[q]
        S[i, mt] = dk * ax + dc * avx
        for j in range(mt):
            S[i, j] = (1.0 if i == j else 0.0) - beta * (dk * NW.tgAU[i, j, 0] + dc * NW.tgAU[i, j, 1])
    for p in range(mt):               # near the identity: no pivoting
        if abs(S[p, p]) < 0.05:
            return
        for i in range(p + 1, mt):
            fct = S[i, p] / S[p, p]
            for j in range(p, mt + 1):
                S[i, j] -= fct * S[p, j]
    for p in range(mt - 1, -1, -1):
        v = S[p, mt]
        for j in range(p + 1, mt):
            v -= S[p, j] * S[j, mt + 1]
        S[p, mt + 1] = v / S[p, p]
    for j in range(mt):
        z = beta * S[j, mt + 1]
        for q in range(n):
            x[q] += z * NW.tgU[j, q]


@njit(cache=True)
def laws_quiet(W, NW):
    """At a step's first iterate: True when no tracked law's slope moved by more than a quarter
    since the last step's first iterate (no contact closing or friction switching); the slopes
    are kept for the next step (NW.tgK columns 2 and 6)."""
    eout = W[2]
    quiet = True
    for m in range(NW.tg.shape[0]):
        k = _slope(eout, NW.tg[m, 3])
        c = _slope(eout, NW.tg[m, 4])
        if abs(k - NW.tgK[m, 2]) > 0.25 * max(abs(k), abs(NW.tgK[m, 2])):
            quiet = False
        if abs(c - NW.tgK[m, 6]) > 0.25 * max(abs(c), abs(NW.tgK[m, 6])):
            quiet = False
        NW.tgK[m, 2] = k
        NW.tgK[m, 6] = c
    return quiet
