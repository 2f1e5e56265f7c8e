"""Linearisation about an operating point: dx/dt = A x + B du, z = C x + D du.

Reduced coordinates, so quaternion normalisation adds no spurious modes: per body a displacement
and a rotation vector in body axes (``phi``, q = q_ref * exp(phi)), then per body the velocity and
the angular velocity (body axes), then the elements' internal states. The rotation-vector rate is
``J_r(phi)^-1 w``, which matters about a spinning operating point (a rolling wheel).
Derivatives by central differences of the compiled right-hand side and sensors.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError
from judder.mbs.bodies import NBS
from judder.mbs.compile import CompiledModel
from judder.solve.statics import perturb_pose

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


def linearize(cm: CompiledModel, y_ref: np.ndarray | None = None, t: float = 0.0,
              inputs: list[str] | None = None, outputs: list[str] | None = None) -> LinearModel:
    """Linear model about ``y_ref`` (default the model's initial state) for the named inputs (default
    all) and sensor channels (default all)."""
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

    steps = fd_steps(cm)
    x0 = np.zeros(n)
    du0 = np.zeros(nu)
    A = np.empty((n, n))
    C = np.empty((len(out_idx), n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = steps[j]
        A[:, j] = (F(x0 + e, du0) - F(x0 - e, du0)) / (2 * steps[j])
        if out_idx:
            C[:, j] = (G(x0 + e, du0) - G(x0 - e, du0)) / (2 * steps[j])
    B = np.empty((n, len(in_idx)))
    D = np.empty((len(out_idx), len(in_idx)))
    for k, ik in enumerate(in_idx):
        scale = 1e-6
        e = np.zeros(nu)
        e[ik] = scale
        B[:, k] = (F(x0, du0 + e) - F(x0, du0 - e)) / (2 * scale)
        if out_idx:
            D[:, k] = (G(x0, du0 + e) - G(x0, du0 - e)) / (2 * scale)
    names = [f"{b}.{s}" for b in cm.body_names for s in POS_NAMES]
    names += [f"{b}.{s}" for b in cm.body_names for s in VEL_NAMES]
    names += cm.state_names[NBS * nb:]
    groups = [(f"{b} (pose)", 6 * k, 6 * k + 6) for k, b in enumerate(cm.body_names)]
    groups += [(f"{b} (velocity)", 6 * nb + 6 * k, 6 * nb + 6 * k + 6) for k, b in enumerate(cm.body_names)]
    for e in cm.elements:
        if e.states.stop > e.states.start:
            s0 = e.states.start - NBS * nb + 12 * nb
            groups.append((e.name, s0, s0 + e.states.stop - e.states.start))
    bp = cm.M.bodies
    return LinearModel(A=A, B=B, C=C, D=D, state_names=names, input_names=inputs,
                       output_names=[cm.channel_names[i] for i in out_idx],
                       output_units=[cm.channel_units[i] for i in out_idx], nb=nb, body_names=list(cm.body_names),
                       masses=bp[:nb, 0].copy(), inertias=bp[:nb, 1:10].reshape(nb, 3, 3).copy(), groups=groups)
