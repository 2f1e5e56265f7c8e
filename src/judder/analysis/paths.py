"""Transfer path analysis about an operating point: how much each path (a bushing, a tie rod, a rack
mount, the column) carries of a target response, ``contribution_i(w) = T_i(w) F_i(w)``.

The paths are elements that cut the model in two: the *receiver* (the bodies the target sensor is on
and everything joined to them by other elements) and the *source* (the rest; ground counts as
neither). With the linear model about the operating point (``judder.solve.linearize``, input u,
state x, target z):

- ``F_i(w)``: the wrench path i puts on its receiver body per unit input, from the coupled model:
  force (ground axes) and torque about the body's centre of mass (body axes), linearised by central
  differences of that element alone, ``dF_i = K_i x + L_i u``;
- the receiver alone: its rows of ``A`` minus every path's share (the path wrenches' derivatives
  mapped through mass and inertia), restricted to the receiver's states; ``T_i(w)`` is the target's
  response to a unit wrench component of path i on that receiver. A torque taken in body axes keeps
  the geometric terms of a preloaded path (lever arm turning under a static force) inside ``F_i``.

By linear superposition the contributions (plus the input's direct part on the receiver, if any)
add up to the coupled FRF exactly; ``closure`` reports how closely (round-off, about 1e-10).
Reduced here: linear, about one operating point (the nonlinear bushes, backlash and friction as
linearised there); the classical measured-TPA variants (blocked forces, matrix inversion from
operational data) are not offered.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from judder.analysis.linear import apply_resolvent
from judder.errors import ModelError
from judder.mbs.bodies import NBS, massless_bodies
from judder.mbs.compile import CompiledModel
from judder.solve.linearize import LinearModel, full_central, full_steps, linearize, reduction, state_map
from judder.units import SI_UNITS

COMPONENTS = ["fx", "fy", "fz", "tx", "ty", "tz"]


@dataclass
class PathAnalysis:
    frequency_hz: np.ndarray
    input: str
    output: str
    output_unit: str
    input_unit: str
    total: np.ndarray                         # coupled FRF z/u (nf,)
    contributions: dict[str, np.ndarray]      # path -> (nf,) complex, summed over its components
    components: dict[str, np.ndarray]         # path -> (nf, 6) per wrench component
    forces: dict[str, np.ndarray]             # path -> (nf, 6) wrench on the receiver per unit input
    direct: np.ndarray                        # the input acting on the receiver itself (nf,)
    receiver: list[str]                       # receiver bodies
    receiver_body: dict[str, str]             # path -> the receiver body it acts on
    closure: float                            # max |sum - total| / max |total|
    notes: list[str] = field(default_factory=list)

    def ranking(self) -> list[tuple[str, float]]:
        """Paths by the RMS over the frequency band of their contribution, largest first."""
        r = {p: float(np.sqrt(np.mean(np.abs(c) ** 2))) for p, c in self.contributions.items()}
        return sorted(r.items(), key=lambda kv: -kv[1])

    def to_dict(self) -> dict:
        def cplx(a):
            return {"magnitude": np.abs(a).tolist(), "phase_deg": np.degrees(np.angle(a)).tolist()}
        return {"input": self.input, "output": self.output, "unit": f"{self.output_unit}/{self.input_unit}",
                "frequency_hz": self.frequency_hz.tolist(), "total": cplx(self.total),
                "direct": cplx(self.direct), "receiver": self.receiver, "closure": self.closure,
                "ranking": [{"path": p, "rms": v} for p, v in self.ranking()],
                "paths": {p: {"receiver_body": self.receiver_body[p], "contribution": cplx(c),
                              "components": {k: cplx(self.components[p][:, j]) for j, k in enumerate(COMPONENTS)},
                              "force_per_input": {k: cplx(self.forces[p][:, j]) for j, k in enumerate(COMPONENTS)}}
                          for p, c in self.contributions.items()},
                "notes": self.notes}


def cut_around(cm: CompiledModel, bodies: list[str]) -> list[str]:
    """The elements joining the given (source) bodies to the other bodies: the paths of a cut."""
    missing = [b for b in bodies if b not in cm.body_names]
    if missing:
        raise ModelError(f"unknown bodies {missing}", field="source")
    src = {cm.body_names.index(b) for b in bodies}
    nb = cm.nb
    out = []
    for e in cm.elements:
        # an element crosses the cut when its bodies lie on both sides (any number of bodies: a
        # hydraulic chamber spans all its cylinders' bodies)
        inside = {b in src for b in e.bodies if b < nb}
        if len(inside) == 2:
            out.append(e.name)
    return out


def _components(nb: int, edges: list[tuple[int, ...]]) -> np.ndarray:
    """Connected component label of each body through the given elements' bodies (ground excluded):
    an element joins all of its bodies (two for a connector, more for one with extra bodies, such as
    a hydraulic chamber or cylinder)."""
    chains = [[b for b in bs if b < nb] for bs in edges]
    pairs = np.array([(a, b) for bs in chains for a, b in zip(bs, bs[1:])], dtype=int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(nb, nb))
    return connected_components(graph, directed=False)[1]


def _one_element_model(cm: CompiledModel, k: int) -> tuple:
    """The model arrays with element k alone and no gravity: f then gives that element's share."""
    rng = np.zeros_like(cm.M.rng)
    for f in range(rng.shape[0]):
        if cm.M.rng[f, 0] <= k < cm.M.rng[f, 1]:
            rng[f] = (k, k + 1)
    return cm.M._replace(rng=rng, gravity=np.zeros(3))


def _wrench(cm, M1, b, t, y, du, W):
    """Force (ground) and torque (body axes, about the centre of mass) of the one element in M1 on
    body b: mass and inertia times the accelerations it alone gives, the gyroscopic term removed."""
    out = np.empty(cm.n)
    cm.call("f_eval", float(t), np.ascontiguousarray(y), M1, W, du, out)
    o = NBS * b
    bp = cm.M.bodies
    J = bp[b, 1:10].reshape(3, 3)
    w = y[o + 10:o + 13]
    return np.concatenate([bp[b, 0] * out[o + 7:o + 10], J @ out[o + 10:o + 13] + np.cross(w, J @ w)])


def _output_rate_sensitivity(cm, y_ref, t, ch, bodies, n, W) -> np.ndarray:
    """(1, n): derivative of sensor channel ``ch`` at ``y_ref`` with respect to the reduced rates of
    the given bodies' velocities (v in ground, w in body axes), the state held."""
    nb = cm.nb
    yd = cm.f(t, y_ref, W=W)                 # also leaves the kinematics and element outputs in W
    out = np.empty(len(cm.channel_names))
    Hd = np.zeros((1, n))
    for b in bodies:
        for k in range(6):
            i = NBS * b + 7 + k
            vals = []
            for sgn in (1.0, -1.0):
                ydp = yd.copy()
                ydp[i] += sgn
                cm.call("sensors_of", y_ref, W, ydp, cm.chi, cm.chf, out)
                vals.append(out[ch])
            Hd[0, 6 * nb + 6 * b + k] = 0.5 * (vals[0] - vals[1])    # exact: sensors are affine in ydot
    return Hd


def transfer_paths(cm: CompiledModel, y_ref: np.ndarray, input_name: str, output: str, paths: list[str],
                   freqs_hz, t: float = 0.0, lin: LinearModel | None = None,
                   spin: dict | None = None) -> PathAnalysis:
    """Contributions of the ``paths`` (element names) to the FRF from ``input_name`` to the sensor
    channel ``output`` about the state ``y_ref`` (e.g. static equilibrium). ``lin``: the linear model
    about ``y_ref`` (default: ``linearize`` there, with ``spin``: see ``linearize``; about a rolling
    car ``VehicleView.spin(y_ref)``)."""
    f = np.asarray(freqs_hz, float)
    if f.ndim != 1 or not len(f) or np.any(f <= 0):
        raise ModelError("frequencies must be a non-empty list of positive values [Hz]", field="frequency")
    names = [e.name for e in cm.elements]
    bad = [p for p in paths if p not in names]
    if bad:
        raise ModelError(f"unknown path elements {bad}", field="paths")
    if not paths:
        raise ModelError("no path elements given", field="paths")
    pset = set(paths)
    # a zero-mass link's velocity is condensed out of the linear model (v_a = L x_r): a path at it
    # has no force share of its own (the link passes it on) and its linearised wrench would miss L
    light = set(massless_bodies(cm.M.bodies, cm.nb).tolist())
    for e in cm.elements:
        if e.name in pset and light.intersection(e.bodies):
            link = cm.body_names[min(light.intersection(e.bodies))]
            raise ModelError(f"path {e.name!r} acts on the zero-mass link {link!r}; transfer paths need bodies "
                             "with mass on both sides: cut at the elements joining the link to them", field="paths")
    lin = lin or linearize(cm, y_ref, t, inputs=[input_name], outputs=[output], spin=spin)
    nb, n = cm.nb, lin.n
    A, B, C, D = lin.A, lin.B[:, [0]], lin.C[[0]], lin.D[[0]][:, [0]]
    comp = _components(nb, [e.bodies for e in cm.elements if e.name not in pset])
    # the target's bodies: those the sensor is on (an element output counts its element's bodies)
    ch = cm.channel_names.index(output)
    kind, b1, b2 = (int(v) for v in cm.chi[ch, :3])
    tb = sorted({b for b in ((b1, b2) if kind in (5, 6) else (b1,)) if 0 <= b < nb}) if kind != 7 else \
        sorted({b for e in cm.elements if e.outputs.start <= cm.chi[ch, 4] < e.outputs.stop
                for b in e.bodies if b < nb})
    if not tb:
        raise ModelError(f"output {output!r} is on no body", field="output")
    if len(set(comp[tb])) > 1:
        raise ModelError(f"output {output!r} reads bodies on both sides of the cut "
                         f"({[cm.body_names[b] for b in tb]})", field="paths")
    rc = comp[tb[0]]
    recv = np.flatnonzero(comp == rc)
    rbody: dict[str, int] = {}
    for e in cm.elements:
        if e.name in pset:
            sides = [b for b in e.bodies if b < nb and comp[b] == rc]
            if len(sides) != 1:
                raise ModelError(f"path {e.name!r} does not join the receiver ({cm.body_names[recv[0]]} ...) to "
                                 "another part: " + ("both its bodies are in the receiver" if len(sides) == 2
                                                     else "neither of its bodies is"), field="paths")
            rbody[e.name] = sides[0]
    # receiver states in the reduced coordinates: poses, velocities, non-path elements' states
    in_recv = np.zeros(n, bool)
    for b in recv:
        in_recv[6 * b:6 * b + 6] = True
        in_recv[6 * nb + 6 * b:6 * nb + 6 * b + 6] = True
    for e in cm.elements:
        if e.states.stop > e.states.start and e.name not in pset:
            bs = [b for b in e.bodies if b < nb]
            if bs and comp[bs[0]] == rc:
                in_recv[12 * nb + e.states.start - NBS * nb:12 * nb + e.states.stop - NBS * nb] = True
    # each path's linearised wrench on its receiver body: dF = K x + L du
    full = state_map(cm, y_ref)
    hfull, Sred = full_steps(cm, y_ref), reduction(cm, y_ref)
    iu = cm.input_names.index(input_name)
    nu = len(cm.input_names)
    W = cm.work()
    K, L, G = {}, {}, {}
    for p in paths:
        k = names.index(p)
        M1 = _one_element_model(cm, k)
        b = rbody[p]

        def wr(x, du, M1=M1, b=b):
            return _wrench(cm, M1, b, t, full(x), du, W)
        x0, du0 = np.zeros(n), np.zeros(nu)
        # differenced in the full state with A's steps, so that A's receiver rows minus the path
        # shares cancel to rounding (the FRF near 0.5 Hz moves by 1e-2 for a 1e-9 change of A)
        Kp = full_central(lambda y, M1=M1, b=b, du0=du0: _wrench(cm, M1, b, t, y, du0, W), y_ref, hfull) @ Sred
        e = np.zeros(nu)
        e[iu] = 1e-6
        K[p], L[p] = Kp, ((wr(x0, du0 + e) - wr(x0, du0 - e)) / 2e-6)[:, None]
        Gp = np.zeros((n, 6))           # wrench -> receiver velocity rows (ground v, body w)
        r0 = 6 * nb + 6 * b
        Gp[r0:r0 + 3, :3] = np.eye(3) / lin.masses[b]
        Gp[r0 + 3:r0 + 6, 3:] = np.linalg.inv(lin.inertias[b])
        G[p] = Gp
    # the output's dependence on the receiver's accelerations (an acceleration sensor reads the
    # equations of motion, so through them the path forces): dz / d(velocity rates)
    Hd = _output_rate_sensitivity(cm, y_ref, t, ch, sorted(set(rbody.values())), n, W)
    Ar, Br, Cr, Dr = A.copy(), B.copy(), C.copy(), D.copy()
    for p in paths:
        Ar -= G[p] @ K[p]
        Br -= G[p] @ L[p]
        Cr -= Hd @ G[p] @ K[p]
        Dr -= Hd @ G[p] @ L[p]
    R, S = np.flatnonzero(in_recv), np.flatnonzero(~in_recv)
    scale = max(np.abs(Ar[R][:, R]).max(), 1e-300)
    leak = np.abs(Ar[np.ix_(R, S)]).max(initial=0.0) / scale
    if leak > 1e-6:
        raise ModelError(f"the paths {paths} do not cut the receiver off: it still depends on the source "
                         f"states (relative {leak:.2g}); add the elements that join them", field="paths")
    cleak = np.abs(Cr[0, S]).max(initial=0.0) / max(np.abs(C[0]).max(), 1e-300)
    if cleak > 1e-6:
        raise ModelError(f"output {output!r} still reads the source states through elements that are not "
                         f"paths (relative {cleak:.2g})", field="paths")
    s = 2j * np.pi * f
    X = apply_resolvent(A, B, s)[:, :, 0]                      # coupled states per unit input
    total = X @ C[0] + D[0, 0]
    rhs = np.hstack([G[p][R] for p in paths] + [Br[R]])
    T = np.einsum("i,kim->km", Cr[0, R], apply_resolvent(Ar[np.ix_(R, R)], rhs, s))
    T += np.concatenate([Hd[0] @ G[p] for p in paths] + [[Dr[0, 0]]])[None, :]
    contributions, components, forces = {}, {}, {}
    for i, p in enumerate(paths):
        Fp = X @ K[p].T + L[p][:, 0]                              # (nf, 6)
        comp_p = T[:, 6 * i:6 * i + 6] * Fp
        forces[p], components[p], contributions[p] = Fp, comp_p, comp_p.sum(axis=1)
    direct = T[:, -1]
    summed = direct + sum(contributions.values())
    closure = float(np.abs(summed - total).max() / max(np.abs(total).max(), 1e-300))
    notes = []
    if np.abs(direct).max() > 1e-9 * np.abs(total).max():
        notes.append("the input acts on the receiver directly as well: its share is 'direct'")
    return PathAnalysis(frequency_hz=f, input=input_name, output=output, output_unit=lin.output_units[0],
                        input_unit=SI_UNITS.get(cm.input_units[iu], cm.input_units[iu]), total=total,
                        contributions=contributions, components=components, forces=forces, direct=direct,
                        receiver=[cm.body_names[b] for b in recv],
                        receiver_body={p: cm.body_names[b] for p, b in rbody.items()}, closure=closure, notes=notes)


def paths_figure(pa: PathAnalysis, path, top: int = 8):
    """Magnitude of the total response and of the largest paths' contributions over frequency, and
    each path's share at the peak of the total (a contribution may exceed the total: paths cancel)."""
    from judder.report.figures import new_figure, save_figure
    fig = new_figure((8.0, 6.0))
    ax, bx = fig.subplots(2, 1, gridspec_kw={"height_ratios": [2, 1]})
    f = pa.frequency_hz
    ax.semilogy(f, np.abs(pa.total), "k", lw=2, label="total (coupled)")
    ranked = [p for p, _ in pa.ranking()][:top]
    for p in ranked:
        ax.semilogy(f, np.abs(pa.contributions[p]) + 1e-300, lw=1, label=p)
    if np.abs(pa.direct).max() > 1e-9 * np.abs(pa.total).max():
        ax.semilogy(f, np.abs(pa.direct), "k:", lw=1, label="direct")
    ax.set_xlabel("frequency [Hz]")
    ax.set_title(f"{pa.output} / {pa.input}: transfer paths", fontsize=9)
    ax.set_ylabel(f"magnitude [{pa.output_unit}/{pa.input_unit}]", fontsize=8)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, which="both", lw=0.3)
    k = int(np.argmax(np.abs(pa.total)))
    tot = pa.total[k]
    # the part of each contribution in phase with the total: these parts add up to |total|
    share = [float((pa.contributions[p][k] * np.conj(tot)).real / abs(tot)) for p in ranked]
    bx.barh(ranked[::-1], share[::-1], color="tab:blue")
    bx.axvline(0, color="k", lw=0.5)
    bx.set_xlabel(f"in phase with the total at {f[k]:.1f} Hz (|total| {abs(tot):.3g})", fontsize=8)
    bx.tick_params(labelsize=7)
    return save_figure(fig, path)
