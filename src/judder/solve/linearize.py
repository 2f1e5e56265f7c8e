"""Linearisation about an operating point: dx/dt = A x + B du, z = C x + D du.

Reduced coordinates, so quaternion normalisation adds no spurious modes: per body a displacement
and a rotation vector in body axes (``phi``, q = q_ref * exp(phi)), then per body the velocity and
the angular velocity (body axes), then the elements' internal states. The rotation-vector rate is
``J_r(phi)^-1 w``, which matters about a spinning operating point (a rolling wheel).

A = (rate rows) x (full-state Jacobian) x (map from reduced coordinates to the full state: identity
for positions, velocities and internal states, d(q_ref * exp(phi)) / d phi for the quaternions); the
pose-rate rows are analytic (the velocity, and J_r^-1 w with d/dphi = -[w]x / 2 at phi = 0). The
full-state Jacobian is a central difference: the compiled grouped forward differences (the kernel of
``CompiledModel.jacobian``, each body's columns with only the elements on that body evaluated) plus
backward differences with the same steps, one compiled evaluation a column. The steps are
``fd_steps`` carried to the full state, so A is the one the reduced central differences gave (to
1.7e-9 on the car). Forward differences alone are not enough: at rest the tyres and brakes sit on
the kinks of their slip and friction laws (zero speed), where a one-sided difference takes one
side's slope (the wheels' spin damping doubles, the 13.4 Hz steer mode disappears). B and D by
central differences of the compiled right-hand side and sensors in the inputs; C by central differences of
the sensors in the full state with A's steps (there is no compiled sensor Jacobian; only the asked
outputs), so that path wrenches (``analysis.paths``) differenced the same way stay consistent.

Zero-mass links: their velocity rows (force balances) are condensed out (``judder.solve.massless``);
their velocity states stay in the layout with zero columns, and their masses read 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError
from judder.mbs.bodies import NBS, massless_bodies
from judder.mbs.compile import CompiledModel
from judder.solve.massless import condense
from judder.solve.statics import _expq, _lmat, _pose_index, perturb_pose

POS_NAMES = ["x", "y", "z", "rx", "ry", "rz"]
VEL_NAMES = ["vx", "vy", "vz", "wx", "wy", "wz"]


@dataclass
class LinearModel:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]
    output_units: list[str]
    nb: int
    body_names: list[str]
    masses: np.ndarray              # (nb,)
    inertias: np.ndarray            # (nb, 3, 3) body axes
    groups: list[tuple[str, int, int]] = field(default_factory=list)  # (label, start, stop) of states

    @property
    def n(self) -> int:
        return self.A.shape[0]


def _jr_inv(phi: np.ndarray, w: np.ndarray) -> np.ndarray:
    t2 = float(phi @ phi)
    if t2 < 1e-8:
        c = 1.0 / 12.0 + t2 / 720.0
    else:
        t = np.sqrt(t2)
        c = (1.0 - 0.5 * t * np.sin(t) / (1.0 - np.cos(t))) / t2
    a = np.cross(phi, w)
    return w + 0.5 * a + c * np.cross(phi, a)


def state_map(cm: CompiledModel, y_ref: np.ndarray):
    """The function from the linear model's reduced state x (poses, velocities, internal states:
    ``LinearModel.state_names``) to the model's full state about ``y_ref``."""
    nb = cm.nb
    nz = cm.n - NBS * nb

    def full_state(x):
        y = perturb_pose(cm, y_ref, x[:6 * nb])
        for b in range(nb):
            o = NBS * b
            y[o + 7:o + 13] = y_ref[o + 7:o + 13] + x[6 * nb + 6 * b:6 * nb + 6 * b + 6]
        if nz:
            y[NBS * nb:] = y_ref[NBS * nb:] + x[12 * nb:]
        return y
    return full_state


def fd_steps(cm: CompiledModel) -> np.ndarray:
    """Central-difference steps in the reduced state: poses 1e-7 (m, rad), velocities 1e-6, internal
    states 1e-7 times their declared typical magnitude (a pressure in Pa: ~0.1 Pa)."""
    nb = cm.nb
    return np.concatenate([np.full(6 * nb, 1e-7), np.full(6 * nb, 1e-6), 1e-7 * cm.typ[NBS * nb:]])


def _full_steps(cm: CompiledModel) -> np.ndarray:
    """``fd_steps`` on the full state: a quaternion component gets half the rotation step (a rotation
    phi moves q by q * (0, phi / 2))."""
    nb = cm.nb
    st = fd_steps(cm)
    h = np.empty(cm.n)
    for b in range(nb):
        o = NBS * b
        h[o:o + 3] = st[6 * b:6 * b + 3]
        h[o + 3:o + 7] = 0.5 * st[6 * b + 3]
        h[o + 7:o + 13] = st[6 * nb + 6 * b:6 * nb + 6 * b + 6]
    h[NBS * nb:] = st[12 * nb:]
    return h


def full_jacobian(cm: CompiledModel, y: np.ndarray, t: float = 0.0, W=None) -> np.ndarray:
    """d(dy/dt)/dy of the full state by central differences: the compiled grouped forward differences
    plus backward differences with the same steps (``_full_steps``, floored at 1.5e-8 |y| as in
    the kernel), one compiled evaluation a column."""
    y = np.ascontiguousarray(y, dtype=float)
    W = W or cm.work()
    typ = _full_steps(cm) / 1.5e-8               # the kernel's step is 1.5e-8 * max(|y_j|, typ_j)
    h = full_steps(cm, y)
    du = np.zeros(0)
    f0 = np.empty(cm.n)
    cm.call("f_eval", float(t), y, cm.M, W, du, f0)
    J = np.zeros((cm.n, cm.n))                   # CompiledModel.jacobian with these steps
    cm.call("jacobian", float(t), y, cm.M, W, du, f0, typ, cm.cptr, cm.cidx, cm.rptr, cm.ridx, cm.JG, J)
    yb = y.copy()
    for j in range(cm.n):
        yb[j] = y[j] - h[j]
        J[:, j] = 0.5 * (J[:, j] + (f0 - cm.f(t, yb, W=W)) / h[j])
        yb[j] = y[j]
    return J


def reduction(cm: CompiledModel, y_ref: np.ndarray) -> np.ndarray:
    """d(full state) / d(reduced state) at x = 0, (cm.n, n): identity for positions, velocities and
    internal states, d(q_ref * exp(phi)) / d phi = L(q_ref) [0; I/2] for the quaternions."""
    nb = cm.nb
    n = 12 * nb + cm.n - NBS * nb
    ip, iq, iv, iw = _pose_index(nb)
    dq = np.einsum("bij,bjk->bik", _lmat(y_ref[iq]), _expq(np.zeros((nb, 3)))[1])   # (nb, 4, 3)
    S = np.zeros((cm.n, n))
    for b in range(nb):
        S[ip[b], 6 * b:6 * b + 3] = np.eye(3)
        S[iq[b], 6 * b + 3:6 * b + 6] = dq[b]
        S[np.concatenate([iv[b], iw[b]]), 6 * nb + 6 * b:6 * nb + 6 * b + 6] = np.eye(6)
    S[NBS * nb:, 12 * nb:] = np.eye(cm.n - NBS * nb)
    return S


def full_central(fun, y: np.ndarray, h: np.ndarray) -> np.ndarray:
    """d fun / dy by central differences with steps h (for sensors and path wrenches: the same steps
    as ``full_jacobian``, so their derivatives are consistent with A's)."""
    yp = np.array(y, dtype=float)
    cols = []
    for j in range(len(yp)):
        yp[j] = y[j] + h[j]
        fp = np.asarray(fun(yp), float)
        yp[j] = y[j] - h[j]
        cols.append((fp - np.asarray(fun(yp), float)) / (2 * h[j]))
        yp[j] = y[j]
    return np.column_stack(cols)


def full_steps(cm: CompiledModel, y: np.ndarray) -> np.ndarray:
    """The steps of ``full_jacobian`` at y."""
    return 1.5e-8 * np.maximum(np.abs(y), _full_steps(cm) / 1.5e-8)


def _skew(v) -> np.ndarray:
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def reduced_jacobian(cm: CompiledModel, y_ref: np.ndarray, t: float = 0.0, W=None,
                     spin: dict | None = None) -> np.ndarray:
    """d(reduced state rate) / d(reduced state) at x = 0 (``LinearModel.A``); ``spin``: see ``linearize``."""
    nb = cm.nb
    n = 12 * nb + cm.n - NBS * nb
    iw = _pose_index(nb)[3]
    rows = np.concatenate([np.hstack(_pose_index(nb)[2:]).ravel(), np.arange(NBS * nb, cm.n)])
    A = np.zeros((n, n))
    A[6 * nb:] = full_jacobian(cm, y_ref, t, W)[rows] @ reduction(cm, y_ref)   # velocity, internal rates
    for b in range(nb):                                           # pose rates: analytic
        A[6 * b:6 * b + 3, 6 * nb + 6 * b:6 * nb + 6 * b + 3] = np.eye(3)
        A[6 * b + 3:6 * b + 6, 6 * nb + 6 * b + 3:6 * nb + 6 * b + 6] = np.eye(3)
        wx, wy, wz = y_ref[iw[b]]
        A[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = -0.5 * np.array([[0, -wz, wy], [wz, 0, -wx], [-wy, wx, 0]])
    if spin is not None:
        # steady motion: perturbations about the moving reference (R = R*(t) exp(dphi): the rotation
        # rate is dw - w* x dphi, the full w*, not the half of a fixed reference), and for a body that
        # spins about an axis of symmetry (a wheel) in axes that do not spin with it, so the linear
        # model is time-invariant: spin s adds s x (.) to its rotation and angular-velocity rates
        names = {b: k for k, b in enumerate(cm.body_names)}
        for b in range(nb):
            A[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] = -_skew(y_ref[iw[b]])
        for name, s_b in spin.items():
            b = names[name]
            S = _skew(np.asarray(s_b, float))
            A[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] += S
            A[6 * nb + 6 * b + 3:6 * nb + 6 * b + 6, 6 * nb + 6 * b + 3:6 * nb + 6 * b + 6] += S
    return A


def linearize(cm: CompiledModel, y_ref: np.ndarray | None = None, t: float = 0.0,
              inputs: list[str] | None = None, outputs: list[str] | None = None,
              spin: dict | None = None) -> LinearModel:
    """Linear model about ``y_ref`` (default the model's initial state) for the named inputs (default
    all) and sensor channels (default all).

    ``spin`` (body name -> spin angular velocity in its body axes, e.g. ``{wheel: Omega a}``): the
    operating point is a steady motion, not a snapshot (``judder.solve.trim``): rotations are
    perturbed about the moving reference, and a body spinning about an axis of symmetry in axes that
    do not spin with it (a rolling wheel). Without it (the default) the rotation rates are those
    about the fixed pose ``y_ref``, which is right at rest but, for a spinning wheel, makes the
    body-axis perturbations turn with the wheel (a camber tilt becomes a steer tilt a quarter-turn
    later): a time-varying system frozen at one instant."""
    y_ref = (cm.y0 if y_ref is None else np.asarray(y_ref, float)).copy()
    nb = cm.nb
    nz = cm.n - NBS * nb
    n = 12 * nb + nz
    inputs = list(cm.input_names) if inputs is None else list(inputs)
    for name in inputs:
        if name not in cm.input_names:
            raise ModelError(f"unknown input {name!r}; the model has {cm.input_names}", field="inputs")
    outputs = list(cm.channel_names) if outputs is None else list(outputs)
    out_idx = []
    for name in outputs:
        if name not in cm.channel_names:
            import difflib
            near = difflib.get_close_matches(name, cm.channel_names, n=3)
            raise ModelError(f"unknown output {name!r}" + (f"; did you mean {near}?" if near else ""),
                             field="outputs")
        out_idx.append(cm.channel_names.index(name))
    in_idx = [cm.input_names.index(nm) for nm in inputs]
    nu = len(cm.input_names)
    W = cm.work()

    full_state = state_map(cm, y_ref)

    def F(x, du):
        y = full_state(x)
        yd = cm.f(t, y, du, W=W)
        r = np.empty(n)
        for b in range(nb):
            o = NBS * b
            r[6 * b:6 * b + 3] = y[o + 7:o + 10]
            r[6 * b + 3:6 * b + 6] = _jr_inv(x[6 * b + 3:6 * b + 6], y[o + 10:o + 13])
            r[6 * nb + 6 * b:6 * nb + 6 * b + 6] = yd[o + 7:o + 13]
        if nz:
            r[12 * nb:] = yd[NBS * nb:]
        return r

    def G(x, du):
        return cm.sensors(t, full_state(x), du, W=W)[out_idx]

    x0 = np.zeros(n)
    du0 = np.zeros(nu)
    A = reduced_jacobian(cm, y_ref, t, W, spin)
    C = np.empty((len(out_idx), n))
    if out_idx:
        C = full_central(lambda y: cm.sensors(t, y, du0, W=W)[out_idx], y_ref, full_steps(cm, y_ref)) \
            @ reduction(cm, y_ref)
    B = np.empty((n, len(in_idx)))
    D = np.empty((len(out_idx), len(in_idx)))
    for k, ik in enumerate(in_idx):
        scale = 1e-6
        e = np.zeros(nu)
        e[ik] = scale
        B[:, k] = (F(x0, du0 + e) - F(x0, du0 - e)) / (2 * scale)
        if out_idx:
            D[:, k] = (G(x0, du0 + e) - G(x0, du0 - e)) / (2 * scale)
    masses, inertias = cm.M.bodies[:nb, 0].copy(), cm.M.bodies[:nb, 1:10].reshape(nb, 3, 3).copy()
    ml = massless_bodies(cm.M.bodies, nb)
    if len(ml):                    # zero-mass links: their balance rows condensed (judder.solve.massless)
        A, B, C, D = condense(cm, A, B, C, D, y_ref, t, out_idx)
        masses[ml] = 0.0
        inertias[ml] = 0.0
    names = [f"{b}.{s}" for b in cm.body_names for s in POS_NAMES]
    names += [f"{b}.{s}" for b in cm.body_names for s in VEL_NAMES]
    names += cm.state_names[NBS * nb:]
    groups = [(f"{b} (pose)", 6 * k, 6 * k + 6) for k, b in enumerate(cm.body_names)]
    groups += [(f"{b} (velocity)", 6 * nb + 6 * k, 6 * nb + 6 * k + 6) for k, b in enumerate(cm.body_names)]
    for e in cm.elements:
        if e.states.stop > e.states.start:
            s0 = e.states.start - NBS * nb + 12 * nb
            groups.append((e.name, s0, s0 + e.states.stop - e.states.start))
    return LinearModel(A=A, B=B, C=C, D=D, state_names=names, input_names=inputs,
                       output_names=[cm.channel_names[i] for i in out_idx],
                       output_units=[cm.channel_units[i] for i in out_idx], nb=nb, body_names=list(cm.body_names),
                       masses=masses, inertias=inertias, groups=groups)
