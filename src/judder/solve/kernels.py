"""Compiled solver kernels: finite-difference Jacobians (coloured, grouped, partial), the fixed-step
BDF2 loop with simplified Newton, and the sensor evaluation (the Newton linear algebra is in
``judder.solve.newton``).

This file is a template: ``judder.mbs.codegen`` appends everything below the marker to the generated
model module, where ``rhs`` is the model's compiled right-hand side. Keeping the loop in the same
compiled unit as ``rhs`` lets Numba inline and cache it as a whole.

Status codes of ``integrate``: 0 ok, 1 Newton failed after all step reductions, 2 non-finite state.
"""

import math

import numpy as np

from judder.jit import njit
from judder.mbs.arrays import ModelArrays  # noqa: E402  (imported again by the generated module)
from judder.mbs.bodies import (  # noqa: E402
    MASSLESS,
    body_dynamics_one,
    body_kinematics,
    body_kinematics_one,
    massless_dynamics_one,
)
from judder.mbs.signals import eval_inputs  # noqa: E402  (imported again by the generated module)
from judder.solve.newton import (  # noqa: E402  (inlined)
    record_quaternions,
    schur_factor,
    schur_solve,
    transport,
    transport_rotations,
)
from judder.solve.tangents import (  # noqa: E402  (inlined)
    laws_quiet,
    tangent_correct,
    tangent_factored,
    tangent_pending,
    tangent_renewed,
)

rhs = None  # bound to the generated right-hand side in the generated module
rhs_elements = None  # and to its element part (forces on the kinematics already in W)
rhs_outputs = None  # and to the kinematics and the sensed families' outputs alone
borrowed = scratch = None  # judder.mbs.borrow's, imported by the generated module (they need Numba)

# --- BEGIN KERNELS ---

# entries of the integrator's statistics array (``integrate``'s ``stats``; names in STATS_NAMES)
ST_STEPS, ST_RHS, ST_JACOBIANS, ST_FACTORISATIONS, ST_NEWTON_FAILURES, ST_STEP_REDUCTIONS = 0, 1, 2, 3, 4, 5
ST_STATUS, ST_WORST, ST_NEWTON_ITERATIONS, ST_PARTIAL, ST_REJECTED = 6, 7, 8, 9, 10
N_STATS = 11
STATS_NAMES = ("steps", "rhs_calls", "jacobians", "factorisations", "newton_failures", "step_reductions",
               "status", "worst_state", "newton_iterations", "partial_jacobians", "error_rejections")


@njit(cache=True)
def f_eval(t, y, M, W, du, ydot):
    """ydot = f(t, y, u(t) + du): inputs from their signals plus an offset (for linearisation)."""
    u = W[4]
    eval_inputs(t, M.sig_kind, M.sig_par, M.sig_tab, u)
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
def _group_eval(t, y, u, Mg, W, gbidx, b0, b1, ydot):
    """Rates of the bodies gbidx[b0:b1] and of the group's element states from the group's elements
    alone, on the kinematics in W (only the rows the group's columns reach are meaningful)."""
    F = W[1]
    for q in range(b0, b1):
        b = gbidx[q]
        for k in range(6):
            F[b, k] = 0.0
    rhs_elements(t, y, u, ydot, Mg, W)
    for q in range(b0, b1):
        body_dynamics_one(y, gbidx[q], Mg[1], Mg[2], W[0], F, ydot)
        if Mg[1][gbidx[q], 10] == MASSLESS:
            massless_dynamics_one(y, gbidx[q], Mg[1], W[0], F, ydot)


@njit(cache=True)
def fd_jacobian_grouped(t, y, M, W, du, typ, JG, rptr, ridx, J, gsel):
    """Dense Jacobian by forward differences on sub-models: the columns of a body are perturbed
    with only the elements acting on that body evaluated (an element's own states with only that
    element), and only the kinematics of the perturbed body and the dynamics of the bodies those
    elements reach recomputed. Exact like the full difference quotient (no other element depends
    on those columns, and every force on those bodies from them is in the sub-model), and much
    cheaper when one body (the car's chassis) meets every element: the coloured version then needs
    about 13 colours per body. ``gsel``: only these groups' columns (empty: all, from zero)."""
    ipS, fpS, rngS, gptr, gcols, gbptr, gbidx = JG.ip, JG.fp, JG.rng, JG.gptr, JG.gcols, JG.gbptr, JG.gbidx
    n = y.shape[0]
    nb = M.nb
    kin = W[0]
    u = W[4]
    eval_inputs(t, M.sig_kind, M.sig_par, M.sig_tab, u)
    for k in range(du.shape[0]):
        u[k] += du[k]
    body_kinematics(y, nb, kin)
    own = (y.copy(), np.empty(n), np.empty(n))
    yp, f0, f1 = borrowed(own)       # not counted in the kernels; ``own`` holds them to the end
    R = scratch(9).reshape((3, 3))
    eout = W[2]
    tq, TA = JG.tq, JG.TA
    mt = tq.shape[0]
    tb = scratch(16)              # the tracked laws' q, q' at the group's base evaluation (8 laws)
    ng = gsel.shape[0]
    if ng == 0:
        ng = gptr.shape[0] - 1
    for gg in range(ng):
        g = gsel[gg] if gsel.shape[0] > 0 else gg
        if gptr[g] == gptr[g + 1]:      # its columns all solved by their elements (simulate.jacobian_columns)
            continue
        Mg = ModelArrays(M.nb, M.bodies, M.gravity, ipS, fpS, M.tab, rngS[g], M.sig_kind, M.sig_par, M.sig_tab)
        b0, b1 = gbptr[g], gbptr[g + 1]
        _group_eval(t, y, u, Mg, W, gbidx, b0, b1, f0)
        for m in range(min(mt, 8)):
            tb[2 * m] = eout[tq[m, 0]]
            tb[2 * m + 1] = eout[tq[m, 1]]
        for q in range(gptr[g], gptr[g + 1]):
            j = gcols[q]
            h = 1.5e-8 * max(abs(y[j]), typ[j])
            yp[j] = y[j] + h
            b = j // 13 if j < 13 * nb else -1
            if b >= 0:
                body_kinematics_one(yp, b, kin, R)
            _group_eval(t, yp, u, Mg, W, gbidx, b0, b1, f1)
            yp[j] = y[j]
            if b >= 0:
                body_kinematics_one(y, b, kin, R)
            inv = 1.0 / h
            for r in range(rptr[j], rptr[j + 1]):
                i = ridx[r]
                J[i, j] = (f1[i] - f0[i]) * inv
            for m in range(min(mt, 8)):   # an element outside the group leaves its outputs: 0
                TA[m, 0, j] = (eout[tq[m, 0]] - tb[2 * m]) * inv
                TA[m, 1, j] = (eout[tq[m, 1]] - tb[2 * m + 1]) * inv
    alive(own)


@njit(cache=True)
def alive(owners):
    """A use of the owners of borrowed views: Numba releases a variable after its last use, so
    this call at the end keeps them until then."""
    return None


@njit(cache=True)
def jacobian(t, y, M, W, du, f0, typ, cptr, cidx, rptr, ridx, JG, J):
    """The grouped Jacobian when the model provides groups, else the coloured one. Returns the
    number of right-hand-side evaluations it took. Only the entries of the sparsity pattern are
    written: ``J`` must hold zeros elsewhere (callers allocate it with ``np.zeros``; zeroing a
    dense J at every renewal was 10 % of a brush-tyre car's run)."""
    if JG.gptr.shape[0] > 1:
        fd_jacobian_grouped(t, y, M, W, du, typ, JG, rptr, ridx, J, np.zeros(0, dtype=np.int64))
        return JG.gptr.shape[0] - 1 + JG.gcols.shape[0]
    fd_jacobian(t, y, M, W, du, f0, typ, cptr, cidx, rptr, ridx, J)
    return cptr.shape[0] - 1


@njit(cache=True)
def partial_ok(i, y, nb, qJ, RB):
    """A partial Jacobian renewal around state i is consistent only if the bodies it touches have
    barely turned since the Jacobian (their other columns stay at the old orientation)."""
    ptr, idx = RB
    if ptr.shape[0] <= 1:
        return False
    for q in range(ptr[i], ptr[i + 1]):
        b = idx[q]
        o = 13 * b + 3
        d = abs(qJ[b, 0] * y[o] + qJ[b, 1] * y[o + 1] + qJ[b, 2] * y[o + 2] + qJ[b, 3] * y[o + 3])
        nq = math.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
        if d < 0.9997 * nq:          # about 2.8 degrees
            return False
    return True


@njit(cache=True)
def jacobian_part(t, y, M, W, du, typ, rptr, ridx, JG, J, RG, i):
    """Renew the Jacobian columns of the groups around state i (its body, that body's neighbours,
    their elements' states). Returns the right-hand-side evaluations it took."""
    ptr, idx = RG
    gsel = idx[ptr[i]:ptr[i + 1]]
    fd_jacobian_grouped(t, y, M, W, du, typ, JG, rptr, ridx, J, gsel)
    cost = 0
    for g in gsel:
        if JG.gptr[g + 1] > JG.gptr[g]:
            cost += 1 + JG.gptr[g + 1] - JG.gptr[g]
    return cost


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
    sensors_of(y, W, ydot, chi, chf, out)


@njit(cache=True)
def sensors_first(t, y, M, W, du, ydot, chi, chf, out, NW):
    """``sensors_eval`` at the integrator's start: a zero-mass link's acceleration from the
    integration formula (its velocity rows of ydot are force balances, not accelerations)."""
    f_eval(t, y, M, W, du, ydot)
    for i in NW.mrows:
        ydot[i] = NW.vdot[i]
    sensors_of(y, W, ydot, chi, chf, out)


@njit(cache=True)
def sensors_step(t, y, M, W, du, ydot, chi, chf, out, NW):
    """``sensors_eval`` after a step: every body's accelerations from the integration formula
    (NW.vdot = (y - a) / beta), the derivative the step's solution has. The equations' own rates
    at y differ from it by the Newton residual over beta: on a light body between stiff bushes
    its force error k dy over its small mass (a 1 g link's acceleration 1 % off after one
    iterate). Kinematics and element outputs are those at y; only the families whose outputs a
    sensor reads are evaluated (NW.fsel; on the judder run the tyres, brakes, springs, hands and
    mesh, not the joints and bushes)."""
    u = W[4]
    eval_inputs(t, M.sig_kind, M.sig_par, M.sig_tab, u)
    for k in range(du.shape[0]):
        u[k] += du[k]
    rhs_outputs(t, y, u, ydot, M, W, NW.fsel)
    for b in range(M.nb):
        for k in range(7, 13):
            ydot[13 * b + k] = NW.vdot[13 * b + k]
    sensors_of(y, W, ydot, chi, chf, out)


@njit(cache=True)
def sensors_of(y, W, ydot, chi, chf, out):
    """Sensor channels from the state y, a state derivative ydot and the kinematics and element
    outputs an evaluation at y left in W (transfer paths vary ydot alone)."""
    kin = W[0]
    eout = W[2]
    q = scratch(3)
    a = scratch(3)
    b2 = scratch(3)
    al = scratch(3)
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
def pose_predict(y, ypred, a, beta, nb):
    """The bodies' poses in the predictor solved from their own step equations at the predicted
    velocities: r = a_r + beta v, and q = a_q + beta q (0, w) / 2, i.e. q = a_q (1, u) / (1 + |u|^2)
    with u = beta w / 2. The polynomial through past quaternions leaves a spinning wheel's off the
    unit sphere by (w h)^2 / 4 (1e-3 at 180 km/h), a first Newton correction of 1000 scales; this
    leaves only the velocities' extrapolation error."""
    for b in range(nb):
        o = 13 * b
        for k in range(3):
            y[o + k] = a[o + k] + beta * y[o + 7 + k]
        u0 = 0.5 * beta * y[o + 10]
        u1 = 0.5 * beta * y[o + 11]
        u2 = 0.5 * beta * y[o + 12]
        a0, a1, a2, a3 = a[o + 3], a[o + 4], a[o + 5], a[o + 6]
        d = 1.0 / (1.0 + u0 * u0 + u1 * u1 + u2 * u2)
        y[o + 3] = (a0 - (a1 * u0 + a2 * u1 + a3 * u2)) * d
        y[o + 4] = (a1 + a0 * u0 + (a2 * u2 - a3 * u1)) * d
        y[o + 5] = (a2 + a0 * u1 + (a3 * u0 - a1 * u2)) * d
        y[o + 6] = (a3 + a0 * u2 + (a1 * u1 - a2 * u0)) * d
        for k in range(7):
            ypred[o + k] = y[o + k]


@njit(cache=True, inline="always")
def lagrange3(x, d1, d2):
    """Weights at x of the quadratic through the nodes 0, d1, d2 (the last three steps, times
    relative to the newest): the error estimate's extrapolation and the output's interpolation."""
    return ((x - d1) * (x - d2) / (d1 * d2), x * (x - d2) / (d1 * (d1 - d2)),
            x * (x - d1) / (d2 * (d2 - d1)))


@njit(cache=True)
def integrate(t0, yn, ynm1, yold, hist, J, NW, t_out, h, order, M, W, typ, sc, cptr, cidx, rptr, ridx, JG,
              chi, chf, iopt, fopt, out, yout, stats):
    """Fixed-step BDF2 (variable-coefficient after step reductions; BDF1 for the first step or with
    ``order`` = 1) from (t0, y0), sampling the sensors at each ``t_out``.

    Newton: simplified, matrix G = I - beta J factorised once and reused; the Jacobian is refreshed
    when Newton contracts slowly or fails, then the step is halved (at most iopt[1] times).
    ``sc``: absolute scale of each state for the Newton test (|delta_i| <= sc_i + rtol |y_i|).
    ``iopt``: max Newton iterations, max halvings, Jacobian max age (steps), predictor order (1: the
    line through y_n and y_n-1; 2, 3: the polynomial through 3 or 4 past states, ``yold`` holding
    y_n-2 and y_n-3 and hist[5:8] their steps and how many are valid).
    ``iopt[4]`` = 1: error-controlled steps (``h`` the first step): BDF2's local error estimated
    from the distance of the solution to the quadratic through the last three states (Milne's
    device for variable steps), held below ``fopt[1]`` Newton scales plus ``fopt[2]`` relative,
    steps up to ``fopt[3]``; the sensors are evaluated at every step and the samples at ``t_out``
    interpolated (quadratic through the last three steps; ``yold`` rows 2-4 hold them).
    ``fopt``: rtol; ``fopt[4]`` the iterations' drift that renews the Jacobian (0: never; the mean
    after the last full Jacobian, a running mean and the steps since carried in hist[9:12]).
    ``NW.tg``: the switching laws whose slopes every Newton solve takes (``tangent_*`` above).
    ``stats``: steps, rhs calls, Jacobians, factorisations, Newton failures, step reductions,
    [6] status, [7] index of the worst state at failure, [8] Newton iterations, [9] partial
    Jacobian renewals. Returns the time reached.
    """
    # the arguments without reference counts (judder.mbs.borrow): the caller holds them
    yn, ynm1, yold, hist, J, NW, t_out = borrowed((yn, ynm1, yold, hist, J, NW, t_out))
    M, W, typ, sc, cptr, cidx, rptr, ridx, JG = borrowed((M, W, typ, sc, cptr, cidx, rptr, ridx, JG))
    chi, chf, iopt, fopt, out, yout, stats = borrowed((chi, chf, iopt, fopt, out, yout, stats))
    n = yn.shape[0]
    nb = M.nb
    maxit = iopt[0]
    maxhalf = iopt[1]
    jac_age_max = iopt[2]
    porder = iopt[3] if iopt.shape[0] > 3 else 1
    adaptive = iopt.shape[0] > 4 and iopt[4] == 1
    # after a step reduction, doubling back waits this many good steps (1: at once; the statics'
    # relaxation, whose large steps fail at every contact and friction switch, waits longer)
    regrow = iopt[5] if iopt.shape[0] > 5 else 1
    accept_first = iopt.shape[0] > 6 and iopt[6] == 1 and fopt.shape[0] > 5
    first_tol = fopt[5] if accept_first else 0.0
    n_good = 0
    escale = fopt[1] if adaptive else 0.0
    ertol = fopt[2] if adaptive else 0.0
    hmax = fopt[3] if adaptive else h
    nc = chi.shape[0]
    hnext = h
    tau = scratch(4)
    lw = scratch(4)
    rtol = fopt[0]
    qJ = NW.qJ
    RG = (NW.rg_ptr, NW.rg_idx)
    RB = (NW.rb_ptr, NW.rb_idx)
    iw = 0
    du = NW.step[0, :0]         # no input offset (a view of borrowed memory: not counted)
    hnm1 = hist[0]
    # the step's vectors live in the workspace: borrowed with it, views of them are not counted
    y, f, r, a, ypred, ydot = NW.step[0], NW.step[1], NW.step[2], NW.step[3], NW.step[4], NW.step[5]
    t = t0
    jac_age = int(hist[4])      # kept across calls: a controller splits the run into short calls
    # Newton iterations a step: their mean over the 32 steps after the last full Jacobian, and a
    # running mean since; a drift by fopt[4] iterations renews the Jacobian (stale columns of slow
    # nonlinearities, a brush tyre's or a valve's, cost iterations without ever making Newton slow
    # enough to renew them)
    drift_tol = fopt[4] if fopt.shape[0] > 4 else 0.0
    drift = hist.shape[0] > 11 and drift_tol > 0.0
    it_base = hist[9] if drift else 0.0
    it_mean = hist[10] if drift else 0.0
    n_since = int(hist[11]) if drift else 0
    lidx = NW.lidx              # states their elements solve over the step (local integration)
    loc = W[3]
    if hist[1] == 0.0:
        if lidx.shape[0] > 0:   # the first Jacobian with the local tangent: a first step's context
            loc[0] = h
            for i in lidx:
                loc[1 + i] = yn[i]
        f_eval(t, yn, M, W, du, f)
        tangent_pending(W, NW)
        stats[ST_RHS] += 1 + jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, JG, J)
        tangent_renewed(t, yn, M, W, du, f, J, NW, JG, NW.lidx[:0], True)
        n_since = 0
        record_quaternions(yn, nb, qJ)
        stats[ST_JACOBIANS] += 1
        hist[1] = 1.0
        hist[2] = -1.0
        jac_age = 0
    beta_f = hist[2]
    hcur = hist[3] if hist[3] > 0.0 else h
    eta = hist[12] if hist.shape[0] > 12 else 1.0    # the last measured contraction's eta
    k_out = 0
    if t_out.shape[0] > 0 and t_out[0] <= t0 + 1e-12:
        sensors_first(t0, yn, M, W, du, ydot, chi, chf, out[0], NW)
        yout[0, :] = yn
        k_out = 1
        if adaptive:
            for c in range(nc):
                yold[4, c] = out[0, c]
            hist[8] = 0.0
    t_last = t_out[t_out.shape[0] - 1] if t_out.shape[0] > 0 else t0
    for k in range(k_out, t_out.shape[0]):
        tt = t_out[k]
        while t < tt - 1e-9 * h:
            target = t_last if adaptive else tt
            hs = min(hcur, target - t)
            if target - t - hs < (0.1 * hs if adaptive else 1e-6 * h):
                hs = target - t
            ok = False
            fresh = jac_age == 0
            part_tried = False
            while not ok:
                # coefficients: y - a - beta f(y) = 0
                if order == 2 and hnm1 > 0.0 and 0.2 <= hs / hnm1 <= 5.0:
                    w = hs / hnm1
                    c1 = (1.0 + w) ** 2 / (1.0 + 2.0 * w)
                    c2 = w * w / (1.0 + 2.0 * w)
                    beta = hs * (1.0 + w) / (1.0 + 2.0 * w)
                    npts = min(porder, 1 + int(hist[7])) + 1
                    quad = npts >= 3
                    if npts <= 2:
                        for i in range(n):
                            a[i] = c1 * yn[i] - c2 * ynm1[i]
                            y[i] = yn[i] + w * (yn[i] - ynm1[i])
                            ypred[i] = y[i]
                    else:
                        # Lagrange weights of the past states at t + hs (times relative to t)
                        tau[0] = 0.0
                        tau[1] = -hnm1
                        tau[2] = tau[1] - hist[5]
                        tau[3] = tau[2] - hist[6]
                        for q in range(npts):
                            wk = 1.0
                            for j in range(npts):
                                if j != q:
                                    wk *= (hs - tau[j]) / (tau[q] - tau[j])
                            lw[q] = wk
                        for i in range(n):
                            a[i] = c1 * yn[i] - c2 * ynm1[i]
                            v = lw[0] * yn[i] + lw[1] * ynm1[i] + lw[2] * yold[0, i]
                            if npts == 4:
                                v += lw[3] * yold[1, i]
                            y[i] = v
                            ypred[i] = v
                else:
                    beta = hs
                    quad = False
                    for i in range(n):
                        a[i] = yn[i]
                        y[i] = yn[i]
                        ypred[i] = y[i]
                pose_predict(y, ypred, a, beta, nb)
                if lidx.shape[0] > 0:
                    loc[0] = beta
                    for i in lidx:
                        loc[1 + i] = a[i]
                if abs(beta - beta_f) > 1e-9 * beta:  # rounding of the last sub-step must not refactor
                    if not schur_factor(J, beta, nb, NW):
                        stats[ST_STATUS] = 1
                        hist[2] = -1.0
                        return t
                    beta_f = beta
                    stats[ST_FACTORISATIONS] += 1
                    tangent_factored(nb, NW, JG)
                err_prev = 0.0
                conv = False
                finite = True
                for it in range(maxit):
                    f_eval(t + hs, y, M, W, du, f)
                    stats[ST_RHS] += 1
                    stats[ST_NEWTON_ITERATIONS] += 1
                    for i in lidx:      # solved by the element: its step equation holds exactly
                        y[i] = a[i] + beta * f[i]
                    for i in range(n):
                        r[i] = -(y[i] - a[i] - beta * f[i])
                    for i in lidx:
                        r[i] = 0.0
                    for i in NW.mrows:   # a zero-mass link's balance rows: 0 - beta f (mass flag 0)
                        r[i] = beta * f[i]
                    transport_rotations(y, nb, qJ, NW.trot)
                    transport(r, nb, NW.trot, False)
                    schur_solve(r, nb, NW)
                    if NW.tg.shape[0] > 0:
                        tangent_correct(r, W, NW, JG, beta)
                    transport(r, nb, NW.trot, True)
                    err = 0.0
                    for i in range(n):
                        y[i] += r[i]
                        e = abs(r[i]) / (sc[i] + rtol * abs(y[i]))
                        if not (e <= 1e300):
                            finite = False
                        if e > err:
                            err = e
                            iw = i
                    if not finite:
                        break
                    # Hairer-Wanner stopping test: the remaining error is about eta * err, eta from
                    # the contraction rate, this step's from the second iterate on. The first
                    # iterate is taken on the last measured rate (made safer by the power 0.8, as
                    # Radau5 does; accept_first) when the predictor is the quadratic through three
                    # states, whose distance to the solution is 11/2 of BDF2's local error (Milne),
                    # so eta of it is small against that error, and no tracked law switched. (With
                    # the line through two states and the poses extrapolated, a 60 degree
                    # pendulum's period came out 4 % short that way; with the line and the poses
                    # solved, 0.2 %; now 0.03 %, as with two iterates.)
                    if it > 0:
                        theta = err / err_prev
                        if theta > 0.9:
                            break
                        eta = theta / (1.0 - theta)
                        if eta * err <= 1.0:
                            conv = True
                            break
                    elif accept_first and quad:
                        if laws_quiet(W, NW) and eta ** 0.8 * err <= first_tol:
                            conv = True
                            break
                    elif err <= 1.0:
                        conv = True
                        break
                    err_prev = err
                if conv and adaptive and hist[7] >= 1.0 and hnm1 > 0.0 and 0.2 <= hs / hnm1 <= 5.0:
                    # local error K (y - P2), P2 the quadratic through y_n, y_n-1, y_n-2 at t + hs
                    ww = hs / hnm1
                    hm = hist[5]
                    kc = hs * ww * (ww + 1.0) / (3.0 * hs * ww * ww + 4.0 * hs * ww + hs + 2.0 * hm * ww * ww + hm * ww)
                    e0, e1, e2 = lagrange3(hs, -hnm1, -hnm1 - hm)
                    errl = 0.0
                    for i in range(n):
                        p2 = e0 * yn[i] + e1 * ynm1[i] + e2 * yold[0, i]
                        e = abs(kc * (y[i] - p2)) / (escale * sc[i] + ertol * abs(y[i]))
                        if e > errl:
                            errl = e
                    fac = 0.9 * errl ** (-1.0 / 3.0) if errl > 1e-12 else 2.0
                    if errl > 1.0 and hs > 1.01 * h * 0.5 ** maxhalf:
                        hs = max(h * 0.5 ** maxhalf, hs * max(0.2, fac))
                        hcur = hs
                        stats[ST_REJECTED] += 1
                        continue
                    hnext = hs
                    if fac > 1.25 or fac < 1.0:     # keep the matrix while the step is about right
                        hnext = min(hmax, hs * min(2.0, max(0.2, fac)))
                elif conv and adaptive:
                    hnext = hs
                if conv:
                    ok = True
                    if it >= 4 and it < 6 and partial_ok(iw, y, nb, qJ, RB):
                        # slow near one body (a contact or friction switch): renew the columns
                        # around it now, cheaply, rather than the whole Jacobian later
                        tangent_pending(W, NW)    # W: the last iterate's evaluation
                        stats[ST_RHS] += jacobian_part(t + hs, y, M, W, du, typ, rptr, ridx, JG, J, RG, iw)
                        tangent_renewed(t + hs, y, M, W, du, f, J, NW, JG, RG[1][RG[0][iw]:RG[0][iw + 1]], False)
                        stats[ST_PARTIAL] += 1
                        beta_f = -1.0
                    if it >= 6:
                        # very slow: refresh before the next step. (On the car, a fresh Jacobian
                        # every step still needs about 4 iterations at backlash and friction
                        # switches: refreshing on moderate slowness only costs Jacobians.)
                        jac_age = jac_age_max
                    break
                stats[ST_NEWTON_FAILURES] += 1
                if not fresh and not part_tried and finite and partial_ok(iw, ypred, nb, qJ, RB):
                    # first the columns around the worst state, at the predictor (the new contact
                    # or stick state, where the old Jacobian's state is what failed)
                    if NW.tg.shape[0] > 0:     # the laws' slopes at the predictor
                        f_eval(t + hs, ypred, M, W, du, f)
                        stats[ST_RHS] += 1
                        tangent_pending(W, NW)
                    stats[ST_RHS] += jacobian_part(t + hs, ypred, M, W, du, typ, rptr, ridx, JG, J, RG, iw)
                    tangent_renewed(t + hs, y, M, W, du, f, J, NW, JG, RG[1][RG[0][iw]:RG[0][iw + 1]], False)
                    stats[ST_PARTIAL] += 1
                    part_tried = True
                    beta_f = -1.0
                    continue
                if not fresh:
                    f_eval(t, yn, M, W, du, f)
                    tangent_pending(W, NW)
                    stats[ST_RHS] += 1 + jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, JG, J)
                    tangent_renewed(t, yn, M, W, du, f, J, NW, JG, NW.lidx[:0], True)
                    n_since = 0
                    record_quaternions(yn, nb, qJ)
                    stats[ST_JACOBIANS] += 1
                    jac_age = 0
                    fresh = True
                    beta_f = -1.0
                    continue
                hs *= 0.5
                hcur = hs
                n_good = 0
                stats[ST_STEP_REDUCTIONS] += 1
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
                    stats[ST_STATUS] = 1 if finite else 2
                    stats[ST_WORST] = worst
                    for i in range(n):  # the last good state, for the culprit search
                        yout[yout.shape[0] - 1, i] = yn[i]
                    return t
            normalise_quaternions(y, nb)
            for bv in range(nb):  # the bodies' v' and w' from the integration formula (sensors)
                for iv in range(13 * bv + 7, 13 * bv + 13):
                    NW.vdot[iv] = (y[iv] - a[iv]) / beta
            if porder > 1 or adaptive:   # the older past states (predictor, error estimate)
                for i in range(n):
                    yold[1, i] = yold[0, i]
                    yold[0, i] = ynm1[i]
                hist[6] = hist[5]
                hist[5] = hnm1
                hist[7] = min(2.0, hist[7] + 1.0) if hnm1 > 0.0 else 0.0
            for i in range(n):
                ynm1[i] = yn[i]
                yn[i] = y[i]
            hnm1 = hs
            t = t + hs
            stats[ST_STEPS] += 1
            jac_age += 1
            if drift:
                n_since += 1
                if n_since <= 32:
                    it_base += (it + 1 - it_base) / n_since
                    it_mean = it_base
                else:
                    it_mean += (it + 1 - it_mean) / 32.0
                    # (above 2 a step too: a fresh matrix takes 1-2, and a model that does not
                    # drift should not pay renewals that change nothing)
                    if n_since > 64 and it_mean > it_base + drift_tol and it_mean > 2.0:
                        jac_age = jac_age_max
            if adaptive:
                if abs(t - t_last) < 1e-9 * h:
                    t = t_last
                hcur = hnext
                for c in range(nc):      # the sensors at the last three steps, for the samples
                    yold[2, c] = yold[3, c]
                    yold[3, c] = yold[4, c]
                sensors_step(t, yn, M, W, du, ydot, chi, chf, yold[4, :nc], NW)
                hist[8] = min(2.0, hist[8] + 1.0)
            elif hcur < h:
                n_good += 1
                if n_good >= regrow:
                    hcur = min(h, 2.0 * hcur)
                    n_good = 0
            if jac_age >= jac_age_max:
                f_eval(t, yn, M, W, du, f)
                tangent_pending(W, NW)
                stats[ST_RHS] += 1 + jacobian(t, yn, M, W, du, f, typ, cptr, cidx, rptr, ridx, JG, J)
                tangent_renewed(t, yn, M, W, du, f, J, NW, JG, NW.lidx[:0], True)
                n_since = 0
                record_quaternions(yn, nb, qJ)
                stats[ST_JACOBIANS] += 1
                jac_age = 0
                beta_f = -1.0
        if adaptive:
            # the sample at tt from the last steps (t_n+1 = t, t_n, t_n-1): quadratic, or linear /
            # the last value while fewer steps are known
            x = tt - t
            ns = int(hist[8])
            if ns >= 2 and hnm1 > 0.0:
                g0, g1, g2 = lagrange3(x, -hnm1, -hnm1 - hist[5])
            elif ns == 1 and hnm1 > 0.0:
                g0 = 1.0 + x / hnm1
                g1 = -x / hnm1
                g2 = 0.0
            else:
                g0, g1, g2 = 1.0, 0.0, 0.0
            for c in range(nc):
                out[k, c] = g0 * yold[4, c] + g1 * yold[3, c] + g2 * yold[2, c]
            if yout.shape[0] == t_out.shape[0]:
                for i in range(n):
                    yout[k, i] = g0 * yn[i] + g1 * ynm1[i] + g2 * yold[0, i]
            else:
                yout[0, :] = yn
        else:
            t = tt
            sensors_step(t, yn, M, W, du, ydot, chi, chf, out[k], NW)
            if yout.shape[0] == t_out.shape[0]:
                yout[k, :] = yn
            else:
                yout[0, :] = yn
    stats[ST_STATUS] = 0
    hist[0] = hnm1
    hist[2] = beta_f
    hist[3] = hcur
    hist[4] = jac_age
    if hist.shape[0] > 12:
        hist[12] = eta
    if drift:
        hist[9] = it_base
        hist[10] = it_mean
        hist[11] = n_since
    return t


@njit(cache=True)
def repeat_solve(r, nb, NW, ncalls):
    """Solve with the Newton matrix's factors ``ncalls`` times (a benchmark without the ~8 us of
    Python call overhead a call from Python carries with the workspace's 30 arrays)."""
    r, NW = borrowed((r, NW))
    r0 = r.copy()
    s = 0.0
    for _k in range(ncalls):
        for i in range(r.shape[0]):
            r[i] = r0[i]
        schur_solve(r, nb, NW)
        s += r[0]
    return s


@njit(cache=True)
def repeat_rhs(t, y, M, W, ydot, ncalls):
    """Call the right-hand side ``ncalls`` times (for benchmarks without Python call overhead)."""
    y, M, W, ydot = borrowed((y, M, W, ydot))
    du = np.zeros(0)
    s = 0.0
    for _k in range(ncalls):
        f_eval(t, y, M, W, du, ydot)
        s += ydot[0]
    return s
