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
from judder.mbs.compile import CompiledModel, compile_model
from judder.model.schema import Model


@dataclass
class SolverOptions:
    max_newton: int = 8
    max_halvings: int = 12
    jacobian_max_age: int = 2000
    rtol: float = 1e-6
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
    opt = options or SolverOptions()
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


def _apply_control(cm: CompiledModel, values: dict, t: float, log: dict) -> None:
    """Hold each controlled input at its new value: its signal becomes a constant."""
    si, sp = cm.M[7], cm.M[8]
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


def newton_workspace(cm: CompiledModel) -> tuple:
    """Arrays for the structured Newton solve (``schur_factor`` in judder/solve/kernels.py): the
    internal-state blocks of the elements with the pose/velocity columns of their two bodies."""
    nb = cm.nb
    blocks = [e for e in cm.elements if e.states.stop > e.states.start]
    nblk = len(blocks)
    mmax = max([e.states.stop - e.states.start for e in blocks] + [1])
    zblk = np.zeros((nblk, 4), dtype=np.int64)
    lp = -np.ones((nblk, 14), dtype=np.int64)
    lv = -np.ones((nblk, 12), dtype=np.int64)
    for k, e in enumerate(blocks):
        bi, bj = e.bodies
        zblk[k] = [e.states.start, e.states.stop - e.states.start, bi if bi < nb else -1, bj if bj < nb else -1]
        for side, b in enumerate((bi, bj)):
            if b < nb:
                lp[k, 7 * side:7 * side + 7] = 7 * b + np.arange(7)
                lv[k, 6 * side:6 * side + 6] = 6 * b + np.arange(6)
    nV, nP = 6 * nb, 7 * nb
    adj = body_coupling(cm)
    order, later = elimination_order(adj)
    adjp = np.concatenate([[0], np.cumsum([len(a) for a in adj])]).astype(np.int64)
    adji = np.asarray([b for a in adj for b in sorted(a)], dtype=np.int64)
    latp = np.concatenate([[0], np.cumsum([len(v) for v in later])]).astype(np.int64)
    lati = np.asarray([b for v in later for b in v], dtype=np.int64)
    return (zblk, lp, lv, np.zeros((max(nb, 1), 7, 7)), np.zeros((max(nb, 1), 7, 6)), np.zeros((nV, nP)),
            np.zeros((nV, nV)), np.zeros(nV, dtype=np.int64), np.zeros((max(nblk, 1), mmax, mmax)),
            np.zeros((max(nblk, 1), mmax, 14)), np.zeros((max(nblk, 1), mmax, 12)),
            np.zeros((max(nblk, 1), 12, mmax)), adjp, adji, np.asarray(order, dtype=np.int64), latp, lati,
            row_scale(cm), np.zeros((max(nb, 1), 4)), *partial_refresh_map(cm, adj),
            np.zeros((max(nblk, 1), mmax, 12)), np.zeros((max(nblk, 1), mmax)))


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
    if len(cm.JG[3]) <= 1:
        z = np.zeros(1, dtype=np.int64)
        return z, z[:0], z, z[:0]
    with_states = [e for e in cm.elements if e.states.stop > e.states.start]
    egroup = {e.name: nb + k for k, e in enumerate(with_states)}

    def around(own, extra):
        B = set().union(own, *(adj[b] for b in own))
        g = set(B) | extra | {egroup[e.name] for e in with_states if any(b in B for b in e.bodies)}
        return sorted(g), sorted(set().union(B, *(adj[b] for b in B)))
    # the same for every state of one body or one element: made once each (a model's set-up time)
    per_state: list = [None] * cm.n
    for b in range(nb):
        per_state[13 * b:13 * b + 13] = [around({b}, set())] * 13
    for e in with_states:
        per_state[e.states] = [around({b for b in e.bodies if b < nb}, {egroup[e.name]})] * (e.states.stop
                                                                                            - e.states.start)
    return (*_csr([p[0] for p in per_state]), *_csr([p[1] for p in per_state]))


def row_scale(cm: CompiledModel) -> np.ndarray:
    """Mass and body-axis inertia per velocity row: rows of I - beta J scaled by them are close to
    M + beta C + beta^2 K, near symmetric and positive definite, so the block LU can pivot inside
    its diagonal blocks without growth (a 0.4 kg pinion beside a 1300 kg body otherwise loses 5
    digits)."""
    bp = cm.M[1][:cm.nb]
    return np.column_stack([bp[:, 0], bp[:, 0], bp[:, 0], bp[:, 1], bp[:, 5], bp[:, 9]]).ravel().copy()


def body_coupling(cm: CompiledModel) -> list[set[int]]:
    """Bodies whose states meet in the Jacobian (each body with itself), symmetric: from the
    sparsity pattern between body states and through the elements' internal states."""
    nb = cm.nb
    nbs = 13 * nb
    P = cm.pattern[:nbs, :nbs].reshape(nb, 13, nb, 13).any(axis=(1, 3))
    adj = [set(np.flatnonzero(P[b] | P[:, b]).tolist()) | {b} for b in range(nb)]
    for e in cm.elements:
        bi, bj = e.bodies
        if bi < nb and bj < nb:
            adj[bi].add(bj)
            adj[bj].add(bi)
    return adj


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
    code = cm.code
    n = cm.n
    W = cm.work()
    out = np.zeros((len(ts), len(cm.channel_names)))
    Y = np.zeros((len(ts) if store_states else 1, n))
    yn = y_start.copy()
    ynm1 = y_start.copy()
    hist = np.array([0.0, 0.0, -1.0, 0.0, 0.0])   # h_{n-1}, have J, beta of G, h, J age
    J = np.empty((n, n))
    NW = newton_workspace(cm)
    stats = np.zeros(10, dtype=np.int64)
    iopt = np.array([opt.max_newton, opt.max_halvings, opt.jacobian_max_age], dtype=np.int64)
    fopt = np.array([opt.rtol])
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
    code.integrate(float(ts[0]), yn, ynm1, hist, J, NW, ts[:0], h, order, cm.M, W, cm.typ, cm.sc, cm.cptr,
                   cm.cidx, cm.rptr, cm.ridx, cm.JG, cm.chi, cm.chf, iopt, fopt, out[:0], Y, stats)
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
        saved = (cm.M[7].copy(), cm.M[8].copy())
        while k < len(ts):
            k1 = min(len(ts), k + per)
            if controller is not None:
                _apply_control(cm, controller(t, yn, cm), t, control_log)
            Yc = Y[k:k1] if store_states else Y
            t = code.integrate(t, yn, ynm1, hist, J, NW, ts[k:k1], h, order, cm.M, W, cm.typ, cm.sc,
                               cm.cptr, cm.cidx, cm.rptr, cm.ridx, cm.JG, cm.chi, cm.chf, iopt, fopt, out[k:k1], Yc,
                               stats)
            if stats[6] != 0:
                elem = cm.culprit(t + h, Yc[-1], int(stats[7]))   # forces just after the last good state
                why = ("Newton iteration did not converge after reducing the step "
                       f"{opt.max_halvings} times" if stats[6] == 1 else "the state became non-finite")
                raise SimulationError(f"{why} (largest residual in {cm.state_names[int(stats[7])]})",
                                      time=t, element=elem)
            k = k1
            if bar is not None:
                bar.update(task, completed=t - ts[0], t=t)
    except KeyboardInterrupt as exc:   # Ctrl-C lands between compiled chunks: say how far it got
        raise Interrupted(f"simulation stopped at t = {t:.4g} s of {float(ts[-1]):.4g} s",
                          code=getattr(exc, "code", 130)) from None
    finally:
        if bar is not None:
            bar.stop()
        if controller is not None:   # the model's own signals come back for the next run
            cm.M[7][:] = saved[0]
            cm.M[8][:] = saved[1]
    names = ["steps", "rhs_calls", "jacobians", "factorisations", "newton_failures", "step_reductions"]
    d = {k: int(v) for k, v in zip(names, stats[:6])}
    d["newton_iterations"] = int(stats[8])
    d["partial_jacobians"] = int(stats[9])
    d["compile_or_load_s"] = compile_s
    d["loop_wall_s"] = _time.perf_counter() - wall0
    return out, Y, d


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
