"""Compiled solver kernels: coloured finite-difference Jacobian, dense LU, the fixed-step BDF2 loop
with simplified Newton, and the sensor evaluation.

This file is a template: ``judder.mbs.codegen`` appends everything below the marker to the generated
model module, where ``rhs`` is the model's compiled right-hand side. Keeping the loop in the same
compiled unit as ``rhs`` lets Numba inline and cache it as a whole.

Status codes of ``integrate``: 0 ok, 1 Newton failed after all step reductions, 2 non-finite state.
"""

import math

import numpy as np
from numba import njit

rhs = None  # bound to the generated right-hand side in the generated module

# --- BEGIN KERNELS ---


@njit(cache=True)
def f_eval(t, y, M, W, du, ydot):
    """ydot = f(t, y, u(t) + du): inputs from their signals plus an offset (for linearisation)."""
    u = W[4]
    eval_inputs(t, M[7], M[8], M[9], u)
    for k in range(du.shape[0]):
        u[k] += du[k]
    rhs(t, y, u, ydot, M, W)


@njit(cache=True)
def fd_jacobian(t, y, M, W, du, f0, typ, cptr, cidx, rptr, ridx, J):
    """Dense Jacobian by forward differences, one right-hand side per colour of columns.

    Columns in one colour share no row of the sparsity pattern (rptr/ridx: rows of each column), so
    they can be perturbed together."""
    n = y.shape[0]
    yp = y.copy()
    f1 = np.empty(n)
    hs = np.empty(n)
    J[:, :] = 0.0
    for c in range(cptr.shape[0] - 1):
        for q in range(cptr[c], cptr[c + 1]):
            j = cidx[q]
            h = 1.5e-8 * max(abs(y[j]), typ[j])
            hs[j] = h
            yp[j] = y[j] + h
        f_eval(t, yp, M, W, du, f1)
        for q in range(cptr[c], cptr[c + 1]):
            j = cidx[q]
            yp[j] = y[j]
            inv = 1.0 / hs[j]
            for r in range(rptr[j], rptr[j + 1]):
                i = ridx[r]
                J[i, j] = (f1[i] - f0[i]) * inv


@njit(cache=True)
def lu_factor(A, piv):
    """In-place LU with partial pivoting (row-major, rank-1 updates on contiguous rows)."""
    n = A.shape[0]
    for k in range(n):
        p = k
        m = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > m:
                m = abs(A[i, k])
                p = i
        piv[k] = p
        if m == 0.0:
            return False
        if p != k:
            for c in range(n):
                tmp = A[k, c]
                A[k, c] = A[p, c]
                A[p, c] = tmp
        inv = 1.0 / A[k, k]
        rowk = A[k]
        for i in range(k + 1, n):
            l = A[i, k] * inv
            if l != 0.0:
                A[i, k] = l
                rowi = A[i]
                for c in range(k + 1, n):
                    rowi[c] -= l * rowk[c]
            else:
                A[i, k] = 0.0
    return True


@njit(cache=True)
def lu_solve(A, piv, b):
    n = A.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        row = A[i]
        for c in range(i):
            s -= row[c] * b[c]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        row = A[i]
        for c in range(i + 1, n):
            s -= row[c] * b[c]
        b[i] = s / row[i]


@njit(cache=True)
def normalise_quaternions(y, nb):
    for b in range(nb):
        o = 13 * b + 3
        s = math.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
        for k in range(4):
            y[o + k] /= s


@njit(cache=True)
def sensors_eval(t, y, M, W, du, ydot, chi, chf, out):
    """Sensor channels at (t, y). Accelerations come from the equations of motion (ydot)."""
    f_eval(t, y, M, W, du, ydot)
    kin = W[0]
    eout = W[2]
    q = np.empty(3)
    a = np.empty(3)
    b2 = np.empty(3)
    for c in range(chi.shape[0]):
        kind = chi[c, 0]
        b = chi[c, 1]
        frame = chi[c, 3]
        s = chf[c, 0:3]
        d = chf[c, 6:9]
        if kind == 7:  # element output
            out[c] = eout[chi[c, 4]]
            continue
        if kind == 9:  # body roll, pitch, yaw (ISO 8855)
            R = kin[b, 3:12]
            k = chi[c, 4]
            if k == 0:
                out[c] = math.atan2(R[7], R[8])
            elif k == 1:
                out[c] = -math.asin(min(1.0, max(-1.0, R[6])))
            else:
                out[c] = math.atan2(R[3], R[0])
            continue
        R = kin[b, 3:12]
        for k in range(3):
            a[k] = R[3 * k] * s[0] + R[3 * k + 1] * s[1] + R[3 * k + 2] * s[2]
        w = kin[b, 15:18]
        if kind == 0:  # position
            for k in range(3):
                q[k] = kin[b, k] + a[k]
        elif kind == 1:  # velocity
            q[0] = kin[b, 12] + w[1] * a[2] - w[2] * a[1]
            q[1] = kin[b, 13] + w[2] * a[0] - w[0] * a[2]
            q[2] = kin[b, 14] + w[0] * a[1] - w[1] * a[0]
        elif kind == 2 or kind == 4:  # acceleration / angular acceleration
            o = 13 * b
            al = np.empty(3)
            for k in range(3):
                al[k] = R[3 * k] * ydot[o + 10] + R[3 * k + 1] * ydot[o + 11] + R[3 * k + 2] * ydot[o + 12]
            if kind == 4:
                for k in range(3):
                    q[k] = al[k]
            else:
                wa0 = w[1] * a[2] - w[2] * a[1]
                wa1 = w[2] * a[0] - w[0] * a[2]
                wa2 = w[0] * a[1] - w[1] * a[0]
                q[0] = ydot[o + 7] + al[1] * a[2] - al[2] * a[1] + w[1] * wa2 - w[2] * wa1
                q[1] = ydot[o + 8] + al[2] * a[0] - al[0] * a[2] + w[2] * wa0 - w[0] * wa2
                q[2] = ydot[o + 9] + al[0] * a[1] - al[1] * a[0] + w[0] * wa1 - w[1] * wa0
        elif kind == 3:  # angular velocity
            for k in range(3):
                q[k] = w[k]
        else:  # 5 relative position / 6 relative velocity of a point on body chi[c,2] w.r.t. this one
            bj = chi[c, 2]
            sj = chf[c, 3:6]
            Rj = kin[bj, 3:12]
            for k in range(3):
                b2[k] = Rj[3 * k] * sj[0] + Rj[3 * k + 1] * sj[1] + Rj[3 * k + 2] * sj[2]
            if kind == 5:
                for k in range(3):
                    q[k] = kin[bj, k] + b2[k] - kin[b, k] - a[k]
            else:
                wj = kin[bj, 15:18]
                q[0] = kin[bj, 12] + wj[1] * b2[2] - wj[2] * b2[1] - (kin[b, 12] + w[1] * a[2] - w[2] * a[1])
                q[1] = kin[bj, 13] + wj[2] * b2[0] - wj[0] * b2[2] - (kin[b, 13] + w[2] * a[0] - w[0] * a[2])
                q[2] = kin[bj, 14] + wj[0] * b2[1] - wj[1] * b2[0] - (kin[b, 14] + w[0] * a[1] - w[1] * a[0])
        if frame == 1:  # components in the body axes
            v0 = R[0] * q[0] + R[3] * q[1] + R[6] * q[2]
            v1 = R[1] * q[0] + R[4] * q[1] + R[7] * q[2]
            v2 = R[2] * q[0] + R[5] * q[1] + R[8] * q[2]
            out[c] = d[0] * v0 + d[1] * v1 + d[2] * v2
        else:
            out[c] = d[0] * q[0] + d[1] * q[1] + d[2] * q[2]


@njit(cache=True)
def integrate(t0, yn, ynm1, hist, J, G, piv, t_out, h, order, M, W, typ, sc, cptr, cidx, rptr, ridx, chi,
              chf, iopt, fopt, out, yout, stats):
    """Fixed-step BDF2 (variable-coefficient after step reductions; BDF1 for the first step or with
    ``order`` = 1) from (t0, y0), sampling the sensors at each ``t_out``.

    Newton: simplified, matrix G = I - beta J factorised once and reused; the Jacobian is refreshed
    when Newton contracts slowly or fails, then the step is halved (at most iopt[1] times).
    ``sc``: absolute scale of each state for the Newton test (|delta_i| <= sc_i + rtol |y_i|).
    ``iopt``: max Newton iterations, max halvings, Jacobian max age (steps).
    ``fopt``: rtol.
    ``stats``: steps, rhs calls, Jacobians, factorisations, Newton failures, step reductions,
    [6] status, [7] index of the worst state at failure. Returns the time reached.
    """
    n = yn.shape[0]
    nb = M[0]
    maxit = iopt[0]
    maxhalf = iopt[1]
    jac_age_max = iopt[2]
    rtol = fopt[0]
    du = np.zeros(0)
    hnm1 = hist[0]
    y = np.empty(n)
    f = np.empty(n)
    r = np.empty(n)
    a = np.empty(n)
    ydot = np.empty(n)
    t = t0
    jac_age = 0
    if hist[1] == 0.0:
        f_eval(t, yn, M, W, du, f)
        fd_jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, J)
        stats[1] += cptr.shape[0]
        stats[2] += 1
        hist[1] = 1.0
        hist[2] = -1.0
    beta_f = hist[2]
    hcur = hist[3] if hist[3] > 0.0 else h
    eta = 1.0
    k_out = 0
    if t_out.shape[0] > 0 and t_out[0] <= t0 + 1e-12:
        sensors_eval(t0, yn, M, W, du, ydot, chi, chf, out[0])
        yout[0, :] = yn
        k_out = 1
    for k in range(k_out, t_out.shape[0]):
        tt = t_out[k]
        while t < tt - 1e-9 * h:
            hs = min(hcur, tt - t)
            if tt - t - hs < 1e-6 * h:
                hs = tt - t
            ok = False
            fresh = jac_age == 0
            while not ok:
                # coefficients: y - a - beta f(y) = 0
                if order == 2 and hnm1 > 0.0 and 0.2 <= hs / hnm1 <= 5.0:
                    w = hs / hnm1
                    c1 = (1.0 + w) ** 2 / (1.0 + 2.0 * w)
                    c2 = w * w / (1.0 + 2.0 * w)
                    beta = hs * (1.0 + w) / (1.0 + 2.0 * w)
                    for i in range(n):
                        a[i] = c1 * yn[i] - c2 * ynm1[i]
                        y[i] = yn[i] + w * (yn[i] - ynm1[i])
                else:
                    beta = hs
                    for i in range(n):
                        a[i] = yn[i]
                        y[i] = yn[i]
                if abs(beta - beta_f) > 1e-9 * beta:  # rounding of the last sub-step must not refactor
                    for i in range(n):
                        for j in range(n):
                            G[i, j] = -beta * J[i, j]
                        G[i, i] += 1.0
                    if not lu_factor(G, piv):
                        stats[6] = 1
                        hist[2] = -1.0
                        return t
                    beta_f = beta
                    stats[3] += 1
                err_prev = 0.0
                conv = False
                finite = True
                for it in range(maxit):
                    f_eval(t + hs, y, M, W, du, f)
                    stats[1] += 1
                    for i in range(n):
                        r[i] = -(y[i] - a[i] - beta * f[i])
                    lu_solve(G, piv, r)
                    err = 0.0
                    for i in range(n):
                        y[i] += r[i]
                        e = abs(r[i]) / (sc[i] + rtol * abs(y[i]))
                        if not (e <= 1e300):
                            finite = False
                        if e > err:
                            err = e
                    if not finite:
                        break
                    # Hairer-Wanner stopping test from the second iterate on: the remaining error is
                    # about eta * err, eta from the contraction rate
                    if it > 0:
                        theta = err / err_prev
                        if theta > 0.9:
                            break
                        eta = theta / (1.0 - theta)
                    if (it > 0 and eta * err <= 1.0) or err <= 1.0:
                        conv = True
                        break
                    err_prev = err
                if conv:
                    ok = True
                    if it >= 3:
                        jac_age = jac_age_max  # slow: refresh before the next step
                    break
                stats[4] += 1
                if not fresh:
                    f_eval(t, yn, M, W, du, f)
                    fd_jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, J)
                    stats[1] += cptr.shape[0]
                    stats[2] += 1
                    jac_age = 0
                    fresh = True
                    beta_f = -1.0
                    continue
                hs *= 0.5
                hcur = hs
                stats[5] += 1
                if hs < h * 0.5 ** maxhalf:
                    # worst state: largest scaled residual of the last iterate
                    worst = 0
                    wv = -1.0
                    for i in range(n):
                        e = abs(r[i]) / (sc[i] + rtol * abs(y[i]))
                        if not (e <= 1e300):
                            e = 1e300
                        if e > wv:
                            wv = e
                            worst = i
                    stats[6] = 1 if finite else 2
                    stats[7] = worst
                    for i in range(n):  # the last good state, for the culprit search
                        yout[yout.shape[0] - 1, i] = yn[i]
                    return t
            normalise_quaternions(y, nb)
            for i in range(n):
                ynm1[i] = yn[i]
                yn[i] = y[i]
            hnm1 = hs
            t = t + hs
            stats[0] += 1
            jac_age += 1
            if hcur < h:
                hcur = min(h, 2.0 * hcur)
            if jac_age >= jac_age_max:
                f_eval(t, yn, M, W, du, f)
                fd_jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, J)
                stats[1] += cptr.shape[0]
                stats[2] += 1
                jac_age = 0
                beta_f = -1.0
        t = tt
        sensors_eval(t, yn, M, W, du, ydot, chi, chf, out[k])
        if yout.shape[0] == t_out.shape[0]:
            yout[k, :] = yn
        else:
            yout[0, :] = yn
    stats[6] = 0
    hist[0] = hnm1
    hist[2] = beta_f
    hist[3] = hcur
    return t


@njit(cache=True)
def repeat_rhs(t, y, M, W, ydot, ncalls):
    """Call the right-hand side ``ncalls`` times (for benchmarks without Python call overhead)."""
    du = np.zeros(0)
    s = 0.0
    for k in range(ncalls):
        f_eval(t, y, M, W, du, ydot)
        s += ydot[0]
    return s
