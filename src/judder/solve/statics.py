"""Static equilibrium: the pose where every body is at rest (zero velocities, zero accelerations).

At rest (the default) it is found in two stages:
1. **Pseudo-transient relaxation**: implicit Euler steps of growing size (1 ms to 1 s) of the model's
   own dynamics, velocities zeroed at the start. Large implicit steps damp every mode, so the model
   settles from a poor start; internal states that integrate a relative angle (a pinion, a steering
   wheel held by the hands) move with their bodies, so the loads they carry stay consistent.
2. **Gauss-Newton polish** in reduced coordinates (per body a displacement and a rotation vector,
   plus the internal states), minimum-norm steps (``lstsq``) so directions the model leaves free
   (a car's position on a flat road, a wheel's spin angle) keep their value; backtracking.
With ``keep_velocity`` (a steady state such as rolling at constant speed) only stage 2 runs, on the
pose, the velocities kept. Residuals: forces and torques on each body (mass times acceleration,
inertia times angular acceleration) and the internal-state rates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from judder.errors import SimulationError
from judder.mbs.bodies import NBS
from judder.mbs.compile import CompiledModel
from judder.mbs.rotations import quat_mul


def _expq(phi: np.ndarray) -> np.ndarray:
    a = float(np.linalg.norm(phi))
    if a < 1e-12:
        return np.array([1.0, 0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2]])
    s = np.sin(0.5 * a) / a
    return np.array([np.cos(0.5 * a), s * phi[0], s * phi[1], s * phi[2]])


def perturb_pose(cm: CompiledModel, y_ref: np.ndarray, x: np.ndarray) -> np.ndarray:
    """State from reduced coordinates x = [dr (3), phi (3)] per body (+ internal states appended)."""
    y = y_ref.copy()
    for b in range(cm.nb):
        o = NBS * b
        y[o:o + 3] = y_ref[o:o + 3] + x[6 * b:6 * b + 3]
        q = quat_mul(y_ref[o + 3:o + 7], _expq(x[6 * b + 3:6 * b + 6]))
        y[o + 3:o + 7] = q / np.linalg.norm(q)
    return y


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
    state, pose only); otherwise velocities are set to zero. ``du`` offsets the model inputs from
    their values at ``t`` (a rig's road heights, a steering angle), held constant.
    """
    if du is not None and len(cm.input_names):
        saved = (cm.M[7].copy(), cm.M[8].copy())
        u = np.empty(len(cm.input_names))
        cm.code.eval_inputs(float(t), cm.M[7], cm.M[8], cm.M[9], u)
        cm.M[7][:, 0] = 0                     # every input held constant at its value + du
        cm.M[8][:, 0] = u + np.asarray(du, float)
        try:
            return equilibrium(cm, y0, t, keep_velocity, free_states, tol_force, relax, max_iter)
        finally:
            cm.M[7][:] = saved[0]
            cm.M[8][:] = saved[1]
    y_ref = (cm.y0 if y0 is None else np.asarray(y0, float)).copy()
    nb = cm.nb
    if not keep_velocity:
        for b in range(nb):
            y_ref[NBS * b + 7:NBS * b + 13] = 0.0
    bp = cm.M[1]
    mass = bp[:nb, 0]
    fscale = max(1.0, float(np.max(mass)) * 9.81) if nb else 1.0
    tol = max(tol_force, 1e-9 * fscale)
    W = cm.work()
    n_relax = 0
    if relax and not keep_velocity and nb:
        y_ref, n_relax = _relax(cm, y_ref, t, tol, W)
    y, rf, rt, it = _gauss_newton(cm, y_ref, t, keep_velocity, free_states, tol, max_iter, W)
    if not np.all(np.isfinite(y)):
        raise SimulationError("static equilibrium diverged to a non-finite pose")
    return StaticResult(y=y, residual_force=rf, residual_torque=rt, iterations=it + n_relax, success=rf <= tol,
                        message=f"{n_relax} relaxation steps, {it} Gauss-Newton iterations")


def body_residual(cm: CompiledModel, t: float, y: np.ndarray, W=None) -> tuple[float, float]:
    """Largest force [N] and torque [N m] left on a body at (t, y), velocities as given."""
    yd = cm.f(t, y, W=W)
    bp = cm.M[1]
    rf = rt = 0.0
    for b in range(cm.nb):
        o = NBS * b
        rf = max(rf, float(np.abs(bp[b, 0] * yd[o + 7:o + 10]).max()))
        rt = max(rt, float(np.abs(bp[b, 1:10].reshape(3, 3) @ yd[o + 10:o + 13]).max()))
    return rf, rt


def _at_rest(cm, y):
    y = y.copy()
    for b in range(cm.nb):
        y[NBS * b + 7:NBS * b + 13] = 0.0
    return y


def _relax(cm: CompiledModel, y: np.ndarray, t: float, tol: float, W) -> tuple[np.ndarray, int]:
    from judder.errors import SimulationError as _SE
    from judder.solve.simulate import simulate
    best, best_r, steps = y, body_residual(cm, t, y, W)[0], 0
    tt = t
    for h in (1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0):
        try:
            r = simulate(cm, t0=tt, t_end=tt + 5 * h, step=h, output_rate=1.0 / h, method="bdf1", y0=y,
                         progress=False)
        except _SE:
            break           # keep the best pose so far; Gauss-Newton goes on from there
        y = np.asarray(r.metadata["final_state"])
        tt += 5 * h
        steps += r.metadata["stats"]["steps"]
        rf = body_residual(cm, t, _at_rest(cm, y), W)[0]
        if rf < best_r:
            best, best_r = _at_rest(cm, y), rf
        if rf <= tol:
            break
    return best, steps


def _gauss_newton(cm, y_ref, t, keep_velocity, free_states, tol, max_iter, W):
    nb = cm.nb
    nz = cm.n - NBS * nb
    bp = cm.M[1]
    mass = bp[:nb, 0]
    J = bp[:nb, 1:10].reshape(nb, 3, 3)
    fscale = max(1.0, float(np.max(mass)) * 9.81) if nb else 1.0
    nzf = nz if free_states else 0

    def unpack(x):
        y = perturb_pose(cm, y_ref, x[:6 * nb])
        if nzf:
            y[NBS * nb:] = y_ref[NBS * nb:] + x[6 * nb:]
        return y

    def residual(x):
        yd = cm.f(t, unpack(x), W=W)
        r = np.empty(6 * nb + nzf)
        for b in range(nb):
            o = NBS * b
            r[6 * b:6 * b + 3] = mass[b] * yd[o + 7:o + 10]
            r[6 * b + 3:6 * b + 6] = J[b] @ yd[o + 10:o + 13]
        r[:6 * nb] /= fscale
        if nzf:
            r[6 * nb:] = yd[NBS * nb:]
        return r

    n = 6 * nb + nzf
    x = np.zeros(n)
    r = residual(x)
    hstep = np.full(n, 1e-7)
    it = 0
    for it in range(max_iter + 1):
        if np.abs(r[:6 * nb]).max() * fscale <= tol and (nzf == 0 or np.abs(r[6 * nb:]).max() < 1e-9):
            break
        if it == max_iter:
            break
        Jac = np.empty((n, n))
        for k in range(n):
            e = np.zeros(n)
            e[k] = hstep[k]
            Jac[:, k] = (residual(x + e) - residual(x - e)) / (2 * hstep[k])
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
    y = unpack(x)
    rf = max((float(np.abs(r[6 * b:6 * b + 3]).max()) for b in range(nb)), default=0.0) * fscale
    rt = max((float(np.abs(r[6 * b + 3:6 * b + 6]).max()) for b in range(nb)), default=0.0) * fscale
    return y, rf, rt, it
