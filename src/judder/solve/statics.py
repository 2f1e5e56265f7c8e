"""Static equilibrium: the pose where every body is at rest (zero velocities, zero accelerations).

At rest (the default) it is found in two stages:
1. **Pseudo-transient relaxation**: implicit Euler steps of growing size (1 ms to 1 s) of the model's
   own dynamics, velocities zeroed at the start. Large implicit steps damp every mode, so the model
   settles from a poor start; internal states that integrate a relative angle (a pinion, a steering
   wheel held by the hands) move with their bodies, so the loads they carry stay consistent.
2. **Gauss-Newton polish** in reduced coordinates (per body a displacement and a rotation vector,
   plus the internal states), minimum-norm steps so directions the model leaves free (a car's
   position on a flat road, a wheel's spin angle) keep their value; backtracking. The Jacobian is
   the compiled model Jacobian times the analytic map from rotation vectors to quaternions; the step
   is LAPACK's minimum-norm least squares (``gelsy``; the SVD ``lstsq`` when near singular).
With ``keep_velocity`` (a steady state such as rolling at constant speed) only stage 2 runs, on the
pose, the velocities kept. Residuals: forces and torques on each body (mass times acceleration,
inertia times angular acceleration) and the internal-state rates.
Stage 1 is most of the time on the car but stays as it is: where it leaves the free angles (disc,
wheel spin) is part of the result (docs/doe.md, warm-started statics). Timings: docs/architecture.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from judder.blas import one_thread
from judder.errors import SimulationError
from judder.mbs.bodies import NBS
from judder.mbs.compile import CompiledModel


def _expq(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Quaternions exp(phi) of rotation vectors phi (nb, 3) and their derivatives d exp / d phi
    (nb, 4, 3); series below 1e-6 rad, where they are exact to rounding."""
    a = np.sqrt(np.einsum("bi,bi->b", phi, phi))
    small = a < 1e-6
    a_ = np.where(small, 1.0, a)
    s = np.where(small, 0.5 - a * a / 48.0, np.sin(0.5 * a_) / a_)
    c = np.cos(0.5 * a)
    g = np.where(small, -1.0 / 24.0, (0.5 * c - s) / (a_ * a_))     # (ds/da) / a
    e = np.empty((len(a), 4))
    e[:, 0] = c
    e[:, 1:] = s[:, None] * phi
    D = np.empty((len(a), 4, 3))
    D[:, 0, :] = -0.5 * s[:, None] * phi
    D[:, 1:, :] = s[:, None, None] * np.eye(3) + g[:, None, None] * phi[:, :, None] * phi[:, None, :]
    return e, D


def _lmat(q: np.ndarray) -> np.ndarray:
    """Left-multiplication matrices (nb, 4, 4) of quaternions q (nb, 4): q * p = L(q) p."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([np.stack([w, -x, -y, -z], -1), np.stack([x, w, -z, y], -1),
                     np.stack([y, z, w, -x], -1), np.stack([z, -y, x, w], -1)], 1)


def _pose_index(nb: int) -> tuple[np.ndarray, ...]:
    """State indices (nb, k) of the positions, quaternions, velocities and angular velocities."""
    o = NBS * np.arange(nb)[:, None]
    return o + np.arange(3), o + np.arange(3, 7), o + np.arange(7, 10), o + np.arange(10, 13)


def _perturb(y_ref: np.ndarray, nb: int, x: np.ndarray, L_ref: np.ndarray | None = None):
    ip, iq = _pose_index(nb)[:2]
    X = x[:6 * nb].reshape(nb, 6)
    L_ref = _lmat(y_ref[iq]) if L_ref is None else L_ref
    e, D = _expq(X[:, 3:])
    q = np.einsum("bij,bj->bi", L_ref, e)
    y = y_ref.copy()
    y[ip] = y_ref[ip] + X[:, :3]
    y[iq] = q / np.sqrt(np.einsum("bi,bi->b", q, q))[:, None]
    return y, D


def perturb_pose(cm: CompiledModel, y_ref: np.ndarray, x: np.ndarray) -> np.ndarray:
    """State from reduced coordinates x = [dr (3), phi (3)] per body (+ internal states appended):
    r = r_ref + dr, q = q_ref * exp(phi) (phi in body axes)."""
    return _perturb(y_ref, cm.nb, x)[0]


@dataclass
class StaticResult:
    y: np.ndarray
    residual_force: float       # largest remaining force [N] on a body
    residual_torque: float
    iterations: int
    success: bool
    message: str


def equilibrium(cm: CompiledModel, y0: np.ndarray | None = None, t: float = 0.0, keep_velocity: bool = False,
                free_states: bool = True, tol_force: float = 1e-6, relax: bool = True,
                max_iter: int = 30, du: np.ndarray | None = None) -> StaticResult:
    """Static equilibrium from ``y0`` (default the model's initial state).

    ``tol_force`` [N]: success when the largest force left on a body is below it (or below 1e-9 of
    the heaviest body's weight). With ``keep_velocity`` the bodies' velocities are kept (a steady
    state, pose only); otherwise velocities are set to zero. The inputs keep their values at ``t``
    (the relaxation integrates in time, but a road step or a sweep later in the signal does not
    reach it); ``du`` offsets them (a rig's road heights, a steering angle), held constant.
    """
    if du is None and len(cm.input_names) and relax and not keep_velocity and np.any(cm.M.sig_kind[:, 0] != 0):
        du = np.zeros(len(cm.input_names))   # the relaxation runs in time: hold the inputs at t
    if du is not None and len(cm.input_names):
        import dataclasses
        u = np.empty(len(cm.input_names))
        cm.call("eval_inputs", float(t), cm.M.sig_kind, cm.M.sig_par, cm.M.sig_tab, u)
        # every input held constant at its value + du, in a copy of the signal arrays: the
        # compiled model itself is never changed (another run may be using it)
        M = cm.M._replace(sig_kind=cm.M.sig_kind.copy(), sig_par=cm.M.sig_par.copy())
        M.sig_kind[:, 0] = 0
        M.sig_par[:, 0] = u + np.asarray(du, float)
        return equilibrium(dataclasses.replace(cm, M=M), y0, t, keep_velocity, free_states, tol_force, relax,
                           max_iter)
    y_ref = (cm.y0 if y0 is None else np.asarray(y0, float)).copy()
    nb = cm.nb
    if not keep_velocity:
        for b in range(nb):
            y_ref[NBS * b + 7:NBS * b + 13] = 0.0
    bp = cm.M.bodies
    mass = bp[:nb, 0]
    fscale = max(1.0, float(np.max(mass)) * 9.81) if nb else 1.0
    tol = max(tol_force, 1e-9 * fscale)
    W = cm.work()
    n_relax = 0
    if relax and not keep_velocity and nb:
        y_ref, n_relax = _relax(cm, y_ref, t, tol, W)
    y, rf, rt, it = _gauss_newton(cm, y_ref, t, keep_velocity, free_states, tol, max_iter, W)
    if relax and not keep_velocity and nb and rf > tol:
        # Gauss-Newton stalled (no descent: a kink of a contact or friction law nearby): relax on from
        # its best pose at the large steps, then polish again
        y_ref, n2 = _relax(cm, y, t, tol, W, schedule=(0.3, 1.0))
        n_relax += n2
        y2, rf2, rt2, it2 = _gauss_newton(cm, y_ref, t, keep_velocity, free_states, tol, max_iter, W)
        if rf2 < rf:
            y, rf, rt = y2, rf2, rt2
        it += it2
    if not np.all(np.isfinite(y)):
        raise SimulationError("static equilibrium diverged to a non-finite pose")
    return StaticResult(y=y, residual_force=rf, residual_torque=rt, iterations=it + n_relax, success=rf <= tol,
                        message=f"{n_relax} relaxation steps, {it} Gauss-Newton iterations")


def body_residual(cm: CompiledModel, t: float, y: np.ndarray, W=None) -> tuple[float, float]:
    """Largest force [N] and torque [N m] left on a body at (t, y), velocities as given."""
    nb = cm.nb
    if not nb:
        return 0.0, 0.0
    yd = cm.f(t, y, W=W)
    bp = cm.M.bodies
    iv, iw = _pose_index(nb)[2:]
    rf = float(np.abs(bp[:nb, 0, None] * yd[iv]).max())
    rt = float(np.abs(np.einsum("bij,bj->bi", bp[:nb, 1:10].reshape(nb, 3, 3), yd[iw])).max())
    return rf, rt


def _at_rest(cm, y):
    y = y.copy()
    y[:NBS * cm.nb].reshape(cm.nb, NBS)[:, 7:] = 0.0
    return y


_RELAX_STEPS = (1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0)
# good steps before a halved relaxation step doubles back: at once (1), every large stage of the
# car failed at each contact or friction switch again (906 failures in the 0.3 s stage); at 16
# the default car settles in 1.22 s instead of 2.31 s, the realistic variant in 1.26 s instead of
# 1.69 s and to 1.5e-5 N instead of 1.1e-2 N (docs/architecture.md, Statics)
_REGROW = 16


def _relax(cm: CompiledModel, y: np.ndarray, t: float, tol: float, W, schedule=_RELAX_STEPS,
           extra: int = 4) -> tuple[np.ndarray, int]:
    """Stages of 5 implicit-Euler steps of growing size. A stage that fails (a step too large for a
    contact or friction switch) is repeated at the last size that worked; up to ``extra`` stages
    beyond the schedule go on at the largest working size while they halve the residual."""
    from judder.errors import SimulationError as _SE
    from judder.solve.simulate import SolverOptions, simulate
    best, best_r, steps = y, body_residual(cm, t, y, W)[0], 0
    tt, h_ok = t, None
    plan = list(schedule)
    k = 0
    while k < len(plan):
        h = plan[k]
        k += 1
        try:
            r = simulate(cm, t0=tt, t_end=tt + 5 * h, step=h, output_rate=1.0 / h, method="bdf1", y0=y,
                         progress=False, options=SolverOptions(regrow_after=_REGROW))
        except _SE:
            if h_ok is None or h == h_ok or extra <= 0:
                break       # keep the best pose so far; Gauss-Newton goes on from there
            plan[k:k] = [h_ok]
            extra -= 1
            continue
        y = np.asarray(r.metadata["final_state"])
        tt += 5 * h
        steps += r.metadata["stats"]["steps"]
        h_ok = h
        rf = body_residual(cm, t, _at_rest(cm, y), W)[0]
        improved = rf < 0.5 * best_r
        if rf < best_r:
            best, best_r = _at_rest(cm, y), rf
        if rf <= tol:
            break
        if k == len(plan) and improved and extra > 0:
            plan.append(h)
            extra -= 1
    return best, steps


def _min_norm_step(A: np.ndarray, r: np.ndarray) -> np.ndarray | None:
    """Minimum-norm solution of A dx = -r for A (m x n, m <= n) of full row rank: LAPACK's complete
    orthogonal factorisation (``gelsy``: QR with column pivoting), so dx lies in range(A^T) and the
    directions the model leaves free get no component. None when A is near rank deficient (rank
    below m at 1e-10, rows that depend on each other): the caller falls back to the SVD ``lstsq``.

    One BLAS thread for the call: threaded OpenBLAS took 0.2-1.1 s for this 128 x 149 step while the
    other core was busy (a study's second worker), 0.7 ms at one thread (docs/architecture.md)."""
    from scipy.linalg import lstsq  # 0.13 s to import: not for commands without statics
    m = A.shape[0]
    with one_thread():
        dx, _, rank, _ = lstsq(A, -r, cond=1e-10, lapack_driver="gelsy", check_finite=False)
    if rank < m or not np.all(np.isfinite(dx)):
        return None
    return dx


def _gauss_newton(cm, y_ref, t, keep_velocity, free_states, tol, max_iter, W):
    """Gauss-Newton on the scaled residual in reduced coordinates, from x = 0 at ``y_ref``.

    Jacobian: the compiled model Jacobian (one call) times the map from reduced coordinates to states
    (identity for positions and internal states, d(q_ref * exp(phi)) / d phi for the quaternions),
    rows scaled as the residual; zero rows (rates of angle states, zero at rest whatever the pose)
    are left out of the step."""
    nb = cm.nb
    nz = cm.n - NBS * nb
    bp = cm.M.bodies
    mass = bp[:nb, 0]
    J = bp[:nb, 1:10].reshape(nb, 3, 3)
    fscale = max(1.0, float(np.max(mass)) * 9.81) if nb else 1.0
    nzf = nz if free_states else 0
    ip, iq, iv, iw = _pose_index(nb)
    iz = np.arange(NBS * nb, NBS * nb + nzf)
    rows = np.concatenate([np.hstack([iv, iw]).ravel(), iz])
    L_ref = _lmat(y_ref[iq])
    n = 6 * nb + nzf

    def unpack(x):
        y, D = _perturb(y_ref, nb, x, L_ref)
        y[iz] = y_ref[iz] + x[6 * nb:]
        return y, D

    def residual(x):
        yd = cm.f(t, unpack(x)[0], W=W)
        r = np.empty(n)
        R = r[:6 * nb].reshape(nb, 6)
        R[:, :3] = mass[:, None] * yd[iv] / fscale
        R[:, 3:] = np.einsum("bij,bj->bi", J, yd[iw]) / fscale
        r[6 * nb:] = yd[iz]
        return r

    def jacobian(x):
        y, D = unpack(x)
        Jf = cm.jacobian(t, y, W=W)[rows]
        Jr = np.empty((n, n))
        Jp = Jr[:, :6 * nb].reshape(n, nb, 6)
        Jp[:, :, :3] = Jf[:, ip]
        Jp[:, :, 3:] = np.einsum("rbi,bik->rbk", Jf[:, iq], np.einsum("bij,bjk->bik", L_ref, D))
        Jr[:, 6 * nb:] = Jf[:, iz]
        B = Jr[:6 * nb].reshape(nb, 6, n)
        B[:, :3] *= mass[:, None, None] / fscale
        B[:, 3:] = np.einsum("bij,bjc->bic", J, B[:, 3:]) / fscale
        return Jr

    x = np.zeros(n)
    r = residual(x)
    it = 0
    for it in range(max_iter + 1):
        if np.abs(r[:6 * nb]).max(initial=0.0) * fscale <= tol and (nzf == 0 or np.abs(r[6 * nb:]).max() < 1e-9):
            break
        if it == max_iter:
            break
        Jac = jacobian(x)
        live = np.abs(Jac).max(axis=1) > 0
        dx = _min_norm_step(Jac[live], r[live])
        if dx is None:
            with one_thread():
                dx = np.linalg.lstsq(Jac, -r, rcond=1e-12)[0]
        step, r0 = 1.0, float(r @ r)
        rn = r
        while step > 1e-4:   # backtracking keeps Newton on the near side of contact kinks
            rn = residual(x + step * dx)
            if float(rn @ rn) < r0:
                break
            step *= 0.5
        if float(rn @ rn) >= r0:
            break            # no descent: as good as it gets from here
        x = x + step * dx
        r = rn
    y = unpack(x)[0]
    R = np.abs(r[:6 * nb].reshape(nb, 6)) * fscale
    return y, float(R[:, :3].max(initial=0.0)), float(R[:, 3:].max(initial=0.0)), it
