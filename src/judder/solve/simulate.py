"""Time simulation: ``simulate(model, t_end=..., step=...)`` -> Result.

Methods: ``bdf2`` (default; fixed step, L-stable, damps the spurious high-frequency modes of stiff
joint bushings, whole loop compiled), ``bdf1`` (implicit Euler, same loop), and the adaptive
references ``radau`` / ``bdf`` (scipy ``solve_ivp`` on the same compiled right-hand side and
Jacobian; slower, for checking).
"""

from __future__ import annotations

import sys
import time as _time
from dataclasses import dataclass, field

import numpy as np

from judder.errors import Interrupted, ModelError, SimulationError
from judder.mbs.bodies import massless_bodies, massless_workspace
from judder.mbs.compile import CompiledModel, compile_model
from judder.model.schema import Model
from judder.solve.kernels import (
    N_STATS,
    ST_NEWTON_ITERATIONS,
    ST_PARTIAL,
    ST_REJECTED,
    ST_STATUS,
    ST_WORST,
    STATS_NAMES,
)
from judder.solve.newton import NewtonWorkspace


@dataclass
class SolverOptions:
    max_newton: int = 8
    max_halvings: int = 12
    jacobian_max_age: int = 2000
    rtol: float = 1e-6
    # local integration of fast internal states (families with ``local``): solved by their element
    # over each step, outside the global Newton (docs/architecture.md)
    local: bool = False
    # order of the Newton predictor: 1 the line through the last two states; 2 or 3 the polynomial
    # through 3 or 4 (a first iterate closer to the solution: fewer Newton iterations); the poses
    # are then solved from the predicted velocities (kernels.pose_predict)
    predictor: int = 2
    # Newton may stop at the first iterate when its remaining error, estimated from the last step's
    # contraction rate, is below first_tol of the Newton scales (kernels.integrate)
    accept_first: bool = True
    first_tol: float = 1.0
    # error-controlled steps (docs/architecture.md, Step control): the local error held below
    # error_scale Newton scales (10 nm, 1 um/s at body points: 1 um, 0.1 mm/s at 100) plus
    # error_rtol of each state; steps from ``step`` up to step_max (0: 8 x step)
    step_control: str = "fixed"
    error_scale: float = 100.0
    error_rtol: float = 1e-4
    step_max: float = 0.0
    # the Newton matrix follows the slopes of switching scalar laws (a tooth contact) between
    # Jacobians by a low-rank update instead of renewing and refactorising (docs/architecture.md)
    switch_tangents: bool = True
    # a full Jacobian when the Newton iterations a step drift this far above their mean after the
    # last one (0: never; kernels.integrate)
    renew_on_drift: float = 0.5
    # fixed steps: good steps at a reduced size before it doubles back towards ``step``
    regrow_after: int = 1
    chunk: float = 0.25          # simulated seconds per compiled call (progress updates between)
    extra: dict = field(default_factory=dict)


def _as_compiled(model) -> CompiledModel:
    if isinstance(model, CompiledModel):
        return model
    if isinstance(model, Model):
        return compile_model(model)
    raise TypeError(f"expected a Model or CompiledModel, got {type(model).__name__}")


# Bounds of one run's output, kept in memory until written: samples, and samples x channels (2 GB)
MAX_SAMPLES = 20_000_000
MAX_OUTPUT_VALUES = 250_000_000


def output_times(t0: float, t_end: float, step: float, output_rate: float) -> tuple[np.ndarray, float]:
    """Output instants on a grid that is a whole number of steps; returns (times, adjusted step)."""
    if not (step > 0 and np.isfinite(step)):
        raise ModelError(f"step must be positive and finite, got {step}", field="simulation.step")
    if not (t_end > t0 and np.isfinite(t_end)):
        raise ModelError(f"t_end ({t_end}) must be finite and after the start time ({t0})",
                         field="simulation.t_end")
    if not (output_rate > 0 and np.isfinite(output_rate)):
        raise ModelError(f"output_rate must be positive and finite, got {output_rate}",
                         field="simulation.output_rate")
    dt_out = 1.0 / output_rate
    nsub = max(1, int(round(dt_out / step)))
    h = dt_out / nsub
    n = np.floor((t_end - t0) / dt_out + 1e-9)
    if n < 1:
        raise ModelError(f"t_end - t0 = {t_end - t0:g} s is shorter than one output interval ({dt_out:g} s at "
                         f"{output_rate:g} samples/s)", field="simulation.t_end")
    if n > MAX_SAMPLES:
        raise ModelError(f"t_end ({t_end:g} s) at {output_rate:g} samples/s gives {n:.3g} samples; at most "
                         f"{MAX_SAMPLES:.0e}: t_end up to {t0 + MAX_SAMPLES * dt_out:g} s, or a lower output rate",
                         field="simulation.t_end")
    return t0 + dt_out * np.arange(int(n) + 1), h


def simulate(model, t_end: float | None = None, step: float | None = None, output_rate: float | None = None,
             method: str | None = None, t0: float = 0.0, y0: np.ndarray | None = None,
             options: SolverOptions | None = None, progress: bool | None = None, store_states: bool = False,
             metadata: dict | None = None, controller=None):
    """Simulate ``model`` (a Model or CompiledModel) and return a ``judder.results.Result``.

    Defaults come from the model's ``simulation`` settings. ``y0`` defaults to the model's initial
    state (use ``judder.solve.statics.equilibrium`` first to start at rest on the springs).
    ``store_states`` adds every state as a channel ``state.<name>``.

    ``controller``: a sampled-data controller (a driver, a speed or deceleration controller), an
    object with a period ``dt`` [s] and ``__call__(t, y, cm) -> {input name: value}``; it is called
    every ``dt`` (a multiple of the output interval) and the inputs it returns are held until the
    next call, as an ECU does. Its outputs become channels ``control.<input>``.
    """
    from judder import __version__
    from judder.results import Result

    cm = _as_compiled(model)
    s = cm.model.simulation
    t_end = s.t_end if t_end is None else float(t_end)
    step = s.step if step is None else float(step)
    output_rate = s.output_rate if output_rate is None else float(output_rate)
    method = s.method if method is None else method
    opt = options or SolverOptions(local=s.local_integration, predictor=s.predictor, step_control=s.step_control,
                                   error_scale=s.error_scale, error_rtol=s.error_rtol, step_max=s.step_max,
                                   switch_tangents=s.switch_tangents, renew_on_drift=s.renew_on_drift,
                                   accept_first=s.accept_first_iterate)
    ts, h = output_times(t0, t_end, step, output_rate)
    n_values = len(ts) * (len(cm.channel_names) + (cm.n if store_states else 0))
    if n_values > MAX_OUTPUT_VALUES:
        n_max = MAX_OUTPUT_VALUES // max(1, n_values // len(ts))
        raise ModelError(f"{len(ts)} samples of {n_values // len(ts)} channels is {n_values * 8 / 1e9:.3g} GB of "
                         f"output; at most {MAX_OUTPUT_VALUES * 8 / 1e9:g} GB: t_end up to "
                         f"{t0 + (n_max - 1) / output_rate:g} s at {output_rate:g} samples/s",
                         field="simulation.t_end")
    y_start = (cm.y0 if y0 is None else np.asarray(y0, float)).copy()
    if y_start.shape != (cm.n,):
        raise ModelError(f"initial state has {y_start.shape} entries, the model has {cm.n} states")
    wall0 = _time.perf_counter()
    control_log: dict[str, list] = {}
    if method in ("bdf2", "bdf1"):
        out, Y, stats = _run_fixed(cm, ts, h, 2 if method == "bdf2" else 1, y_start, opt, store_states,
                                   progress, controller, control_log)
    elif method in ("radau", "bdf"):
        if controller is not None:
            raise ModelError("a controller needs the fixed-step methods (bdf2, bdf1)", field="simulation.method")
        if len(massless_bodies(cm.M.bodies, cm.nb)):    # scipy's ODE solvers take no force balance rows
            raise ModelError("zero-mass links need the fixed-step methods (bdf2, bdf1)", field="simulation.method")
        out, Y, stats = _run_reference(cm, ts, y_start, method.upper() if method == "bdf" else "Radau", opt)
    else:
        raise ModelError(f"unknown method {method!r}; one of bdf2, bdf1, radau, bdf", field="simulation.method")
    wall = stats.get("loop_wall_s", _time.perf_counter() - wall0)
    channels = {n: out[:, k] for k, n in enumerate(cm.channel_names)}
    units = dict(zip(cm.channel_names, cm.channel_units))
    for name, rows in control_log.items():     # zero-order hold of the controller's outputs
        tc = np.array([r[0] for r in rows])
        vc = np.array([r[1] for r in rows])
        idx = np.clip(np.searchsorted(tc, ts + 1e-12, side="right") - 1, 0, len(tc) - 1)
        channels[f"control.{name}"] = vc[idx]
        units[f"control.{name}"] = _unit_of_input(cm, name)
    if store_states:
        for k, n in enumerate(cm.state_names):
            channels[f"state.{n}"] = Y[:, k]
            units[f"state.{n}"] = ""
    meta = {"model": cm.model.name, "model_hash": cm.model_hash, "judder_version": __version__,
            "solver": {"method": method, "step": h, "output_rate": output_rate, "t0": t0, "t_end": float(ts[-1]),
                       "rtol": opt.rtol},
            "stats": stats, "wall_time_s": wall, "real_time_factor": (ts[-1] - t0) / wall if wall > 0 else None,
            "final_state": (Y[-1] if len(Y) else y_start).tolist()}
    if metadata:
        meta.update(metadata)
    return Result(t=ts, channels=channels, units=units, metadata=meta)


def _unit_of_input(cm: CompiledModel, name: str) -> str:
    from judder.units import SI_UNITS
    return SI_UNITS.get(cm.input_units[cm.input_names.index(name)], "")


def _apply_control(cm: CompiledModel, M: tuple, values: dict, t: float, log: dict) -> None:
    """Hold each controlled input at its new value in this run's signal arrays ``M.sig_kind/sig_par``
    (copies: the compiled model itself is never changed, so it can serve other runs)."""
    si, sp = M.sig_kind, M.sig_par
    for name, v in values.items():
        if name not in cm.input_names:
            raise ModelError(f"the controller sets unknown input {name!r}; the model has {cm.input_names}")
        k = cm.input_names.index(name)
        si[k, 0] = 0
        sp[k, 0] = float(v)
        log.setdefault(name, []).append((t, float(v)))


def _progress_bar(enabled: bool | None):
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return None
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
    return Progress(TextColumn("simulating"), BarColumn(), TextColumn("{task.fields[t]:.2f} s"),
                    TimeRemainingColumn(), transient=True)


def newton_workspace(cm: CompiledModel, local: bool = False, tangents: bool = True) -> NewtonWorkspace:
    """Arrays for the structured Newton solve (``schur_factor`` in judder/solve/newton.py): the
    internal-state blocks (``cm.state_blocks``: one element's states, or the states of elements that
    read each other's, eliminated together) with the pose/velocity columns of every body they
    couple to. Blocks reach 2 bodies (slots for ground stay -1) unless an element declares more.
    ``local``: the states of ``cm.local_states`` are solved by their elements over each step, so
    their blocks leave the global system (the body columns of J then carry their tangent)."""
    nb = cm.nb
    lidx = cm.local_states if local else cm.always_local_states
    loc = set(lidx.tolist())
    blocks = [b for b in cm.state_blocks if not all(q in loc for q in range(b.states.start, b.states.stop))]
    nblk = len(blocks)
    mmax = max([b.states.stop - b.states.start for b in blocks] + [1])
    nside = max([len(b.bodies) for b in blocks] + [2])
    zblk = np.zeros((nblk, 4), dtype=np.int64)
    lp = -np.ones((nblk, 7 * nside), dtype=np.int64)
    lv = -np.ones((nblk, 6 * nside), dtype=np.int64)
    for k, blk in enumerate(blocks):
        bi, bj = (blk.bodies + (nb, nb))[:2]
        zblk[k] = [blk.states.start, blk.states.stop - blk.states.start, bi if bi < nb else -1,
                   bj if bj < nb else -1]
        for side, b in enumerate(blk.bodies):
            if b < nb:
                lp[k, 7 * side:7 * side + 7] = 7 * b + np.arange(7)
                lv[k, 6 * side:6 * side + 6] = 6 * b + np.arange(6)
    nV = 6 * nb
    adj = body_coupling(cm)
    order, later = elimination_order(adj)
    adjp = np.concatenate([[0], np.cumsum([len(a) for a in adj])]).astype(np.int64)
    adji = np.asarray([b for a in adj for b in sorted(a)], dtype=np.int64)
    latp = np.concatenate([[0], np.cumsum([len(v) for v in later])]).astype(np.int64)
    lati = np.asarray([b for v in later for b in v], dtype=np.int64)
    nz = max(nblk, 1)
    rg_ptr, rg_idx, rb_ptr, rb_idx = partial_refresh_map(cm, adj)
    return NewtonWorkspace(
        zblk=zblk, lp=lp, lv=lv, Ppi=np.zeros((max(nb, 1), 7, 7)), T=np.zeros((max(nb, 1), 7, 6)),
        GVP=np.zeros((max(len(adji), 1), 6, 7)), S=np.zeros((nV, nV)), spiv=np.zeros(nV, dtype=np.int64),
        Zi=np.zeros((nz, mmax, mmax)), GZP=np.zeros((nz, mmax, 7 * nside)), GZV=np.zeros((nz, mmax, 6 * nside)),
        We=np.zeros((nz, 6 * nside, mmax)), adjp=adjp, adji=adji, order=np.asarray(order, dtype=np.int64),
        latp=latp, lati=lati, ms=row_scale(cm), qJ=np.zeros((max(nb, 1), 4)), rg_ptr=rg_ptr, rg_idx=rg_idx,
        rb_ptr=rb_ptr, rb_idx=rb_idx, Yz=np.zeros((nz, mmax, 6 * nside)), BZ=np.zeros((nz, mmax)),
        lidx=np.ascontiguousarray(lidx, dtype=np.int64), LUd=np.zeros((max(nb, 1), 6, 6)),
        LUl=np.zeros((max(len(lati), 1), 6, 6)), LUu=np.zeros((max(len(lati), 1), 6, 6)),
        **massless_workspace(cm.M.bodies, nb, cm.n), wa=np.zeros(max(7 * nb, 1)), wrt=np.zeros(max(nV, 1)),
        wbz=np.zeros(mmax), step=np.zeros((6, cm.n)), pose_sparse=np.zeros(1, dtype=np.int64),
        fsel=sensed_families(cm), trot=np.zeros((max(nb, 1), 5)),
        **_tangent_workspace(cm, tangents))


def sensed_families(cm: CompiledModel) -> np.ndarray:
    """Per family in the generated code's order: 1 when a sensor reads one of its elements'
    outputs (``kernels.sensors_step`` evaluates only those after a step)."""
    from judder.elements.registry import families
    names = list(families())
    out = np.zeros(len(names), dtype=np.int64)
    chi = getattr(cm, "chi", np.zeros((0, 5), dtype=np.int64))   # (a bare solver test's model has none)
    read = {int(e) for kind, e in zip(chi[:, 0], chi[:, 4]) if kind == 7}
    for el in getattr(cm, "elements", []):
        if any(el.outputs.start <= e < el.outputs.stop for e in read):
            out[names.index(el.family)] = 1
    return out


def _tangent_workspace(cm, on: bool) -> dict:
    """The tracked scalar laws' arrays (``CompiledModel.tangents``; none when ``on`` is False)."""
    tg = getattr(cm, "tangents", np.zeros((0, 7), dtype=np.int64))
    tg = np.ascontiguousarray(tg if on else tg[:0], dtype=np.int64)
    m = len(tg)
    return dict(tg=tg, tgB=np.zeros((m, cm.n)), tgU=np.zeros((m, cm.n)), tgK=np.zeros((m, 7)),
                tgAU=np.zeros((m, m, 2)), tgS=np.zeros((m, m + 2)), tgI=np.zeros((m, cm.n + 1), dtype=np.int64))


def jacobian_columns(cm: CompiledModel, lidx: np.ndarray) -> tuple:
    """``(cptr, cidx, JG)`` of ``cm`` without the columns of the states solved by their elements
    (local integration): those states leave the Newton solve, so their Jacobian columns are never
    read, and a brush tyre's tread would otherwise cost one evaluation per state at every renewal."""
    if lidx.shape[0] == 0:
        return cm.cptr, cm.cidx, cm.JG
    drop = np.zeros(cm.n, dtype=bool)
    drop[lidx] = True

    def filtered(ptr, idx, keep_empty):
        lists = [[c for c in idx[ptr[k]:ptr[k + 1]] if not drop[c]] for k in range(len(ptr) - 1)]
        return _csr([v for v in lists if v or keep_empty])
    cptr, cidx = filtered(cm.cptr, cm.cidx, False)
    JG = cm.JG
    if len(JG.gptr) > 1:        # groups stay (partial renewals index them), emptied of those columns
        gptr, gcols = filtered(JG.gptr, JG.gcols, True)
        JG = JG._replace(gptr=gptr, gcols=gcols)
    return cptr, cidx, JG


def _csr(lists) -> tuple[np.ndarray, np.ndarray]:
    ptr = np.concatenate([[0], np.cumsum([len(v) for v in lists])]).astype(np.int64)
    idx = np.asarray([x for v in lists for x in v], dtype=np.int64)
    return ptr, idx


def partial_refresh_map(cm: CompiledModel, adj: list[set[int]]) -> tuple:
    """Per state: the Jacobian groups to renew when Newton stalls on it (the groups of its body or
    element's bodies and their neighbours, and the states of the elements on those), and the
    bodies whose rows those columns reach (they must not have turned since the Jacobian).
    Empty when the model uses the coloured Jacobian."""
    nb = cm.nb
    if len(cm.JG.gptr) <= 1:         # gptr: one group or none
        z = np.zeros(1, dtype=np.int64)
        return z, z[:0], z, z[:0]
    with_states = [e for e in cm.elements if e.states.stop > e.states.start]
    egroup = {e.name: nb + k for k, e in enumerate(with_states)}
    reach = _state_reach(cm)

    def around(own, extra):
        B = set().union(own, *(adj[b] for b in own))
        g = set(B) | extra | {egroup[e.name] for e in with_states if any(b in B for b in reach[e.name])}
        return sorted(g), sorted(set().union(B, *(adj[b] for b in B)))
    # the same for every state of one body or one element: made once each (a model's set-up time)
    per_state: list = [None] * cm.n
    for b in range(nb):
        per_state[13 * b:13 * b + 13] = [around({b}, set())] * 13
    for e in with_states:
        per_state[e.states] = [around({b for b in reach[e.name] if b < nb}, {egroup[e.name]})] * (
            e.states.stop - e.states.start)
    return (*_csr([p[0] for p in per_state]), *_csr([p[1] for p in per_state]))


def row_scale(cm: CompiledModel) -> np.ndarray:
    """Mass and body-axis inertia per velocity row: rows of I - beta J scaled by them are close to
    M + beta C + beta^2 K, near symmetric and positive definite, so the block LU can pivot inside
    its diagonal blocks without growth (a 0.4 kg pinion beside a 1300 kg body otherwise loses 5
    digits)."""
    bp = cm.M.bodies[:cm.nb]
    return np.column_stack([bp[:, 0], bp[:, 0], bp[:, 0], bp[:, 1], bp[:, 5], bp[:, 9]]).ravel().copy()


def body_coupling(cm: CompiledModel) -> list[set[int]]:
    """Bodies whose states meet in the Jacobian (each body with itself), symmetric: from the
    sparsity pattern between body states and through the elements' internal states."""
    nb = cm.nb
    nbs = 13 * nb
    P = cm.pattern[:nbs, :nbs].reshape(nb, 13, nb, 13).any(axis=(1, 3))
    adj = [set(np.flatnonzero(P[b] | P[:, b]).tolist()) | {b} for b in range(nb)]
    for blk in cm.state_blocks:   # eliminating a block of states couples all of its bodies
        bs = [b for b in blk.bodies if b < nb]
        for b in bs:
            adj[b].update(bs)
    return adj


def _state_reach(cm: CompiledModel) -> dict[str, tuple[int, ...]]:
    """Per element with states: its bodies and the bodies of the elements reading its states."""
    out = {}
    for e in cm.elements:
        if e.states.stop > e.states.start:
            bs = list(e.bodies)
            for r in cm.elements:
                if any(e.states.start <= q < e.states.stop for q in r.reads):
                    bs += [b for b in r.bodies if b not in bs]
            out[e.name] = tuple(bs)
    return out


def elimination_order(adj: list[set[int]]) -> tuple[list[int], list[list[int]]]:
    """Minimum-degree block elimination order and, per block, the blocks eliminated after it that it
    couples to once the fill of the earlier eliminations is included (the filled pattern)."""
    g = [set(a) - {b} for b, a in enumerate(adj)]
    left = set(range(len(g)))
    order, later = [], [[] for _ in g]
    while left:
        k = min(left, key=lambda b: (len(g[b]), b))
        nbrs = g[k]
        later[k] = sorted(nbrs)
        for a in nbrs:             # eliminating k joins its neighbours (fill)
            g[a] |= nbrs - {a}
            g[a].discard(k)
        left.remove(k)
        order.append(k)
    return order, later


def _run_fixed(cm: CompiledModel, ts, h, order, y_start, opt: SolverOptions, store_states, progress,
               controller=None, control_log=None):
    n = cm.n
    W = cm.work()
    M = cm.M
    if controller is not None:        # the controller's inputs go into this run's own signal arrays
        M = cm.M._replace(sig_kind=cm.M.sig_kind.copy(), sig_par=cm.M.sig_par.copy())
    out = np.zeros((len(ts), len(cm.channel_names)))
    Y = np.zeros((len(ts) if store_states else 1, n))
    yn = y_start.copy()
    ynm1 = y_start.copy()
    # h_{n-1}, have J, beta of G, h, J age; the predictor's older steps h_{n-2}, h_{n-3} and count
    # and the sensor samples' count (error-controlled steps); the Newton iterations a step after the
    # last full Jacobian, their running mean and the steps since it (kernels.integrate)
    hist = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    yold = np.zeros((5, max(n, len(cm.channel_names))))
    J = np.zeros((n, n))        # zeros outside the sparsity pattern: the Jacobian writes only that
    NW = newton_workspace(cm, local=opt.local, tangents=opt.switch_tangents)
    cptr, cidx, JG = jacobian_columns(cm, NW.lidx)
    stats = np.zeros(N_STATS, dtype=np.int64)
    if opt.step_control not in ("fixed", "error"):
        raise ModelError(f"step_control must be 'fixed' or 'error', got {opt.step_control!r}",
                         field="simulation.step_control")
    adaptive = opt.step_control == "error"
    iopt = np.array([opt.max_newton, opt.max_halvings, opt.jacobian_max_age, opt.predictor, int(adaptive),
                     max(1, opt.regrow_after), int(opt.accept_first)], dtype=np.int64)
    fopt = np.array([opt.rtol, opt.error_scale, opt.error_rtol, opt.step_max if opt.step_max > 0 else 8 * h,
                     opt.renew_on_drift, opt.first_tol])
    # chunks of output samples
    dt_out = ts[1] - ts[0] if len(ts) > 1 else 1.0
    per = max(1, int(round(opt.chunk / dt_out))) if len(ts) > 1 else 1
    if controller is not None:
        per = max(1, int(round(controller.dt / dt_out)))
        if abs(per * dt_out - controller.dt) > 1e-9 * controller.dt:
            raise ModelError(f"controller period {controller.dt} s must be a multiple of the output interval "
                             f"{dt_out} s", field="controller.dt")
    # first call compiles or loads the cached loop; kept out of the timed run
    tc = _time.perf_counter()
    first = (float(ts[0]), yn, ynm1, yold, hist, J, NW, ts[:0], h, order, M, W, cm.typ, cm.sc, cptr, cidx,
             cm.rptr, cm.ridx, JG, cm.chi, cm.chf, iopt, fopt, out[:0], Y, stats)
    integrate = cm.entry("integrate", first)      # the chunks below pass arrays of the same types
    integrate(*first)
    compile_s = _time.perf_counter() - tc
    wall0 = _time.perf_counter()
    bar = _progress_bar(progress)
    task = None
    if bar is not None:
        bar.start()
        task = bar.add_task("sim", total=float(ts[-1] - ts[0]), t=float(ts[0]))
    t = float(ts[0])
    try:
        k = 0
        while k < len(ts):
            k1 = min(len(ts), k + per)
            if controller is not None:
                _apply_control(cm, M, controller(t, yn, cm), t, control_log)
            Yc = Y[k:k1] if store_states else Y
            t = integrate(t, yn, ynm1, yold, hist, J, NW, ts[k:k1], h, order, M, W, cm.typ, cm.sc, cptr,
                          cidx, cm.rptr, cm.ridx, JG, cm.chi, cm.chf, iopt, fopt, out[k:k1], Yc, stats)
            if stats[ST_STATUS] != 0:
                worst = int(stats[ST_WORST])
                elem = cm.culprit(t + h, Yc[-1], worst)   # forces just after the last good state
                why = ("Newton iteration did not converge after reducing the step "
                       f"{opt.max_halvings} times" if stats[ST_STATUS] == 1 else "the state became non-finite")
                raise SimulationError(f"{why} (largest residual in {cm.state_names[worst]})",
                                      time=t, element=elem)
            _check_bounds(cm, t, yn)
            k = k1
            if bar is not None:
                bar.update(task, completed=t - ts[0], t=t)
    except KeyboardInterrupt as exc:   # Ctrl-C lands between compiled chunks: say how far it got
        raise Interrupted(f"simulation stopped at t = {t:.4g} s of {float(ts[-1]):.4g} s",
                          code=getattr(exc, "code", 130)) from None
    finally:
        if bar is not None:
            bar.stop()
    d = {k: int(v) for k, v in zip(STATS_NAMES[:ST_STATUS], stats[:ST_STATUS])}
    d[STATS_NAMES[ST_NEWTON_ITERATIONS]] = int(stats[ST_NEWTON_ITERATIONS])
    d[STATS_NAMES[ST_PARTIAL]] = int(stats[ST_PARTIAL])
    if adaptive:
        d[STATS_NAMES[ST_REJECTED]] = int(stats[ST_REJECTED])
    d["compile_or_load_s"] = compile_s
    d["loop_wall_s"] = _time.perf_counter() - wall0
    return out, Y, d


def _check_bounds(cm: CompiledModel, t: float, y: np.ndarray) -> None:
    """Stop a run that diverges while staying finite (each chunk's last state): a body beyond
    POSITION_BOUND from the origin or faster than SPEED_BOUND (judder.model.schema)."""
    from judder.model.schema import POSITION_BOUND, SPEED_BOUND
    nb = cm.nb
    if nb == 0:
        return
    b13 = y[:13 * nb].reshape(nb, 13)
    for cols, bound, what, unit in ((slice(0, 3), POSITION_BOUND, "position", "m"),
                                    (slice(7, 10), SPEED_BOUND, "speed", "m/s")):
        mag = np.linalg.norm(b13[:, cols], axis=1)
        b = int(np.argmax(mag))
        if mag[b] > bound:
            i = 13 * b + cols.start
            raise SimulationError(f"the model diverges: body {cm.body_names[b]} {what} {mag[b]:.3g} {unit}, "
                                  f"beyond the plausible {bound:g} {unit}", time=t,
                                  element=cm.culprit(t, y, i))


def _run_reference(cm: CompiledModel, ts, y_start, method, opt: SolverOptions):
    from scipy.integrate import solve_ivp
    W = cm.work()
    rtol = opt.extra.get("ref_rtol", 1e-9)
    atol = opt.extra.get("ref_atol", 1e-10)
    sol = solve_ivp(lambda t, y: cm.f(t, y, W=W), (ts[0], ts[-1]), y_start, method=method, t_eval=ts,
                    rtol=rtol, atol=atol, jac=lambda t, y: cm.jacobian(t, y, W=W),
                    max_step=opt.extra.get("ref_max_step", np.inf))
    if not sol.success:
        raise SimulationError(f"reference integrator {method} failed: {sol.message}", time=float(sol.t[-1]))
    Y = sol.y.T.copy()
    for b in range(cm.nb):
        q = Y[:, 13 * b + 3:13 * b + 7]
        q /= np.linalg.norm(q, axis=1, keepdims=True)
    out = np.array([cm.sensors(t, y, W=W) for t, y in zip(ts, Y)])
    return out, Y, {"rhs_calls": int(sol.nfev), "jacobians": int(sol.njev), "factorisations": int(sol.nlu)}
