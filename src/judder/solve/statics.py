"""Static equilibrium: the pose where every body is at rest (zero velocities, zero accelerations).

Unknowns: each body's displacement and a rotation vector (body axes) from its current pose, and
the elements' internal states. Residuals: forces and torques on each body (mass times acceleration,
inertia times angular acceleration) and the internal-state rates, each scaled to comparable size.
Solved by scipy ``least_squares`` (trust region, robust from a poor start, minimum-change in
directions the model leaves free such as a car's position on a flat road), then reported with the
largest remaining force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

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
                free_states: bool = True, tol_force: float = 1e-6) -> StaticResult:
    """Static equilibrium from ``y0`` (default the model's initial state).

    With ``keep_velocity`` the bodies' velocities are kept (a steady state such as rolling at
    constant speed, solved for the pose only); otherwise velocities are set to zero.
    """
    y_ref = (cm.y0 if y0 is None else np.asarray(y0, float)).copy()
    nb = cm.nb
    nz = cm.n - NBS * nb
    if not keep_velocity:
        for b in range(nb):
            y_ref[NBS * b + 7:NBS * b + 13] = 0.0
    bp = cm.M[1]
    mass = bp[:nb, 0]
    J = bp[:nb, 1:10].reshape(nb, 3, 3)
    W = cm.work()
    fscale = max(1.0, float(np.max(mass)) * 9.81) if nb else 1.0

    def unpack(x):
        y = perturb_pose(cm, y_ref, x[:6 * nb])
        if nz and free_states:
            y[NBS * nb:] = y_ref[NBS * nb:] + x[6 * nb:]
        return y

    def residual(x):
        y = unpack(x)
        yd = cm.f(t, y, W=W)
        r = np.empty(6 * nb + (nz if free_states else 0))
        for b in range(nb):
            o = NBS * b
            r[6 * b:6 * b + 3] = mass[b] * yd[o + 7:o + 10]
            r[6 * b + 3:6 * b + 6] = J[b] @ yd[o + 10:o + 13]
        r[:6 * nb] /= fscale
        if nz and free_states:
            r[6 * nb:] = yd[NBS * nb:]
        return r

    nx = 6 * nb + (nz if free_states else 0)
    sol = least_squares(residual, np.zeros(nx), method="trf", x_scale="jac", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=200 * (nx + 1))
    y = unpack(sol.x)
    r = residual(sol.x) * fscale
    rf = max((np.abs(r[6 * b:6 * b + 3]).max() for b in range(nb)), default=0.0)
    rt = max((np.abs(r[6 * b + 3:6 * b + 6]).max() for b in range(nb)), default=0.0)
    ok = bool(rf <= max(tol_force, 1e-9 * fscale) and np.all(np.isfinite(y)))
    if not np.all(np.isfinite(y)):
        raise SimulationError("static equilibrium diverged to a non-finite pose")
    return StaticResult(y=y, residual_force=float(rf), residual_torque=float(rt), iterations=int(sol.nfev),
                        success=ok, message=sol.message)
