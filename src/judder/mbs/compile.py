"""The model compiler: from a model description to flat arrays, a named state layout, the
Jacobian's sparsity pattern and the compiled right-hand side ``f(t, y, u)``.

State layout: 13 states per body (r, q, v, w), bodies in description order, then the internal states
of the elements, family by family in registry order. ``CompiledModel.state_names`` names each one
(``chassis.r_x``, ``chassis.q_w``, ``gbush_fl.z_x``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.elements.base import N_COMMON, N_KIN, PackContext
from judder.elements.registry import families, family_of
from judder.errors import ModelError
from judder.mbs import aot
from judder.mbs.arrays import JacobianGroups, ModelArrays
from judder.mbs.bodies import NBP, NBS, massless_row
from judder.mbs.codegen import compiled_module
from judder.mbs.rotations import matrix_to_quat
from judder.mbs.signals import pack_signals
from judder.model.schema import GROUND, BodySensor, ElementSensor, MarkerSensor, Model, RelativeSensor

BODY_STATE_NAMES = ["r_x", "r_y", "r_z", "q_w", "q_x", "q_y", "q_z", "v_x", "v_y", "v_z",
                    "w_x", "w_y", "w_z"]
# Newton scale (absolute) per body state: position 10 nm, velocity 1 um/s at the points of the
# body; rotations and angular velocities get those divided by the body's radius of gyration, so a
# 7 mm pinion and a 0.6 m car body are converged to the same point motion (see _body_sc)
_SC_POS = 1e-8
_SC_VEL = 1e-6
_BODY_TYP = np.ones(NBS)
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


_BODY_UNITS = ["m"] * 3 + [""] * 4 + ["m/s"] * 3 + ["rad/s"] * 3


@dataclass
class ElementInfo:
    name: str
    family: str
    bodies: tuple[int, ...]        # every body the element touches: i, j, then its extra bodies
    states: slice
    outputs: slice
    output_names: list[str]
    nonsmooth: bool = False
    reads: tuple[int, ...] = ()    # indices of other elements' states its kernel reads


@dataclass
class StateBlock:
    """Internal states the Newton solve eliminates together (contiguous): one element's, or those
    of elements that read each other's states; ``bodies``: every body whose columns their rows
    depend on or whose rows depend on them (the owners' and the readers' bodies; ground included)."""
    states: slice
    bodies: tuple[int, ...]


@dataclass
class CompiledModel:
    """Everything the solvers need, as arrays, plus names to turn them back into results."""
    model: Model
    file: str | None
    nb: int
    body_names: list[str]
    n: int
    state_names: list[str]
    y0: np.ndarray
    M: tuple
    input_names: list[str]
    input_units: list[str]
    elements: list[ElementInfo]
    channel_names: list[str]
    channel_units: list[str]
    chi: np.ndarray
    chf: np.ndarray
    pattern: np.ndarray            # bool (n, n): J[i, j] may be non-zero
    cptr: np.ndarray
    cidx: np.ndarray
    rptr: np.ndarray
    ridx: np.ndarray
    typ: np.ndarray
    sc: np.ndarray
    n_out: int
    model_hash: str
    JG: tuple = ()                 # sub-models for the grouped Jacobian (see _jacobian_groups)
    extra: dict = field(default_factory=dict)
    state_units: list[str] = field(default_factory=list)
    state_blocks: list[StateBlock] = field(default_factory=list)
    # internal states the time integrator may leave to their elements (families with ``local``;
    # a state another element reads stays global): docs/architecture.md, "Local integration"
    local_states: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # those of them solved locally even without ``local_integration`` (``Family.always_local``)
    always_local_states: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    # (m, 7) per tracked scalar law (Packed.tangent): state s, outputs q, q', dF/dq, dF/dq', element
    # row, the fp column of its force offset
    tangents: np.ndarray = field(default_factory=lambda: np.zeros((0, 7), dtype=np.int64))

    # -- compiled functions -------------------------------------------------------------------
    @property
    def code(self):
        return compiled_module()

    def entry(self, name: str, args: tuple):
        """Entry point ``name`` of the compiled code for ``args``: the ahead-of-time build's when
        it was built for their types (no Numba in the process), else the JIT's (judder.mbs.aot)."""
        return aot.entry(name, args) or getattr(self.code, name)

    def call(self, name: str, *args):
        """Entry point ``name`` called on ``args`` (``entry``)."""
        return self.entry(name, args)(*args)

    def work(self) -> tuple:
        """Fresh work arrays (kin, F, eout, loc, u) for one thread of evaluation. ``loc``: the step
        context of local integration (loc[0] = beta, 0 off; loc[1 + i] = a_i), off here."""
        return (np.zeros((self.nb + 1, N_KIN)), np.zeros((self.nb + 1, 6)), np.zeros(max(self.n_out, 1)),
                np.zeros(self.n + 1), np.zeros(max(len(self.input_names), 1)))

    def f(self, t: float, y: np.ndarray, du: np.ndarray | None = None, W=None) -> np.ndarray:
        """dy/dt at (t, y) with the inputs' signals plus an optional offset ``du``."""
        out = np.empty(self.n)
        self.call("f_eval", float(t), np.ascontiguousarray(y, dtype=float), self.M, W or self.work(),
                   np.zeros(0) if du is None else np.asarray(du, float), out)
        return out

    def jacobian(self, t: float, y: np.ndarray, W=None) -> np.ndarray:
        y = np.ascontiguousarray(y, dtype=float)
        W = W or self.work()
        du = np.zeros(0)
        f0 = np.empty(self.n)
        self.call("f_eval", float(t), y, self.M, W, du, f0)
        J = np.zeros((self.n, self.n))      # zeros outside the pattern (kernels.jacobian)
        self.call("jacobian", float(t), y, self.M, W, du, f0, self.typ, self.cptr, self.cidx, self.rptr,
                   self.ridx, self.JG, J)
        return J

    def sensors(self, t: float, y: np.ndarray, du: np.ndarray | None = None, W=None) -> np.ndarray:
        out = np.empty(len(self.channel_names))
        ydot = np.empty(self.n)
        self.call("sensors_eval", float(t), np.ascontiguousarray(y, float), self.M, W or self.work(),
                   np.zeros(0) if du is None else np.asarray(du, float), ydot, self.chi, self.chf, out)
        return out

    def element_outputs(self, t: float, y: np.ndarray, W=None) -> np.ndarray:
        W = W or self.work()
        self.f(t, y, W=W)
        return W[2].copy()

    def body_slice(self, name: str) -> slice:
        b = self.body_names.index(name)
        return slice(NBS * b, NBS * b + NBS)

    def state_index(self, name: str) -> int:
        return self.state_names.index(name)

    def owner_of_state(self, i: int) -> str:
        """Body or element owning state i (for error messages)."""
        if i < NBS * self.nb:
            return f"body {self.body_names[i // NBS]}"
        for e in self.elements:
            if e.states.start <= i < e.states.stop:
                return f"element {e.name}"
        return f"state {i}"

    def culprit(self, t: float, y: np.ndarray, i: int) -> str:
        """The element most likely responsible for a failure at state i: the state's element, or the
        element on that body with the largest force output."""
        if i >= NBS * self.nb:
            return self.owner_of_state(i).removeprefix("element ")
        b = i // NBS
        try:
            eo = self.element_outputs(t, y)
        except Exception:  # the state may be beyond repair
            eo = np.zeros(self.n_out)
        best, val = None, -1.0
        for e in self.elements:
            if b in e.bodies:
                v = float(np.nanmax(np.abs(eo[e.outputs]))) if e.outputs.stop > e.outputs.start else 0.0
                if not np.isfinite(v):
                    v = np.inf
                if v > val:
                    best, val = e.name, v
        return best or f"body {self.body_names[b]}"


def _pose(body) -> tuple[np.ndarray, np.ndarray]:
    R0 = body.orientation.matrix() if body.orientation is not None else np.eye(3)
    return np.asarray(body.com, float), R0


def _body_sc(bp: np.ndarray) -> np.ndarray:
    """Newton scales of the body states from mass and body-axis inertia (bp rows). Quaternion
    components mix the axes as a body turns, so they take the largest radius (the tightest)."""
    out = []
    for row in bp:
        m = row[0]
        rho = np.sqrt(np.maximum(row[[1, 5, 9]], 1e-300) / m) if m > 0 else np.ones(3)
        rho = np.clip(rho, 1e-3, 10.0)
        out.append(np.concatenate([[_SC_POS] * 3, [0.5 * _SC_POS / rho.max()] * 4, [_SC_VEL] * 3, _SC_VEL / rho]))
    return np.concatenate(out) if out else np.zeros(0)


def _colour(pattern: np.ndarray):
    """Greedy colouring of columns so that no two columns of one colour share a row: each column,
    most rows first, takes the lowest colour none of whose columns has one of its rows. One row
    lookup per column over a rows x colours table (a test per colour took `judder validate` of the
    car 0.015 s; the colours are the same)."""
    n = pattern.shape[0]
    rows_of = [np.flatnonzero(pattern[:, j]) for j in range(n)]
    colour = -np.ones(n, dtype=np.int64)
    used = np.zeros((n, 16), dtype=bool)        # used[r, c]: a column of colour c has row r
    ncol = 0
    order = np.argsort([-len(r) for r in rows_of], kind="stable")
    for j in order:
        r = rows_of[j]
        free = np.flatnonzero(~used[r, :ncol].any(axis=0))
        c = int(free[0]) if free.size else ncol
        if c == ncol:
            ncol += 1
            if ncol > used.shape[1]:
                used = np.concatenate([used, np.zeros_like(used)], axis=1)
        used[r, c] = True
        colour[j] = c
    cidx = np.concatenate([np.flatnonzero(colour == c) for c in range(ncol)]).astype(np.int64)
    cptr = np.zeros(ncol + 1, dtype=np.int64)
    cptr[1:] = np.cumsum([np.count_nonzero(colour == c) for c in range(ncol)])
    rptr = np.zeros(n + 1, dtype=np.int64)
    rptr[1:] = np.cumsum([len(r) for r in rows_of])
    ridx = np.concatenate(rows_of).astype(np.int64) if n else np.zeros(0, np.int64)
    return cptr, cidx, rptr, ridx


def model_hash(model: Model) -> str:
    from judder.model.load import model_hash as canonical_hash
    return canonical_hash(model)


def compile_model(model: Model, file: str | None = None, jacobian: str = "auto") -> CompiledModel:
    """Compile a validated model description. ``jacobian``: "auto" (grouped finite differences when
    they are cheaper than the coloured ones), "grouped" or "coloured" (for tests)."""
    body_names = list(model.bodies)
    nb = len(body_names)
    bidx = {name: k for k, name in enumerate(body_names)}
    bidx[GROUND] = nb
    poses = {name: _pose(b) for name, b in model.bodies.items()}
    poses[GROUND] = (np.zeros(3), np.eye(3))

    bp = np.zeros((max(nb, 1), NBP))
    y0b = np.zeros(NBS * nb)
    state_names: list[str] = []
    for k, (name, b) in enumerate(model.bodies.items()):
        c, R0 = poses[name]
        if b.is_massless:          # a zero-mass link (judder.mbs.bodies, massless_row)
            bp[k] = massless_row()
        else:
            Jm = b.inertia_matrix()
            bp[k, 0] = b.mass
            bp[k, 1:10] = Jm.ravel()
            bp[k, 10:19] = np.linalg.inv(Jm).ravel()
        o = NBS * k
        y0b[o:o + 3] = c
        y0b[o + 3:o + 7] = matrix_to_quat(R0)
        y0b[o + 7:o + 10] = b.velocity
        y0b[o + 10:o + 13] = b.angular_velocity
        state_names += [f"{name}.{s}" for s in BODY_STATE_NAMES]

    input_names = list(model.inputs)
    iidx = {n: k for k, n in enumerate(input_names)}
    si, sp, stab = pack_signals(model.inputs, file)

    # pack elements family by family (outputs in that order); states are placed afterwards
    fams = list(families().values())
    by_family: dict[str, list[tuple[str, object]]] = {f.name: [] for f in fams}
    for ename, spec in model.elements.items():
        by_family[family_of(spec.type).name].append((ename, spec))
    rng = np.zeros((len(fams), 2), dtype=np.int64)
    tab: list[float] = []
    packed: list[tuple] = []           # (name, family, Packed, family ip, bodies, output start, i, j)
    n_out = 0
    out_names_all: list[str] = []
    out_units_all: list[str] = []
    for fk, fam in enumerate(fams):
        rng[fk, 0] = len(packed)
        for ename, spec in by_family[fam.name]:
            ctx = PackContext(model, bidx, poses, iidx, ename)
            try:
                pk = fam.pack(spec, ctx)
            except ModelError as exc:
                if exc.file is None:
                    exc.file = file
                raise
            bi, bj = bidx[spec.i], bidx[spec.j]
            if bi == bj and pk.connects:
                raise ModelError(f"element connects body {spec.i!r} to itself", file=file,
                                 field=f"elements.{ename}")
            ip_f = list(pk.ip)
            for slot in pk.tab_slots:
                ip_f[slot] += len(tab)
            tab += pk.tab
            if len(ip_f) != fam.n_ip or len(pk.fp) != fam.n_fp:
                raise RuntimeError(f"family {fam.name} packed {len(ip_f)}/{len(pk.fp)} parameters, "
                                   f"declared {fam.n_ip}/{fam.n_fp}")
            bodies = _declared_bodies(pk, ip_f, bi, bj, bidx, nb, ename, file)
            packed.append((ename, fam, pk, ip_f, bodies, n_out, bi, bj))
            out_names_all += [f"{ename}.{o}" for o in pk.outputs]
            out_units_all += list(pk.output_units)
            n_out += len(pk.outputs)
        rng[fk, 1] = len(packed)
    start, reads, zgroups = _place_states(packed, NBS * nb, file)
    n = NBS * nb + sum(p[2].n_states for p in packed)
    y0 = np.concatenate([y0b, np.zeros(n - NBS * nb)])
    sc_z = np.empty(n - NBS * nb)
    typ_z = np.empty(n - NBS * nb)
    unit_z = [""] * (n - NBS * nb)
    names_z = [""] * (n - NBS * nb)
    ip_rows, fp_rows, infos = [], [], []
    for k, (ename, fam, pk, ip_f, bodies, o_out, bi, bj) in enumerate(packed):
        s0, m = start[k], pk.n_states
        for slot, q in zip(pk.read_slots, reads[k]):
            ip_f[slot] = q
        ip_rows.append([bi, bj, s0, o_out] + ip_f)
        fp_rows.append(list(pk.fp))
        infos.append(ElementInfo(ename, fam.name, bodies, slice(s0, s0 + m),
                                 slice(o_out, o_out + len(pk.outputs)), list(pk.outputs), pk.nonsmooth,
                                 reads=tuple(reads[k])))
        z = slice(s0 - NBS * nb, s0 - NBS * nb + m)
        typical = list(pk.state_typical) if pk.state_typical else [1.0] * m
        names_z[z] = [f"{ename}.{s}" for s in pk.state_names]
        y0[s0:s0 + m] = list(pk.y0) if pk.y0 else [0.0] * m
        sc_z[z] = list(pk.state_scales) if pk.state_scales else [1e-8 * t for t in typical]
        typ_z[z] = typical
        unit_z[z] = list(pk.state_units) if pk.state_units else ["m"] * m
    state_names += names_z
    wi = max([N_COMMON] + [len(r) for r in ip_rows])
    wf = max([1] + [len(r) for r in fp_rows])
    ip = np.zeros((len(ip_rows), wi), dtype=np.int64)
    fp = np.zeros((len(fp_rows), wf))
    for k, (ri, rf) in enumerate(zip(ip_rows, fp_rows)):
        ip[k, :len(ri)] = ri
        fp[k, :len(rf)] = rf
    M = ModelArrays(nb, bp, np.asarray(model.gravity, float), ip, fp, np.asarray(tab + [0.0]), rng, si, sp, stab)

    pat = sparsity(nb, n, infos)
    cptr, cidx, rptr, ridx = _colour(pat)

    # the tracked scalar laws (Packed.tangent): global state s, output indices of q, q', dF/dq, dF/dq',
    # the element's row and the fp column of its force offset
    # (-1: a slope that is always 0)
    tangents = np.asarray([[start[k] + law[0]] + [p[5] + o if o >= 0 else -1 for o in law[1:5]] + [k, law[5]]
                           for k, p in enumerate(packed) if p[2].tangent is not None
                           for law in (p[2].tangent if isinstance(p[2].tangent, list) else [p[2].tangent])],
                          dtype=np.int64).reshape(-1, 7)
    JG = _jacobian_groups(nb, n, ip, fp, rng, infos, len(cptr) - 1, jacobian, tangents)
    names, units, chi, chf = _channels(model, bidx, poses, infos, out_names_all, out_units_all, file)
    sc = np.concatenate([_body_sc(bp[:nb]), sc_z])
    typ = np.concatenate([np.tile(_BODY_TYP, nb), typ_z])
    cm = CompiledModel(model=model, file=file, nb=nb, body_names=body_names, n=n, state_names=state_names,
                       y0=y0, M=M, input_names=input_names,
                       input_units=[model.inputs[k].dimension for k in input_names], elements=infos,
                       channel_names=names, channel_units=units, chi=chi, chf=chf, pattern=pat, cptr=cptr,
                       cidx=cidx, rptr=rptr, ridx=ridx, typ=typ, sc=sc, n_out=n_out,
                       model_hash=model_hash(model), JG=JG, state_units=_BODY_UNITS * nb + unit_z,
                       state_blocks=_state_blocks(zgroups, infos, nb),
                       local_states=_local_states(packed, infos, start),
                       always_local_states=_local_states(packed, infos, start, always=True),
                       tangents=tangents)
    if any(b.is_massless for b in model.bodies.values()):
        from judder.solve.massless import support_massless
        support_massless(cm)       # a free spin of a zero-mass link damped, an unsupported one an error
    return cm


def _local_states(packed, infos, start, always: bool = False) -> np.ndarray:
    """Indices of the internal states of elements whose family solves them over the step itself,
    unless another element reads them (a reader sees y, which then lags by one Newton iterate)."""
    read = {q for info in infos for q in info.reads}
    idx = []
    for k, p in enumerate(packed):
        fam, pk = p[1], p[2]
        if fam.local and pk.n_states and (fam.always_local or not always):
            s = range(start[k], start[k] + pk.n_states)
            if not any(q in read for q in s):
                idx += list(s)
    return np.asarray(sorted(idx), dtype=np.int64)


def _declared_bodies(pk, ip_f, bi, bj, bidx, nb, ename, file) -> tuple[int, ...]:
    """i, j and the extra bodies an element declares (indices, ground = nb), the extra ones also
    written into their ip columns."""
    if len(pk.body_slots) != len(pk.extra_bodies):
        raise RuntimeError(f"element {ename}: {len(pk.extra_bodies)} extra bodies, {len(pk.body_slots)} slots")
    out = [bi] if bi == bj else [bi, bj]
    for b, slot in zip(pk.extra_bodies, pk.body_slots):
        if isinstance(b, str):
            if b not in bidx:
                raise ModelError(f"unknown body {b!r}", file=file, field=f"elements.{ename}")
            b = bidx[b]
        if not 0 <= int(b) <= nb:
            raise ModelError(f"body index {b} out of range", file=file, field=f"elements.{ename}")
        ip_f[slot] = int(b)
        if int(b) not in out:
            out.append(int(b))
    return tuple(out)


def _place_states(packed, n0, file):
    """State offsets of the packed elements, their resolved reads (state indices) and the groups of
    elements whose states are eliminated together. Elements whose states read each other's (a reader
    with states of its own) form one group, placed contiguously at its first member; without such
    reads every element keeps the family-by-family order."""
    names = {p[0]: k for k, p in enumerate(packed)}
    parent = list(range(len(packed)))

    def root(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    targets: list[list[tuple[int, int]]] = []
    for k, (ename, _fam, pk, *_rest) in enumerate(packed):
        if len(pk.read_slots) != len(pk.reads):
            raise RuntimeError(f"element {ename}: {len(pk.reads)} reads, {len(pk.read_slots)} slots")
        t = []
        for ref in pk.reads:
            owner, _, state = ref.rpartition(".")
            o = names.get(owner)
            if o is None:
                raise ModelError(f"reads the state {ref!r} of an unknown element {owner!r}", file=file,
                                 field=f"elements.{ename}")
            if state not in packed[o][2].state_names:
                raise ModelError(f"reads {ref!r}, but element {owner!r} has the states "
                                 f"{packed[o][2].state_names}", file=file, field=f"elements.{ename}")
            t.append((o, packed[o][2].state_names.index(state)))
            if pk.n_states > 0:
                parent[root(k)] = root(o)
        targets.append(t)
    start = [0] * len(packed)
    groups: list[list[int]] = []
    placed = set()
    nxt = n0
    for k, p in enumerate(packed):
        if p[2].n_states == 0 or k in placed:
            if p[2].n_states == 0:
                start[k] = nxt
            continue
        g = [e for e in range(len(packed)) if packed[e][2].n_states > 0 and root(e) == root(k)]
        for e in g:
            start[e] = nxt
            nxt += packed[e][2].n_states
            placed.add(e)
        groups.append(g)
    reads = [[start[o] + q for o, q in t] for t in targets]
    return start, reads, groups


def _state_blocks(groups, infos, nb) -> list[StateBlock]:
    """The Newton solve's blocks of internal states (see StateBlock)."""
    out = []
    for g in groups:
        s0 = min(infos[e].states.start for e in g)
        s1 = max(infos[e].states.stop for e in g)
        bodies = list(infos[g[0]].bodies) if len(g) == 1 else []
        for e in g:
            bodies += [b for b in infos[e].bodies if b not in bodies]
        for r in infos:             # the readers' bodies: their rows depend on these states
            if any(s0 <= q < s1 for q in r.reads):
                bodies += [b for b in r.bodies if b not in bodies and b < nb]
        out.append(StateBlock(slice(s0, s1), tuple(bodies)))
    return out


def sparsity(nb: int, n: int, infos: list[ElementInfo]) -> np.ndarray:
    """J[i, j] may be non-zero: each body's own block; for each element, the velocity rows of its
    bodies and its own state rows against the columns of its bodies, its own states and the states it
    reads."""
    pat = np.zeros((n, n), dtype=bool)
    for b in range(nb):
        pat[NBS * b:NBS * b + NBS, NBS * b:NBS * b + NBS] = True
    for e in infos:
        cols = [np.arange(NBS * b, NBS * b + NBS) for b in e.bodies if b < nb]
        cols.append(np.arange(e.states.start, e.states.stop))
        cols.append(np.asarray(e.reads, dtype=np.int64))
        cols = np.concatenate(cols)
        rows = [np.arange(NBS * b + 7, NBS * b + NBS) for b in e.bodies if b < nb]
        rows.append(np.arange(e.states.start, e.states.stop))
        rows = np.concatenate(rows)
        pat[np.ix_(rows, cols)] = True
    return pat


def _jacobian_groups(nb, n, ip, fp, rng, infos, ncolours, mode="auto", tangents=None):
    """Sub-models for the grouped Jacobian: per body, the rows of the elements acting on it (with its
    13 columns); per element with internal states, its own row and the rows of the elements that
    read its states (with those columns). Rows are copies (same state and output offsets);
    ``rngS[g]`` gives each family's rows of group g.

    Worth it when the coloured Jacobian needs many colours (a chassis meeting every element); for a
    small or chain-like model the coloured one is cheaper and is used (no groups)."""
    tangents = np.zeros((0, 7), dtype=np.int64) if tangents is None else tangents
    nfam = rng.shape[0]
    fam_of = np.zeros(len(ip), dtype=np.int64)
    for f in range(nfam):
        fam_of[rng[f, 0]:rng[f, 1]] = f
    groups: list[tuple[list[int], list[int]]] = []
    for b in range(nb):
        rows = [e for e in range(len(ip)) if b in infos[e].bodies]
        groups.append((rows, list(range(NBS * b, NBS * b + NBS))))
    for e, info in enumerate(infos):
        if info.states.stop > info.states.start:
            s = info.states
            rows = [r for r in range(len(ip)) if r == e or any(s.start <= q < s.stop for q in infos[r].reads)]
            groups.append((rows, list(range(s.start, s.stop))))
    # bodies each group's elements reach: their dynamics is all the group's columns can change
    touched = [sorted({b for e in rows for b in infos[e].bodies if b < nb} | ({g} if g < nb else set()))
               for g, (rows, _) in enumerate(groups)]
    # cost in (body + element) evaluations: grouped vs coloured
    grouped = sum((1 + len(c)) * (len(t) + len(r)) for (r, c), t in zip(groups, touched))
    if mode == "coloured" or (mode == "auto" and grouped >= ncolours * (nb + len(ip))):
        groups, touched = [], []
    rows_all: list[int] = []
    rngS = np.zeros((max(len(groups), 1), nfam, 2), dtype=np.int64)
    for g, (rows, _) in enumerate(groups):
        for f in range(nfam):
            rngS[g, f, 0] = len(rows_all)
            rows_all += [e for e in rows if fam_of[e] == f]
            rngS[g, f, 1] = len(rows_all)
    gptr = np.zeros(len(groups) + 1, dtype=np.int64)
    gptr[1:] = np.cumsum([len(c) for _, c in groups])
    gcols = np.asarray([c for _, cols in groups for c in cols], dtype=np.int64)
    gbptr = np.zeros(len(groups) + 1, dtype=np.int64)
    gbptr[1:] = np.cumsum([len(t) for t in touched])
    gbidx = np.asarray([b for t in touched for b in t], dtype=np.int64)
    ipS = ip[rows_all] if rows_all else ip[:0]
    fpS = fp[rows_all] if rows_all else fp[:0]
    tq = np.ascontiguousarray(tangents[:, 1:3])
    return JacobianGroups(np.ascontiguousarray(ipS), np.ascontiguousarray(fpS), rngS, gptr, gcols, gbptr, gbidx,
                          tq, np.zeros((len(tq), 2, n)))


_QUNITS = {"pos": "m", "vel": "m/s", "acc": "m/s^2", "angvel": "rad/s", "angacc": "rad/s^2"}
_QKIND = {"pos": 0, "vel": 1, "acc": 2, "angvel": 3, "angacc": 4}


def _channels(model, bidx, poses, infos, out_names, out_units, file):
    """Sensor channel table: chi (kind, body, body2, frame, index, 0), chf (s1, s2, direction)."""
    names, units, chi, chf = [], [], [], []

    def point(ref, sname):
        if isinstance(ref, str):
            body, _, marker = ref.rpartition(".")
            b = model.bodies.get(body)
            if b is None or marker not in b.markers:
                raise ModelError(f"unknown marker {ref!r}", file=file, field=f"sensors.{sname}.point")
            return np.asarray(b.markers[marker].position, float)
        return np.asarray(ref, float)

    def local(body, p):
        c, R0 = poses[body]
        return R0.T @ (p - c)

    for sname, s in model.sensors.items():
        if isinstance(s, MarkerSensor):
            sl = local(s.body, point(s.point, sname))
            dirs = dict(AXES)
            dirs.update({k: tuple(np.asarray(v) / np.linalg.norm(v)) for k, v in s.directions.items()})
            for q in s.quantities:
                for dn, d in dirs.items():
                    names.append(f"{sname}.{q}_{dn}")
                    units.append(_QUNITS[q])
                    chi.append([_QKIND[q], bidx[s.body], 0, 1 if s.frame == "body" else 0, 0, 0])
                    chf.append([*sl, 0, 0, 0, *d])
        elif isinstance(s, RelativeSensor):
            si_ = local(s.i, point(s.point_i, sname))
            sj_ = local(s.j, point(s.point_j, sname))
            for q, kind, unit in (("disp", 5, "m"), ("vel", 6, "m/s")):
                for dn, d in AXES.items():
                    names.append(f"{sname}.{q}_{dn}")
                    units.append(unit)
                    chi.append([kind, bidx[s.i], bidx[s.j], 1 if s.frame == "i" else 0, 0, 0])
                    chf.append([*si_, *sj_, *d])
        elif isinstance(s, ElementSensor):
            e = next(x for x in infos if x.name == s.element)
            for k, oname in enumerate(e.output_names):
                names.append(f"{sname}.{oname}")
                units.append(out_units[e.outputs.start + k])
                chi.append([7, 0, 0, 0, e.outputs.start + k, 0])
                chf.append([0.0] * 9)
        elif isinstance(s, BodySensor):
            b = bidx[s.body]
            for q, kind in (("pos", 0), ("vel", 1), ("acc", 2)):   # acceleration from the equations of motion
                for dn, d in AXES.items():
                    names.append(f"{sname}.{q}_{dn}")
                    units.append(_QUNITS[q])
                    chi.append([kind, b, 0, 0, 0, 0])
                    chf.append([0, 0, 0, 0, 0, 0, *d])
            for k, q in enumerate(("roll", "pitch", "yaw")):
                names.append(f"{sname}.{q}")
                units.append("rad")
                chi.append([9, b, 0, 0, k, 0])
                chf.append([0.0] * 9)
            for dn, d in AXES.items():
                names.append(f"{sname}.angvel_{dn}")
                units.append("rad/s")
                chi.append([3, b, 0, 1, 0, 0])
                chf.append([0, 0, 0, 0, 0, 0, *d])
    chi_a = np.asarray(chi, dtype=np.int64).reshape(-1, 6)
    chf_a = np.asarray(chf, dtype=float).reshape(-1, 9)
    return names, units, chi_a, chf_a
