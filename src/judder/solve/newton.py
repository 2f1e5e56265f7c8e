"""Compiled Newton linear algebra: the structured solve of G = I - beta J (poses and internal states
eliminated, block-sparse LU in the body velocities) and the transport of the Newton matrix along
each body's rotation since the Jacobian.

A template like ``judder.solve.kernels``: ``judder.mbs.codegen`` appends everything below the marker
to the generated model module, next to the integrator that calls it.
"""

import math
from typing import NamedTuple

import numpy as np

from judder.jit import njit


class NewtonWorkspace(NamedTuple):
    """Arrays of the structured Newton solve (made by ``judder.solve.simulate.newton_workspace``);
    Numba compiles attribute access to the same code as a positional tuple."""
    zblk: np.ndarray      # per state block: first state, size, first two bodies (-1: ground)
    lp: np.ndarray        # per block: P-space columns of its body slots (7 a slot, -1 none)
    lv: np.ndarray        # per block: V-space columns (6 a slot)
    Ppi: np.ndarray       # per body: inverse of its 7x7 pose block
    T: np.ndarray         # per body: Ppi times the pose-velocity block
    GVP: np.ndarray       # velocity rows against pose columns: a 6x7 block per coupled pair (adjp)
    S: np.ndarray         # the reduced velocity system and its block LU factors
    spiv: np.ndarray      # its pivots
    Zi: np.ndarray        # per block: inverse of its state block
    GZP: np.ndarray
    GZV: np.ndarray
    We: np.ndarray        # G_VZ Zi
    adjp: np.ndarray      # coupled bodies (CSR)
    adji: np.ndarray
    order: np.ndarray     # block elimination order
    latp: np.ndarray      # filled pattern (CSR)
    lati: np.ndarray
    ms: np.ndarray        # row scales (mass, inertia) of the velocity rows
    qJ: np.ndarray        # body quaternions at the Jacobian
    rg_ptr: np.ndarray    # per state: Jacobian groups a partial renewal takes (CSR)
    rg_idx: np.ndarray
    rb_ptr: np.ndarray    # per state: bodies those columns reach (CSR)
    rb_idx: np.ndarray
    Yz: np.ndarray        # per block: G_ZV - G_ZP T
    BZ: np.ndarray        # per block: forward-pass right-hand side
    lidx: np.ndarray      # states solved by their elements over the step (local integration), or none
    LUd: np.ndarray       # the velocity system's factors in 6x6 blocks (block_lu_pack): diagonal,
    LUl: np.ndarray       # below (transposed) and right of each block, per later block
    LUu: np.ndarray
    vflag: np.ndarray     # per velocity row: 1, or 0 for a zero-mass link's (G = diag(flag) - beta J)
    mrows: np.ndarray     # the states of those rows (empty without zero-mass links)
    vdot: np.ndarray      # per state: the integration formula's derivative on those rows (sensors)
    wa: np.ndarray        # schur_solve's work vectors (pose part, velocity part, state block):
    wrt: np.ndarray       # allocated once here, not at every solve (docs/architecture.md,
    wbz: np.ndarray       # "Reference counts and allocations")
    step: np.ndarray      # integrate's six state vectors (iterate, f, residual, a, predictor, ydot)
    pose_sparse: np.ndarray  # [0] = 1 when every body's Ppi and T have the pose-rate structure
    fsel: np.ndarray      # per family (codegen's order): 1 when a sensor reads one of its outputs
    trot: np.ndarray      # (nb, 5) each body's turn since the Jacobian, and whether it turned (transport)
    # tracked scalar laws (CompiledModel.tangents; none when off): the Newton matrix follows their
    # slopes between Jacobians by a rank-m update (tangents.tangent_*; docs/architecture.md)
    tg: np.ndarray        # (m, 7) state s, outputs q, q', dF/dq, dF/dq', the element's row, its force offset
    tgB: np.ndarray       # (m, n) d ydot / dF at the last full Jacobian
    tgU: np.ndarray       # (m, n) G^-1 B after each factorisation
    tgK: np.ndarray       # (m, 7) slopes in J (k, c), k at the last first iterate, B valid, pending (k, c), c at it
    tgAU: np.ndarray      # (m, m, 2) dq/dy . u_j and dq'/dy . u_j
    tgS: np.ndarray       # (m, m + 2) the small system of the update and its right-hand side
    tgI: np.ndarray       # (m, n + 1) count and indices of the states dq/dy, dq'/dy reach

# --- BEGIN KERNELS ---


@njit(cache=True)
def small_inv(A, out, m):
    """Inverse of the leading m x m block of A into out (Gauss-Jordan, partial pivoting)."""
    B = np.zeros((m, 2 * m))
    for i in range(m):
        for j in range(m):
            B[i, j] = A[i, j]
        B[i, m + i] = 1.0
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(B[i, k]) > abs(B[p, k]):
                p = i
        if B[p, k] == 0.0:
            return False
        if p != k:
            for c in range(2 * m):
                tmp = B[k, c]
                B[k, c] = B[p, c]
                B[p, c] = tmp
        inv = 1.0 / B[k, k]
        for c in range(2 * m):
            B[k, c] *= inv
        for i in range(m):
            if i != k and B[i, k] != 0.0:
                l = B[i, k]
                for c in range(2 * m):
                    B[i, c] -= l * B[k, c]
    for i in range(m):
        for j in range(m):
            out[i, j] = B[i, m + j]
    return True


@njit(cache=True)
def _py(j):
    """State index of P-space column j (7 pose states per body)."""
    return 13 * (j // 7) + j % 7


@njit(cache=True)
def _vy(j):
    """State index of V-space column j (6 velocity states per body)."""
    return 13 * (j // 6) + 7 + j % 6


@njit(cache=True)
def block_lu_factor(S, piv, order, latp, lati):
    """In-place LU of S (6x6 blocks, one per body) in the block elimination order ``order``, touching
    only the blocks of the filled pattern: ``lati[latp[k]:latp[k+1]]`` are the blocks eliminated
    after block k that k couples to (fill included). Pivoting stays inside the diagonal block so
    the pattern holds; the diagonal blocks of I - beta J carry the mass-normalised stiffness."""
    n = S.shape[0]
    for p in range(order.shape[0]):
        k = order[p]
        b0 = 6 * k
        for c in range(6):
            col = b0 + c
            pr = col
            m = abs(S[col, col])
            for i in range(col + 1, b0 + 6):
                if abs(S[i, col]) > m:
                    m = abs(S[i, col])
                    pr = i
            piv[col] = pr
            if m == 0.0:
                return False
            if pr != col:
                for j in range(n):
                    tmp = S[col, j]
                    S[col, j] = S[pr, j]
                    S[pr, j] = tmp
            inv = 1.0 / S[col, col]
            rowk = S[col]
            for i in range(col + 1, b0 + 6):
                _eliminate(S[i], rowk, col, inv, b0, latp, lati, k)
            for q in range(latp[k], latp[k + 1]):
                o = 6 * lati[q]
                for i in range(o, o + 6):
                    _eliminate(S[i], rowk, col, inv, b0, latp, lati, k)
    return True


@njit(cache=True, inline="always")
def _eliminate(rowi, rowk, col, inv, b0, latp, lati, k):
    lv = rowi[col] * inv
    rowi[col] = lv
    if lv != 0.0:
        for j in range(col + 1, b0 + 6):
            rowi[j] -= lv * rowk[j]
        for q in range(latp[k], latp[k + 1]):
            o = 6 * lati[q]
            for j in range(o, o + 6):
                rowi[j] -= lv * rowk[j]


@njit(cache=True)
def block_lu_pack(S, order, latp, lati, D, Lb, Ub):
    """Copy the factors of ``block_lu_factor`` into contiguous 6x6 blocks: D[k] the diagonal block's
    L and U, Lb[q] / Ub[q] the blocks of L below and of U right of block k for its q-th later block
    (``lati[q]``). The solve then reads each block row by row instead of S's columns 1 kB apart."""
    for p in range(order.shape[0]):
        k = order[p]
        b0 = 6 * k
        for i in range(6):
            for j in range(6):
                D[k, i, j] = S[b0 + i, b0 + j]
        for q in range(latp[k], latp[k + 1]):
            o = 6 * lati[q]
            for i in range(6):
                for j in range(6):
                    Lb[q, j, i] = S[o + i, b0 + j]      # transposed: column j of L as a row
                    Ub[q, j, i] = S[b0 + i, o + j]      # and column j of U


@njit(cache=True)
def block_lu_solve(D, Lb, Ub, piv, order, latp, lati, b):
    """Solve with the packed factors (``block_lu_pack``). The factorisation swaps whole rows (the
    multipliers of earlier blocks too, as LAPACK's getrf), so every swap is applied to b before the
    forward substitution, in elimination order (getrs). Applying each swap only when its column
    came up, as before, used earlier blocks' multipliers on unswapped rows: wrong by orders of
    magnitude whenever a diagonal block pivoted (large steps; the car at beta = 10 ms). Every entry
    of b sees the forward subtractions in the order of the unpacked column-by-column solve."""
    nblk = order.shape[0]
    for p in range(nblk):
        b0 = 6 * order[p]
        for col in range(b0, b0 + 6):
            pr = piv[col]
            if pr != col:
                tmp = b[col]
                b[col] = b[pr]
                b[pr] = tmp
    for p in range(nblk):
        k = order[p]
        b0 = 6 * k
        for c in range(6):
            v = b[b0 + c]
            for i in range(c + 1, 6):
                b[b0 + i] -= D[k, i, c] * v
        # each later block's entry sees block k's columns in the order c = 0..5, as in the
        # column-by-column sweep (its own block's values are final by then): six independent
        # accumulators, which the compiler vectorises
        for q in range(latp[k], latp[k + 1]):
            o = 6 * lati[q]
            for i in range(6):
                acc = b[o + i]
                for c in range(6):
                    acc -= Lb[q, c, i] * b[b0 + c]
                b[o + i] = acc
    # backward: the later blocks' terms first, six rows side by side (column j of each U block
    # is contiguous), then the diagonal block's triangle
    for p in range(nblk - 1, -1, -1):
        k = order[p]
        b0 = 6 * k
        w0, w1, w2, w3, w4, w5 = b[b0], b[b0 + 1], b[b0 + 2], b[b0 + 3], b[b0 + 4], b[b0 + 5]
        for q in range(latp[k], latp[k + 1]):
            o = 6 * lati[q]
            for j in range(6):
                xj = b[o + j]
                w0 -= Ub[q, j, 0] * xj
                w1 -= Ub[q, j, 1] * xj
                w2 -= Ub[q, j, 2] * xj
                w3 -= Ub[q, j, 3] * xj
                w4 -= Ub[q, j, 4] * xj
                w5 -= Ub[q, j, 5] * xj
        b[b0], b[b0 + 1], b[b0 + 2], b[b0 + 3], b[b0 + 4], b[b0 + 5] = w0, w1, w2, w3, w4, w5
        for c in range(5, -1, -1):
            acc = b[b0 + c]
            for j in range(c + 1, 6):
                acc -= D[k, c, j] * b[b0 + j]
            b[b0 + c] = acc / D[k, c, c]


@njit(cache=True)
def pose_structured(Ppi, T, nb):
    """True when the pose blocks have the structure of the pose rates (r' = v, q' = q w / 2): Ppi
    identity on the position rows, zero between position and quaternion, and T's position row i
    only in v_i, its quaternion rows only in w. Then ``schur_solve`` skips the exact zeros: the
    same sums, a third of the products (checked at every factorisation, so any model is safe)."""
    for b in range(nb):
        for i in range(7):
            for l in range(7):
                if (i < 3 or l < 3) and Ppi[b, i, l] != (1.0 if i == l else 0.0):
                    return False
            for k in range(6):
                if (k != i if i < 3 else k < 3) and T[b, i, k] != 0.0:
                    return False
    return True


@njit(cache=True)
def schur_factor(J, beta, nb, NW):
    """Factorise G = I - beta J (diag(vflag) - beta J with zero-mass links) through its structure:
    the pose rows of a body depend on that body only, a block of internal states (one element's, or
    those of elements reading each other's) on itself and the bodies of its slots (lp/lv: 7 pose and
    6 velocity columns per slot, -1 for none), and only the velocity rows of those bodies depend on
    the block. Poses and internal states are
    eliminated block by block, leaving a system in the 6 velocities per body whose blocks are
    non-zero only for coupled bodies (adjp/adji), factorised block-sparse."""
    zblk, lp, lv, Ppi, T, GVP, S, spiv, Zi, GZP, GZV, We = (NW.zblk, NW.lp, NW.lv, NW.Ppi, NW.T, NW.GVP, NW.S,
                                                           NW.spiv, NW.Zi, NW.GZP, NW.GZV, NW.We)
    adjp, adji, order, latp, lati = NW.adjp, NW.adji, NW.order, NW.latp, NW.lati
    Gb = np.empty((7, 7))
    for b in range(nb):
        o = 13 * b
        for i in range(7):
            for j in range(7):
                Gb[i, j] = -beta * J[o + i, o + j]
            Gb[i, i] += 1.0
        if not small_inv(Gb, Ppi[b], 7):
            return False
        for i in range(7):
            for k in range(6):
                acc = 0.0
                for l in range(7):
                    acc += Ppi[b, i, l] * (-beta * J[o + l, o + 7 + k])
                T[b, i, k] = acc
    NW.pose_sparse[0] = 1 if pose_structured(Ppi, T, nb) else 0
    S[:, :] = 0.0   # fill-in positions must start at zero
    for bi in range(nb):
        for k in range(6):
            i = 6 * bi + k
            yi = 13 * bi + 7 + k
            for q in range(adjp[bi], adjp[bi + 1]):
                bj = adji[q]
                oj = 13 * bj
                for l in range(7):
                    GVP[q, k, l] = -beta * J[yi, oj + l]
                for c in range(6):
                    acc = -beta * J[yi, oj + 7 + c]
                    for l in range(7):
                        acc -= GVP[q, k, l] * T[bj, l, c]
                    S[i, 6 * bj + c] = acc
            S[i, i] += NW.vflag[i]   # 0 on a zero-mass link's balance rows
    mmax = Zi.shape[1]
    npz = lp.shape[1]            # 7 per body slot
    nvz = lv.shape[1]            # 6 per body slot
    Gz = np.empty((mmax, mmax))
    GVZ = np.empty((nvz, mmax))
    Yz = NW.Yz
    for e in range(zblk.shape[0]):
        z0 = zblk[e, 0]
        m = zblk[e, 1]
        for i in range(m):
            for j in range(m):
                Gz[i, j] = -beta * J[z0 + i, z0 + j]
            Gz[i, i] += 1.0
            for c in range(npz):
                GZP[e, i, c] = -beta * J[z0 + i, _py(lp[e, c])] if lp[e, c] >= 0 else 0.0
            for c in range(nvz):
                GZV[e, i, c] = -beta * J[z0 + i, _vy(lv[e, c])] if lv[e, c] >= 0 else 0.0
        if not small_inv(Gz, Zi[e], m):
            return False
        for r in range(nvz):
            for c in range(m):
                GVZ[r, c] = -beta * J[_vy(lv[e, r]), z0 + c] if lv[e, r] >= 0 else 0.0
        for r in range(nvz):
            for c in range(m):
                acc = 0.0
                for l in range(m):
                    acc += GVZ[r, l] * Zi[e, l, c]
                We[e, r, c] = acc
        # Y = G_ZV - G_ZP T (local: columns of the block's bodies); kept for the solve
        Y = Yz[e]
        for i in range(m):
            for c in range(nvz):
                side = c // 6
                k = c % 6
                acc = GZV[e, i, c]
                if lv[e, c] >= 0:
                    b = lv[e, c] // 6
                    for l in range(7):
                        acc -= GZP[e, i, 7 * side + l] * T[b, l, k]
                Y[i, c] = acc
        for r in range(nvz):
            if lv[e, r] < 0:
                continue
            for c in range(nvz):
                if lv[e, c] < 0:
                    continue
                acc = 0.0
                for l in range(m):
                    acc += We[e, r, l] * Y[l, c]
                S[lv[e, r], lv[e, c]] -= acc
    ms = NW.ms
    for bi in range(nb):         # the coupled blocks only: fill positions are still zero
        for k in range(6):
            i = 6 * bi + k
            row = S[i]
            for q in range(adjp[bi], adjp[bi + 1]):
                o = 6 * adji[q]
                for j in range(o, o + 6):
                    row[j] *= ms[i]
    if not block_lu_factor(S, spiv, order, latp, lati):
        return False
    block_lu_pack(S, order, latp, lati, NW.LUd, NW.LUl, NW.LUu)
    return True


@njit(cache=True)
def schur_solve(r, nb, NW):
    """Solve G d = r in place with the factors of ``schur_factor``."""
    zblk, lp, lv, Ppi, T, GVP, spiv, Zi, GZP, We = (NW.zblk, NW.lp, NW.lv, NW.Ppi, NW.T, NW.GVP, NW.spiv,
                                                   NW.Zi, NW.GZP, NW.We)
    adjp, adji, order, latp, lati = NW.adjp, NW.adji, NW.order, NW.latp, NW.lati
    nV = 6 * nb
    a = NW.wa
    sparse = NW.pose_sparse[0] == 1
    for b in range(nb):
        o = 13 * b
        if sparse:               # pose_structured: the same sums without their exact zeros
            for i in range(3):
                a[7 * b + i] = Ppi[b, i, i] * r[o + i]
            for i in range(3, 7):
                acc = 0.0
                for l in range(3, 7):
                    acc += Ppi[b, i, l] * r[o + l]
                a[7 * b + i] = acc
            continue
        for i in range(7):
            acc = 0.0
            for l in range(7):
                acc += Ppi[b, i, l] * r[o + l]
            a[7 * b + i] = acc
    rt = NW.wrt
    for bi in range(nb):
        # the body's six velocity rows at once: six independent sums (one would wait on each
        # product in turn), each taking its terms in the order (coupled body, pose column) as before
        o13 = 13 * bi + 7
        c0, c1, c2, c3, c4, c5 = r[o13], r[o13 + 1], r[o13 + 2], r[o13 + 3], r[o13 + 4], r[o13 + 5]
        for q in range(adjp[bi], adjp[bi + 1]):
            o = 7 * adji[q]
            for l in range(7):
                al = a[o + l]
                c0 -= GVP[q, 0, l] * al
                c1 -= GVP[q, 1, l] * al
                c2 -= GVP[q, 2, l] * al
                c3 -= GVP[q, 3, l] * al
                c4 -= GVP[q, 4, l] * al
                c5 -= GVP[q, 5, l] * al
        o6 = 6 * bi
        rt[o6], rt[o6 + 1], rt[o6 + 2], rt[o6 + 3], rt[o6 + 4], rt[o6 + 5] = c0, c1, c2, c3, c4, c5
    nside = lp.shape[1] // 7
    bz = NW.wbz
    Yz, BZ = NW.Yz, NW.BZ
    # two body slots (every block of two-body elements) with a literal count, unrolled as before
    for e in range(zblk.shape[0]):
        if nside == 2:
            _forward_block(e, r, a, rt, bz, zblk, lp, lv, GZP, We, BZ, 2)
        else:
            _forward_block(e, r, a, rt, bz, zblk, lp, lv, GZP, We, BZ, nside)
    ms = NW.ms
    for i in range(nV):
        rt[i] *= ms[i]
    block_lu_solve(NW.LUd, NW.LUl, NW.LUu, spiv, order, latp, lati, rt)
    for b in range(nb):
        o = 13 * b
        if sparse:
            for i in range(3):
                acc = a[7 * b + i] - T[b, i, i] * rt[6 * b + i]
                a[7 * b + i] = acc
                r[o + i] = acc
            for i in range(3, 7):
                acc = a[7 * b + i]
                for k in range(3, 6):
                    acc -= T[b, i, k] * rt[6 * b + k]
                a[7 * b + i] = acc
                r[o + i] = acc
        else:
            for i in range(7):
                acc = a[7 * b + i]
                for k in range(6):
                    acc -= T[b, i, k] * rt[6 * b + k]
                a[7 * b + i] = acc
                r[o + i] = acc
        for k in range(6):
            r[o + 7 + k] = rt[6 * b + k]
    for e in range(zblk.shape[0]):
        if nside == 2:
            _back_block(e, r, rt, bz, zblk, lv, Yz, Zi, BZ, 2)
        else:
            _back_block(e, r, rt, bz, zblk, lv, Yz, Zi, BZ, nside)


@njit(cache=True, inline="always")
def _forward_block(e, r, a, rt, bz, zblk, lp, lv, GZP, We, BZ, nside):
    """Forward pass of state block e: b_z = r_z - G_ZP a, and rt -= W b_z on its bodies' rows."""
    z0 = zblk[e, 0]
    m = zblk[e, 1]
    for i in range(m):
        acc = r[z0 + i]
        for side in range(nside):      # the pose columns of a body are consecutive (lp)
            p0 = lp[e, 7 * side]
            if p0 >= 0:
                for c in range(7 * side, 7 * side + 7):
                    acc -= GZP[e, i, c] * a[p0 + c - 7 * side]
        bz[i] = acc
        BZ[e, i] = acc
    for q in range(6 * nside):
        if lv[e, q] >= 0:
            acc = 0.0
            for l in range(m):
                acc += We[e, q, l] * bz[l]
            rt[lv[e, q]] -= acc


@njit(cache=True, inline="always")
def _back_block(e, r, rt, bz, zblk, lv, Yz, Zi, BZ, nside):
    """Back substitution of state block e from the velocities rt."""
    z0 = zblk[e, 0]
    m = zblk[e, 1]
    # r_z - G_ZP a' - G_ZV v with the poses a' = a - T v: the forward pass's r_z - G_ZP a less
    # Y v (Y = G_ZV - G_ZP T from the factorisation; 6 products a body instead of 13)
    for i in range(m):
        acc = BZ[e, i]
        for side in range(nside):      # the velocity columns of a body are consecutive (lv)
            v0 = lv[e, 6 * side]
            if v0 >= 0:
                for c in range(6 * side, 6 * side + 6):
                    acc -= Yz[e, i, c] * rt[v0 + c - 6 * side]
        bz[i] = acc
    for i in range(m):
        acc = 0.0
        for l in range(m):
            acc += Zi[e, i, l] * bz[l]
        r[z0 + i] = acc


@njit(cache=True)
def record_quaternions(y, nb, qJ):
    """Body orientations where the Jacobian was evaluated (for ``transport``)."""
    for b in range(nb):
        for k in range(4):
            qJ[b, k] = y[13 * b + 3 + k]


@njit(cache=True)
def transport_rotations(y, nb, qJ, S):
    """Each body's turn s since the Jacobian (q = qJ s), normalised, into S[b, :4], and S[b, 4] = 1
    where it has turned at all: computed once a Newton iteration for both ``transport`` calls."""
    for b in range(nb):
        o = 13 * b
        a0, a1, a2, a3 = qJ[b, 0], -qJ[b, 1], -qJ[b, 2], -qJ[b, 3]
        c0, c1, c2, c3 = y[o + 3], y[o + 4], y[o + 5], y[o + 6]
        s0 = a0 * c0 - a1 * c1 - a2 * c2 - a3 * c3
        s1 = a0 * c1 + a1 * c0 + a2 * c3 - a3 * c2
        s2 = a0 * c2 - a1 * c3 + a2 * c0 + a3 * c1
        s3 = a0 * c3 + a1 * c2 - a2 * c1 + a3 * c0
        nrm = math.sqrt(s0 * s0 + s1 * s1 + s2 * s2 + s3 * s3)
        s0, s1, s2, s3 = s0 / nrm, s1 / nrm, s2 / nrm, s3 / nrm
        S[b, 0], S[b, 1], S[b, 2], S[b, 3] = s0, s1, s2, s3
        S[b, 4] = 0.0 if s1 * s1 + s2 * s2 + s3 * s3 < 1e-14 else 1.0


@njit(cache=True)
def transport(r, nb, S, back):
    """Carry a Newton residual (back=False) into the coordinates of the bodies' orientations at the
    Jacobian, or a Newton step (back=True) from them to the present ones (the turns S from
    ``transport_rotations``).

    A body that has turned by s since the Jacobian (q = qJ s) has its quaternion and body-axis
    angular velocity rows and columns of G turned with it: G(y) = P G(yJ) P^-1, P taking dq to
    dq s and w to Rot(s)^T w. Exact for a wheel spinning about its axis (forces depend on the axis
    only), where the stale G would otherwise slow Newton from 2 to 4-5 iterations within a few
    degrees of spin; near identity for bodies that barely turn."""
    for b in range(nb):
        if S[b, 4] == 0.0:
            continue
        o = 13 * b
        s0, s1, s2, s3 = S[b, 0], S[b, 1], S[b, 2], S[b, 3]
        if not back:                      # residual: r_q s^-1, r_w -> Rot(s) r_w
            s1, s2, s3 = -s1, -s2, -s3
        # quaternion part times s (right multiplication)
        p0, p1, p2, p3 = r[o + 3], r[o + 4], r[o + 5], r[o + 6]
        r[o + 3] = p0 * s0 - p1 * s1 - p2 * s2 - p3 * s3
        r[o + 4] = p0 * s1 + p1 * s0 + p2 * s3 - p3 * s2
        r[o + 5] = p0 * s2 - p1 * s3 + p2 * s0 + p3 * s1
        r[o + 6] = p0 * s3 + p1 * s2 - p2 * s1 + p3 * s0
        # angular velocity part: Rot(conj(s)) w, i.e. Rot(s)^T w for the step, Rot(s) w for the residual
        v0, v1, v2 = -s1, -s2, -s3
        w0, w1, w2 = r[o + 10], r[o + 11], r[o + 12]
        t0 = 2.0 * (v1 * w2 - v2 * w1)
        t1 = 2.0 * (v2 * w0 - v0 * w2)
        t2 = 2.0 * (v0 * w1 - v1 * w0)
        r[o + 10] = w0 + s0 * t0 + v1 * t2 - v2 * t1
        r[o + 11] = w1 + s0 * t1 + v2 * t0 - v0 * t2
        r[o + 12] = w2 + s0 * t2 + v0 * t1 - v1 * t0
