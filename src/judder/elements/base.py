"""The element interface shared by every element family.

An element acts between body ``i`` and body ``j`` (either may be ground) and on any further bodies
it declares (``Packed.extra_bodies``). Its compiled kernel reads the body kinematics array ``kin``
(one row per body, ground last), the state vector ``y`` (its own internal states, and the states of
other elements it declares in ``Packed.reads``), the inputs ``u`` and its parameter rows, and adds
forces and torques (ground axes, torques about each body's centre of mass) into ``F`` of its declared
bodies only; it writes its own internal-state derivatives into ``ydot`` and its outputs (forces,
deflections) into ``eout``.

What a kernel touches must be declared: the model compiler builds the Jacobian's sparsity pattern,
the grouped finite differences and the structured Newton solve from the declaration, and an
undeclared body or state gets a silently wrong Jacobian. The compiler writes the declared body
indices (``body_slots``) and state indices (``read_slots``) into the family's ``ip`` columns, so the
kernel reads them from there (``kin[ip[e, N_COMMON + slot]]``, ``y[ip[e, N_COMMON + slot]]``).

Kernel signature (all families, so the model compiler can call any of them):
    kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout)
``ip``: int64[n, :] rows whose first columns are COMMON (below); ``fp``: float64[n, :];
``tab``: one float64 array for every element's tables (splines), addressed by offsets in ``ip``.

A family registers a ``Family`` in ``judder.elements.registry``; no integrator code changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

# columns of ip common to all families
IP_BI, IP_BJ, IP_STATE, IP_OUT = 0, 1, 2, 3
N_COMMON = 4

# layout of a row of kin
K_R, K_ROT, K_V, K_WG, K_WB = 0, 3, 12, 15, 18
N_KIN = 21


class Layout:
    """Named fields of a family's float (or int) parameter row, in order: ``Layout(point_i=3, k=1)``
    gives each field's offset as an attribute (``L.k == 3``) and the row's ``size``. A kernel reads
    ``fp[e, O_K]`` with ``O_K = L.k`` a module constant (Numba folds it), ``pack`` builds the row
    with ``L.row(point_i=..., k=...)``, which checks every field's length: no literal offsets."""

    def __init__(self, **sizes: int):
        self.sizes = dict(sizes)
        o = 0
        for name, n in sizes.items():
            setattr(self, name, o)
            o += n
        self.size = o

    def row(self, **values) -> list[float]:
        if set(values) != set(self.sizes):
            raise ValueError(f"layout fields {sorted(self.sizes)}, got {sorted(values)}")
        out: list[float] = []
        for name, n in self.sizes.items():
            v = values[name]
            v = list(np.ravel(v)) if np.ndim(v) else [v]
            if len(v) != n:
                raise ValueError(f"layout field {name!r} takes {n} values, got {len(v)}")
            out += [float(x) for x in v]
        return out


@dataclass
class Packed:
    """One element after packing: its family parameter rows and what it adds to the model."""
    ip: list[int]                      # family columns (after the common ones)
    fp: list[float]
    n_states: int = 0
    state_names: list[str] = field(default_factory=list)
    y0: list[float] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    output_units: list[str] = field(default_factory=list)
    tab: list[float] = field(default_factory=list)   # appended to the model table; ip may hold offsets
    tab_slots: list[int] = field(default_factory=list)  # indices into ip that hold offsets into tab
    nonsmooth: bool = False
    # Newton scale (absolute) per internal state; empty: 1e-8 x state_typical (a displacement in m:
    # 1e-8 m). Angles give 1e-8 m over their lever arm, so their convergence means the same point
    # motion as a body's.
    state_scales: list[float] = field(default_factory=list)
    # unit and typical magnitude of each internal state (empty: "m" and 1.0, a length). The typical
    # magnitude sets the finite-difference step (1.5e-8 x max(|y|, typical)), the linearisation's
    # step and the default Newton scale: a pressure in Pa is ~1e6, not 1.
    state_units: list[str] = field(default_factory=list)
    state_typical: list[float] = field(default_factory=list)
    # further bodies the kernel touches (names or indices), each written by the compiler into the
    # family ip column body_slots[k]
    extra_bodies: list = field(default_factory=list)
    body_slots: list[int] = field(default_factory=list)
    # internal states of other elements the kernel reads, as "element.state", each written by the
    # compiler (as a state index) into the family ip column read_slots[k]
    reads: list[str] = field(default_factory=list)
    read_slots: list[int] = field(default_factory=list)
    # a scalar force law F(q, q') whose slopes jump (a tooth contact closing, a friction breaking
    # away): (own state s, outputs q, q', dF/dq, dF/dq' as local indices, -1 for a slope that is
    # always 0, the fp column of a force added to F, 0 in the model), or a list of such laws. The
    # element acts on the bodies only through them: the integrator then tracks each law's slopes in
    # the Newton matrix between Jacobians (docs/architecture.md, "Switching laws in the Newton matrix")
    tangent: tuple[int, int, int, int, int, int] | list[tuple[int, int, int, int, int, int]] | None = None
    # False: i and j are not two ends of a connector (an element that only owns states or acts
    # through its extra bodies, such as a hydraulic chamber): i == j is then allowed
    connects: bool = True


@dataclass
class Family:
    name: str
    tags: tuple[str, ...]              # values of `type` in model files
    schema: Any                        # pydantic model class (or a Union of them)
    kernel: Callable                   # numba kernel with the signature above
    pack: Callable[[Any, "PackContext"], Packed]
    n_ip: int                          # family columns of ip
    n_fp: int
    doc: str = ""
    # what the family is in a vehicle (``judder.vehicle.view``): "tyre" (the spec gives ``wheel``,
    # ``spin_axis``, ``forward``; outputs ``Fz`` and ``Re``), "brake" (``i`` the knuckle, ``j`` the
    # wheel, ``input``/``scale``/``value``/``btv``; outputs ``theta``, ``torque``, ``capacity``,
    # ``spin_rate``) or None; tests/test_element_contract.py checks each declared role
    role: str | None = None
    # True: the kernel takes a trailing argument ``loc``, the integrator's step context, and solves
    # its own internal states over the step (local integration, docs/architecture.md): with
    # loc[0] = beta > 0 each state z obeys the BDF equation z - a - beta z'(z, bodies) = 0, a =
    # loc[1 + index of z]; the kernel solves it at the bodies' present motion, uses the solution in
    # its forces and writes z' = (z - a) / beta. loc[0] = 0 (statics, linearisation, references):
    # the states are ordinary ODE states read from y.
    local: bool = False
    # with ``local``: its states are solved over the step whatever ``simulation.local_integration``
    # says (many states faster than any step, which the global Newton should never see: the brush
    # tyre's tread)
    always_local: bool = False


class PackContext:
    """What a family's ``pack`` needs from the model: body indices, design poses, points and frames."""

    def __init__(self, model, body_index: dict[str, int], poses: dict[str, tuple[np.ndarray, np.ndarray]],
                 input_index: dict[str, int], element_name: str):
        self.model = model
        self.body_index = body_index
        self.poses = poses              # body -> (com in ground, R0 body->ground) at design pose
        self.input_index = input_index
        self.element_name = element_name

    def body(self, name: str) -> int:
        return self.body_index[name]

    def point(self, ref) -> np.ndarray:
        """A point in ground at the design pose, from coordinates or ``"body.marker"``."""
        from judder.errors import ModelError
        if isinstance(ref, str):
            body, _, marker = ref.rpartition(".")
            b = self.model.bodies.get(body)
            if b is None or marker not in b.markers:
                raise ModelError(f"unknown marker {ref!r}", field=f"elements.{self.element_name}")
            return np.asarray(b.markers[marker].position, float)
        return np.asarray(ref, float)

    def local_point(self, body: str, p_ground: np.ndarray) -> np.ndarray:
        c, R0 = self.poses[body]
        return R0.T @ (np.asarray(p_ground, float) - c)

    def local_frame(self, body: str, A_ground: np.ndarray) -> np.ndarray:
        return self.poses[body][1].T @ A_ground

    def line(self, spec) -> tuple[np.ndarray, np.ndarray, float]:
        """End points (ground, design pose) and length of a point-to-point element (``point_i`` on
        ``i``, ``point_j`` on ``j``); coincident points are an error (no line of action)."""
        from judder.errors import ModelError
        pi, pj = self.point(spec.point_i), self.point(spec.point_j)
        L = float(np.linalg.norm(pj - pi))
        if L < 1e-9:
            raise ModelError("point_i and point_j coincide: the line of action is undefined",
                             field=f"elements.{self.element_name}")
        return pi, pj, L

    @staticmethod
    def free_length(spec, L: float) -> float:
        """Free length of a spring: ``free_length``, or from a compression ``preload`` at the design
        length ``L``, or ``L`` (unloaded at the design pose)."""
        if spec.free_length is not None:
            return spec.free_length
        if spec.preload is not None:
            return L + spec.preload / spec.stiffness
        return L

    def input(self, name: str) -> int:
        return self.input_index[name]
