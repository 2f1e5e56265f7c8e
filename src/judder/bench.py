"""``judder bench``: speed figures printed, never asserted in tests (these machines are shared).

``bench core``: a synthetic model of 12 bodies joined by 40 six-DOF bushings (a tree plus cross
links) under gravity; microseconds per right-hand side, per Jacobian, per LU, per step, and the
real-time factor at h = 0.5 ms; cold start (compile) and warm start (cached) times separately.

``bench study``: the shipped 25-run CCD study on the default car (or its first N runs) through the
``judder study`` code path in a temporary folder; wall time, runs per minute, the projected wall of
the whole study and the per-run split of set-up and simulation loop that each run records.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:   # typer is imported by ``register`` only: the warm start below does not need it
    import typer


def core_model(n_bodies: int = 12, n_bushings: int = 40, family: str = "auto"):
    """The benchmark model. With ``family`` 'auto' the bushings carry internal states when a
    frequency-dependent bushing family is registered (6 states each), else they are linear."""
    from judder.elements.registry import families
    from judder.model.schema import Model
    rng = np.random.default_rng(7)
    bodies = {}
    for k in range(n_bodies):
        bodies[f"b{k}"] = {"mass": 5.0 + k, "inertia": [0.1 + 0.01 * k, 0.12, 0.15],
                           "com": [0.3 * k, 0.1 * (k % 3), 0.0]}
    pairs = [("ground", "b0")] + [(f"b{k - 1}", f"b{k}") for k in range(1, n_bodies)]
    # further bushings between near neighbours, as in a suspension (two or three bushings per link)
    while len(pairs) < n_bushings:
        a = int(rng.integers(0, n_bodies - 1))
        b = min(n_bodies - 1, a + int(rng.integers(1, 3)))
        pairs.append((f"b{a}", f"b{b}"))
    use_states = family == "auto" and "nonlinear_bushing" in families()
    elements = {}
    for k, (i, j) in enumerate(pairs):
        pos = (np.asarray(bodies[j]["com"]) + (np.asarray(bodies[i]["com"]) if i != "ground" else 0.0)) / 2
        e = {"type": "nonlinear_bushing" if use_states else "bushing", "i": i, "j": j, "position": pos.tolist(),
             "orientation": {"rpy": [0.1 * k, 0.05 * k, -0.03 * k]},
             "stiffness": [2e5, 1.5e5, 3e5], "rot_stiffness": [2e3, 2e3, 1e3],
             "damping": [200, 200, 300], "rot_damping": [2, 2, 1]}
        if use_states:
            # six internal states per bushing: Bouc-Wen hysteresis in the radial directions, a
            # frequency-dependent branch in the axial and the three rotational ones
            e["directions"] = {d: {"dynamic": {"a0": 5e4 if d == "z" else 500.0, "a1": 50.0 if d == "z" else 0.5,
                                               "b0": 1.0, "b1": 2e-3}} for d in ("z", "rx", "ry", "rz")}
            for d in ("x", "y"):
                e["directions"][d] = {"bouc_wen": {"k": 5e4, "alpha": 0.5, "beta": 4e5, "gamma": 1e5, "n": 1.5}}
        elements[f"bush{k}"] = e
    model = Model.model_validate({"name": "bench_core", "bodies": bodies, "elements": elements})
    return model, use_states


def bench_core(t_sim: float = 1.0, h: float = 5e-4) -> dict:
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import SolverOptions, _run_fixed, output_times
    t0 = time.perf_counter()
    model, with_states = core_model()
    cm = compile_model(model)
    code = cm.code
    W = cm.work()
    y = cm.y0.copy()
    ydot = np.empty(cm.n)
    code.repeat_rhs(0.0, y, cm.M, W, ydot, 1)
    t_first = time.perf_counter() - t0
    n = 20000
    t1 = time.perf_counter()
    code.repeat_rhs(0.0, y, cm.M, W, ydot, n)
    us_rhs = (time.perf_counter() - t1) / n * 1e6
    J = cm.jacobian(0.0, y, W=W)
    nj = 50
    t1 = time.perf_counter()
    for _ in range(nj):
        cm.jacobian(0.0, y, W=W)
    us_jac = (time.perf_counter() - t1) / nj * 1e6
    from judder.solve.simulate import newton_workspace
    NW = newton_workspace(cm)
    beta = 2 * h / 3
    code.schur_factor(J, beta, cm.nb, NW)
    nl = 20
    t1 = time.perf_counter()
    for _ in range(nl):
        code.schur_factor(J, beta, cm.nb, NW)
    us_lu = (time.perf_counter() - t1) / nl * 1e6
    r = np.ones(cm.n)
    code.repeat_solve(r, cm.nb, NW, 1)
    ns = 5000
    t1 = time.perf_counter()
    code.repeat_solve(r, cm.nb, NW, ns)       # in a compiled loop, as the integrator calls it
    us_solve = (time.perf_counter() - t1) / ns * 1e6
    NWl = newton_workspace(cm, local=True)
    code.schur_factor(J, beta, cm.nb, NWl)
    code.repeat_solve(r, cm.nb, NWl, 1)
    t1 = time.perf_counter()
    code.repeat_solve(r, cm.nb, NWl, ns)
    us_solve_local = (time.perf_counter() - t1) / ns * 1e6
    ts, hh = output_times(0.0, t_sim, h, 100.0)
    _run_fixed(cm, ts[:3], hh, 2, cm.y0, SolverOptions(), False, False)   # compile the loop
    # the bushings' internal states in the global Newton and solved by the bushings (local
    # integration), alternated three times each, the best of each kept (a shared machine)
    walls = {False: [], True: []}
    for _rep in range(3):
        for local in (False, True):
            t1 = time.perf_counter()
            _, _, st = _run_fixed(cm, ts, hh, 2, cm.y0, SolverOptions(local=local), False, False)
            walls[local].append(time.perf_counter() - t1)
            if not local:
                stats = st
            else:
                stats_local = st
    wall = min(walls[False])
    wall_local = min(walls[True])
    return {"model": {"bodies": cm.nb, "bushings": len(cm.elements), "states": cm.n,
                      "bushings_with_internal_states": with_states,
                      "jacobian_colours": int(len(cm.cptr) - 1),
                      "sparsity_percent": float(100 * cm.pattern.mean())},
            "us_per_rhs": us_rhs, "us_per_jacobian": us_jac, "us_per_factorisation": us_lu,
            "us_per_newton_solve": us_solve,
            "us_per_step": wall / max(stats["steps"], 1) * 1e6, "step_h": hh, "simulated_s": t_sim,
            "wall_s": wall, "real_time_factor": t_sim / wall, "stats": stats,
            "local_integration": {"us_per_step": wall_local / max(stats_local["steps"], 1) * 1e6,
                                  "us_per_newton_solve": us_solve_local,
                                  "real_time_factor": t_sim / wall_local,
                                  "speedup": wall / wall_local, "stats": stats_local},
            "start_s_this_process": t_first}


# A representative element of each family for ``bench elements`` (between bodies "a" and "b" at
# the origin, or on "b" alone). A family module may define BENCH_SPEC to replace or add its own.
_BENCH_SPECS = {
    "bushing": {"type": "bushing", "i": "a", "j": "b", "position": [0, 0, 0], "stiffness": [1e5, 1e5, 2e5],
                "rot_stiffness": [1e3, 1e3, 1e3], "damping": [100, 100, 100], "rot_damping": [1, 1, 1]},
    "joint": {"type": "joint", "kind": "revolute", "i": "a", "j": "b", "position": [0, 0, 0]},
    "spring_damper": {"type": "spring_damper", "i": "a", "j": "b", "point_i": [0, 0, 0.3],
                      "point_j": [0, 0, 0], "stiffness": 2e4, "damping": 1e3},
    "applied": {"type": "force", "body": "b", "point": [0, 0, 0], "direction": [0, 0, 1], "value": 10.0},
    "road_spring": {"type": "road_spring", "body": "b", "point": [0, 0, 0], "stiffness": 2e5, "free_length": 0.3},
    "nonlinear_bushing": {"type": "nonlinear_bushing", "i": "a", "j": "b", "position": [0, 0, 0],
                          "stiffness": [1e5, 1e5, 2e5], "rot_stiffness": [1e3, 1e3, 1e3],
                          "directions": {"x": {"bouc_wen": {"k": 5e4, "alpha": 0.5, "beta": 4e5, "gamma": 1e5,
                                                            "n": 1.5}},
                                         "y": {"curve": {"x": [-0.004, 0.0, 0.004], "f": [-600.0, 0.0, 800.0]}},
                                         "z": {"dynamic": {"a0": 5e4, "a1": 50.0, "b0": 1.0, "b1": 2e-3}}}},
    "coil_spring": {"type": "coil_spring", "i": "a", "j": "b", "point_i": [0, 0, 0.3], "point_j": [0, 0, 0],
                    "stiffness": 2.5e4, "preload": 4000.0, "bump_gap": 0.001},
    "damper": {"type": "damper", "i": "a", "j": "b", "point_i": [0, 0, 0.3], "point_j": [0, 0, 0],
               "mount_stiffness": 2e5},
    "rack_pinion": {"type": "rack_pinion", "i": "a", "j": "b", "position": [0, 0, 0], "backlash": 1e-5},
    "column_bearing": {"type": "column_bearing", "i": "a", "j": "b", "position": [0, 0, 0],
                       "stop_angles": [-8.0, 8.0]},
    "hands": {"type": "hands", "i": "a", "j": "b", "position": [0, 0, 0]},
    "wheel_bearing": {"type": "wheel_bearing", "i": "a", "j": "b", "position": [0, 0, 0],
                      "orientation": {"z_axis": [0, 1, 0]}},
    "disc_brake": {"type": "disc_brake", "i": "a", "j": "b", "position": [0, 0, 0], "value": 300.0,
                   "orientation": {"z_axis": [0, 1, 0]}, "btv": [{"order": 1, "amplitude": 30.0}]},
    "aero_drag": {"type": "aero_drag", "body": "b", "point": [0, 0, 0], "cd_area": 0.63},
    "non_uniformity": {"type": "non_uniformity", "i": "a", "j": "b", "position": [0, 0, 0], "radius": 0.29,
                       "orientation": {"z_axis": [0, 1, 0]},
                       "radial": {"orders": [1, 2], "amplitudes": [40.0, 15.0], "phases": [0.0, 1.0]},
                       "lateral": {"orders": [1], "amplitudes": [20.0]}},
    "rate_feedback": {"type": "rate_feedback", "i": "a", "j": "b", "position": [0, 0, 0],
                      "orientation": {"z_axis": [0, 1, 0]}, "gain": -0.05},
    "hydraulic_cylinder": {"type": "hydraulic_cylinder", "i": "a", "j": "b", "point_i": [0, 0, 0.3],
                           "point_j": [0, 0, 0], "area": 8e-4, "chamber": "ch"},
    "hydraulic_chamber": {"type": "hydraulic_chamber", "volume": 1.8e-4, "bulk_modulus": 1.2e9,
                          "leakage": 1e-12, "pressure": 3e6},
    "hydraulic_valve": {"type": "hydraulic_valve", "i": "a", "j": "b", "position": [0, 0, 0],
                        "supply": "sp", "left": "cl", "right": "cr", "area_gradient": 6e-5,
                        "underlap": 0.07, "tank_pressure": 1e5},
    "hydraulic_supply": {"type": "hydraulic_supply", "volume": 6e-5, "bulk_modulus": 5e8, "pump_flow": 1.2e-4,
                         "relief_pressure": 9e6, "leakage": 1e-13, "pressure": 2e6},
    "eps_assist": {"type": "eps_assist", "i": "a", "j": "b", "housing": "a", "position": [0, 0, 0],
                   "orientation": {"z_axis": [0, 1, 0]}, "torsion_bar_rate": 115.0, "damping_compensation": 0.5,
                   "friction_torque": 0.2, "max_gradient": 10.0, "lead_zero": 25.0, "lead_pole": 250.0,
                   "sample_rate": 2000.0, "inertia_compensation": 0.002, "return_gain": 1.5,
                   "speed_points": [0.0, 30.0], "assist_scale": [1.0, 0.4], "damping_scale": [1.0, 3.0]},
}
# elements a sample needs beside it (a cylinder's chamber, a chamber's cylinder)
_SAMPLE_PARTNERS = {
    "hydraulic_cylinder": {"ch": {"type": "hydraulic_chamber", "volume": 1.8e-4, "bulk_modulus": 1.2e9,
                                  "pressure": 3e6}},
    "hydraulic_chamber": {"cyl": {"type": "hydraulic_cylinder", "i": "a", "j": "b", "point_i": [0, 0, 0.3],
                                  "point_j": [0, 0, 0], "area": 8e-4, "chamber": "e"}},
    # a valve between its supply and two chambers (rack blocked: no cylinder), a supply feeding a valve
    "hydraulic_valve": {
        "sp": {"type": "hydraulic_supply", "volume": 6e-5, "bulk_modulus": 5e8, "pump_flow": 1.2e-4,
               "relief_pressure": 9e6, "pressure": 2e6},
        "cl": {"type": "hydraulic_chamber", "volume": 9e-5, "bulk_modulus": 7e8, "pressure": 1.2e6},
        "cr": {"type": "hydraulic_chamber", "volume": 8e-5, "bulk_modulus": 7e8, "pressure": 0.6e6}},
    "hydraulic_supply": {
        "v": {"type": "hydraulic_valve", "i": "a", "j": "b", "position": [0, 0, 0], "supply": "e", "left": "cl",
              "right": "cr", "area_gradient": 6e-5, "underlap": 0.07, "orientation": {"z_axis": [0, 1, 0]}},
        "cl": {"type": "hydraulic_chamber", "volume": 9e-5, "bulk_modulus": 7e8, "pressure": 1.2e6},
        "cr": {"type": "hydraulic_chamber", "volume": 8e-5, "bulk_modulus": 7e8, "pressure": 0.6e6}},
}


def _tire_spec():
    from judder.tire import default_tire_path
    return {"type": "tire", "wheel": "b", "tir": str(default_tire_path()), "center": [0, 0, 0.29]}


_FIRST_STEP = ("from judder.model.examples import example_path; from judder.model.load import load_model; "
               "from judder.mbs.compile import compile_model; from judder.solve.simulate import simulate; "
               "cm = compile_model(load_model(example_path('quarter_car'))); "
               "simulate(cm, t_end=1e-3, step=5e-4, output_rate=1000.0, progress=False)")


# the least a process using Numba's cache pays: import Numba, load one cached trivial function, call it
# (Numba's typing and lowering registries, its BLAS check through scipy.linalg): the first-step figure
# minus this is judder's own share
_NUMBA_FLOOR = ("from numba import njit\nimport numpy as np\n\n\n@njit(cache=True)\ndef f(x):\n"
                "    return x.sum()\n\n\nf(np.ones(3))\n")


def bench_start(repeats: int = 3) -> dict:
    """Wall seconds of whole processes, the best of ``repeats`` (issue 19's figures): ``judder
    --help``, ``judder validate`` of the default car, and a Python process from launch to the first
    steps of the cached quarter car (import, load, compile from the cache, integrate); beside them
    ``first_step_jit_s``, the first steps through Numba's cache instead of the ahead-of-time build
    (``aot_build``: whether there is one, judder.mbs.aot), and ``numba_floor_s``, a process loading
    one cached trivial Numba function. Compiled code is warmed
    first, so this measures a cached start, not a compile. Where ``PYTHONDONTWRITEBYTECODE`` is set
    (every process then compiles judder's sources, 0.05-0.15 s), ``with_bytecode`` repeats the three
    with ``.pyc`` files in a private folder, as an installed package (pip writes them) runs."""
    import os
    import shutil
    import subprocess
    import sys
    import tempfile
    exe = shutil.which("judder") or str(Path(sys.executable).with_name("judder"))
    cmds = {"help_s": [exe, "--help"],
            "validate_default_car_s": [exe, "validate", str(Path(__file__).parent / "data" / "vehicles" /
                                                            "compact_car" / "compact_car.yaml")],
            "first_step_small_model_s": [sys.executable, "-c", _FIRST_STEP]}
    no_pyc = bool(os.environ.get("PYTHONDONTWRITEBYTECODE"))

    def run(cmd, env=None) -> float:
        t0 = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        t = time.perf_counter() - t0
        if r.returncode:             # a failed command's time means nothing: say what it printed
            raise RuntimeError(f"{' '.join(cmd[:2])} ... exited {r.returncode}: {r.stderr.strip()[-500:]}")
        return t

    def best(cmd, env=None) -> float:
        return min(run(cmd, env) for _ in range(repeats))

    run(cmds["first_step_small_model_s"])       # warm the cache

    from judder.mbs import aot
    aot._state.clear()
    out: dict = {"targets_s": {"help_s": 0.3, "validate_default_car_s": 0.5, "first_step_small_model_s": 0.5},
                 "repeats": repeats, "dont_write_bytecode": no_pyc, "aot_build": aot.loaded()}
    for name, cmd in cmds.items():
        out[name] = best(cmd)
    # the same first step through Numba's cache (no ahead-of-time build: judder.mbs.aot)
    out["first_step_jit_s"] = best(cmds["first_step_small_model_s"], env={**os.environ, "JUDDER_AOT": "0"})
    with tempfile.TemporaryDirectory(prefix="judder-bench-start-") as tmp:
        script = Path(tmp) / "numba_floor.py"
        script.write_text(_NUMBA_FLOOR)
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        run([sys.executable, str(script)], env)         # compile once
        out["numba_floor_s"] = best([sys.executable, str(script)], env=env)
        if no_pyc:
            env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
            env["PYTHONPYCACHEPREFIX"] = str(Path(tmp) / "pyc")
            for cmd in cmds.values():                      # write the .pyc files
                run(cmd, env)
            out["with_bytecode"] = {name: best(cmd, env) for name, cmd in cmds.items()}
    return out


def element_sample(name: str) -> dict | None:
    """A representative element of family ``name`` between bodies "a" and "b" (or on "b"): the
    family module's ``BENCH_SPEC``, else the table above (the tyre: the default .tir file)."""
    import importlib

    from judder.elements.registry import families
    if name == "tire":
        return _tire_spec()
    fam = families()[name]
    return getattr(importlib.import_module(fam.kernel.__module__), "BENCH_SPEC", None) or _BENCH_SPECS.get(name)


def element_partners(name: str) -> dict:
    """Elements the sample of family ``name`` needs beside it, by name (its sample is named ``e``)."""
    return dict(_SAMPLE_PARTNERS.get(name, {}))


def rhs_seconds(bodies: dict, elements: dict, calls: int, repeats: int, nudge: bool = False) -> float:
    """Seconds per right-hand side of the model of ``bodies`` and ``elements`` in a compiled loop
    (the best of ``repeats`` runs of ``calls``); ``nudge``: the second body displaced 1 mm in z so
    every branch of a connector computes something."""
    from judder.mbs.compile import compile_model
    from judder.model.schema import Model
    cm = compile_model(Model.model_validate({"bodies": bodies, "elements": elements}))
    W = cm.work()
    y = cm.y0.copy()
    if nudge:
        y[13 + 2] += 1e-3
    ydot = np.empty(cm.n)
    cm.code.repeat_rhs(0.0, y, cm.M, W, ydot, 10)
    best = np.inf
    for _ in range(repeats):
        t1 = time.perf_counter()
        cm.code.repeat_rhs(0.0, y, cm.M, W, ydot, calls)
        best = min(best, (time.perf_counter() - t1) / calls)
    return best


def bench_elements(n: int = 64, calls: int = 2000) -> dict:
    """Nanoseconds per element evaluation of every registered family: the right-hand side of a model
    with ``n`` such elements between two bodies, minus the same model without them, over ``n``.
    Families listed in ``with_partners`` are timed with the partners each needs (a valve's supply
    and chambers): the figure is the group's."""

    from judder.elements.registry import families
    bodies = {"a": {"mass": 2.0, "inertia": [0.1, 0.1, 0.1], "com": [0, 0, 0.0], "velocity": [1.0, 0, 0]},
              "b": {"mass": 1.0, "inertia": [0.05, 0.06, 0.07], "com": [0, 0, 0.0], "velocity": [1.0, 0.01, 0],
                    "angular_velocity": [0.1, 3.0, 0.2]}}

    def per_call(elements) -> float:
        return rhs_seconds(bodies, elements, calls, 3, nudge=True)

    base = per_call({})
    out: dict = {}
    grouped: dict = {}
    for name in families():
        spec = element_sample(name)
        if spec is None:
            out[name] = None
            continue
        partners = element_partners(name)
        if not partners:
            t = per_call({f"e{k}": dict(spec) for k in range(n)})
            out[name] = max(0.0, (t - base) / n * 1e9)
            continue
        # a hydraulic element takes its own chambers (a chamber has at most one valve port): n
        # groups of the sample and its partners against one group, the group's cost reported
        t = per_call({k: v for g in range(n) for k, v in _sample_group(spec, partners, g).items()})
        t1 = per_call(_sample_group(spec, partners, 0))
        out[name] = max(0.0, (t - t1) / (n - 1) * 1e9)
        grouped[name] = sorted({v["type"] for v in partners.values()})
    return {"ns_per_element": out, "elements_per_model": n, "baseline_us_per_rhs": base * 1e6,
            "with_partners": grouped}


_REF_FIELDS = ("chamber", "supply", "left", "right")


def _sample_group(spec: dict, partners: dict, g: int) -> dict:
    """Sample ``e{g}`` with its own copies of the partners (``name{g}``), references renamed."""
    names = {"e": f"e{g}", **{p: f"{p}{g}" for p in partners}}

    def renamed(d):
        return {k: names.get(v, v) if k in _REF_FIELDS and isinstance(v, str) else v for k, v in d.items()}
    return {f"e{g}": renamed(spec), **{f"{p}{g}": renamed(v) for p, v in partners.items()}}


def bench_tire(n: int = 200000, repeats: int = 5) -> dict:
    """Nanoseconds per Magic Formula evaluation (combined slip, all forces and moments) in the
    compiled kernel, for each shipped .tir file: the best of ``repeats`` timed runs (the least
    disturbed on a shared machine) and their median, wall clock and process CPU time (the latter
    leaves out the time the process waits for a core), with the file's MF version."""
    from numba import njit

    from judder.jit import activate
    activate()      # mf_steady below must be a dispatcher for the loop to call it

    from judder.tire import _layout as L
    from judder.tire.mf import MODE_STEADY, mf_steady
    from judder.tire.params import load_tir

    @njit(cache=False)
    def loop(p, n, out):
        s = 0.0
        for k in range(n):
            kappa = -0.2 + 0.4 * (k % 97) / 96.0          # sweep slips so no branch is cached away
            alpha = -0.15 + 0.3 * (k % 89) / 88.0
            mf_steady(p, 4000.0 + (k % 7) * 100.0, kappa, alpha, 0.01, 20.0, 0.0, 20.0 / 0.3, MODE_STEADY, out)
            s += out[0]
        return s

    from pathlib import Path
    root = Path(__file__).parent / "data" / "tires"
    best, median, cpu_median, version = {}, {}, {}, {}
    for f in sorted(root.glob("*.tir")):
        P = load_tir(str(f))
        out = np.zeros(L.N_OUT)
        loop(P.p, 10, out)
        ts, cs = [], []
        for _ in range(repeats):
            t1, c1 = time.perf_counter(), time.process_time()
            loop(P.p, n, out)
            ts.append((time.perf_counter() - t1) / n * 1e9)
            cs.append((time.process_time() - c1) / n * 1e9)
        best[f.name], median[f.name], version[f.name] = min(ts), float(np.median(ts)), P.version
        cpu_median[f.name] = float(np.median(cs))
    return {"ns_per_evaluation": best, "median_ns_per_evaluation": median,
            "cpu_median_ns_per_evaluation": cpu_median, "version": version, "evaluations": n, "repeats": repeats}


def bench_tire_brush(v_end_kmh: float = 120.0, n: int = 8, calls: int = 2000) -> dict:
    """The brush-ring tyre (``tire_brush``): ns per evaluation of one contact in the compiled
    right-hand side (``n`` of them on a wheel, minus the model without), on the car's grid (24 x 3)
    and the shipped file's (81 x 3); and its cost per tyre per global step on the car: the judder run
    (to ``v_end_kmh``) on the brush car and on the ring car with the MF contact, back to back, their
    loop walls' difference over steps and the four tyres (so the brush's cost above the MF contact's;
    the belts, sidewalls and everything else are the same)."""
    from judder.tire import default_tire_path
    bodies = {"b": {"mass": 10.0, "inertia": [0.3, 0.5, 0.3], "com": [0, 0, 0.0], "velocity": [20.0, 0.2, 0],
                    "angular_velocity": [0.0, 66.0, 0.1]}}

    def per_call(elements) -> float:
        return rhs_seconds(bodies, elements, calls, 5)
    base = per_call({})
    tire = {"type": "tire_brush", "wheel": "b", "tir": str(default_tire_path()), "center": [0, 0, 0.29]}
    kernel = {}
    for nx, nr in ((24, 3), (81, 3)):
        t = per_call({f"t{k}": dict(tire, elements=nx, rows=nr) for k in range(n)})
        kernel[f"{nx}x{nr}"] = (t - base) / n * 1e9
    runs = {}
    for name in ("ring", "brush") * 3:                   # alternated; the best of each kept
        r = bench_judder(v_end_kmh, {"parameters.tire_model": name})
        if name not in runs or r["loop_wall_s"] < runs[name]["loop_wall_s"]:
            runs[name] = r
    steps = runs["brush"]["stats"]["steps"]
    per_step = (runs["brush"]["loop_wall_s"] - runs["ring"]["loop_wall_s"]) / (4 * steps) * 1e6
    return {"ns_per_evaluation": kernel, "us_per_tyre_per_step_above_mf": per_step, "target_us": 10.0,
            "steps": steps, "v_end_kmh": v_end_kmh,
            "real_time_factor": {k: v["real_time_factor"] for k, v in runs.items()},
            "loop_wall_s": {k: v["loop_wall_s"] for k, v in runs.items()}}


def bench_judder(v_end_kmh: float = 70.0, overrides: dict | None = None, model=None) -> dict:
    """The judder run on ``model`` (default: the shipped car) with model ``overrides`` (e.g.
    ``{"parameters.steering_type": "hydraulic"}``)."""
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    t0 = time.perf_counter()
    run = run_maneuver(judder_braking(speed_end=f"{v_end_kmh} km/h"), model, overrides=overrides or None,
                       progress=False)
    res, cm = run.result, run.cm
    total = time.perf_counter() - t0
    st = res.metadata["stats"]
    loop = st["loop_wall_s"]
    return {"states": cm.n, "bodies": cm.nb, "elements": len(cm.elements), "simulated_s": float(res.t[-1]),
            "loop_wall_s": loop, "real_time_factor": float(res.t[-1]) / loop, "setup_s": total - loop,
            "stats": st, "step_s": res.metadata["solver"]["step"]}


def bench_study(runs: int | None = None, workers: int = 2, v_end_kmh: float | None = None, rtf: float = 5.0,
                keep: Path | None = None, study: Path | None = None) -> dict:
    """Run the shipped CCD study (``paper_j_car.yaml``; ``study``: another study file) or its first
    ``runs`` runs in a temporary folder (``keep``: in that folder instead) and summarise what each run
    recorded (the ``_info`` its evaluator returns)."""
    import math
    import shutil
    import tempfile
    from importlib import resources

    import yaml

    from judder.doe.store import StudyStore
    from judder.doe.study import run_study
    from judder.errors import ModelError
    from judder.maneuvers.judder_braking import judder_braking
    for name, v in (("--runs", runs), ("--workers", workers)):
        if v is not None and v < 1:
            raise ModelError(f"must be at least 1, got {v}", field=name)
    src = Path(study) if study else resources.files("judder") / "data" / "studies" / "paper_j_car.yaml"
    spec = yaml.safe_load(src.read_text())
    full_v_end = judder_braking().settings.speed_end * 3.6
    if v_end_kmh is not None:
        spec.setdefault("maneuver_settings", {})["speed_end"] = f"{float(v_end_kmh)} km/h"
    given = spec.get("maneuver_settings", {}).get("speed_end")
    v_end = full_v_end if given is None else judder_braking(speed_end=given).settings.speed_end * 3.6
    folder = Path(keep) if keep else Path(tempfile.mkdtemp(prefix="judder-bench-study-"))
    folder.mkdir(parents=True, exist_ok=True)
    try:
        path = folder / src.name
        path.write_text(yaml.safe_dump(spec, sort_keys=False))
        t0 = time.perf_counter()
        res = run_study(path, workers=workers, progress=False, limit=runs)
        wall = time.perf_counter() - t0
        with StudyStore(res["store"]) as st:
            design = st.runs("design")
            verify = st.runs("verify")
    finally:
        if not keep:
            shutil.rmtree(folder, ignore_errors=True)
    n_design = res["n_runs"]
    n = len(design)
    ok = [r for r in design if r["status"] == "ok"]
    info = [r["info"] or {} for r in ok]

    def stat(key, rows=info):
        v = [float(i[key]) for i in rows if key in i]
        return ({"mean": float(np.mean(v)), "median": float(np.median(v)), "min": float(np.min(v)), "n": len(v)}
                if v else None)

    stages = sorted({k for i in info for k in i if k.startswith("stage.") and not k.startswith("stage.cpu.")})
    cpu_stages = sorted({k for i in info for k in i if k.startswith("stage.cpu.")})
    per_run = {"wall_s": stat("wall", [{"wall": r["wall_time"]} for r in ok]), "setup_s": stat("setup_s"),
               "loop_s": stat("loop_s"), "simulated_s": stat("simulated_s"), "cpu_s": stat("cpu_s"),
               "stages_mean_s": {k[6:]: stat(k)["mean"] for k in stages},
               "stages_cpu_mean_s": {k[10:]: stat(k)["mean"] for k in cpu_stages},
               "first_in_process_setup_s": stat("setup_s", [i for i in info if i.get("process_run") == 1]),
               "later_setup_s": stat("setup_s", [i for i in info if i.get("process_run", 0) > 1]),
               "worker_warm_up_s": [float(i["warm_up_s"]) for i in info if "warm_up_s" in i]}
    tm = res["timings"]
    rounds = math.ceil(n / max(workers, 1))
    rounds_full = math.ceil(n_design / max(workers, 1))
    med_wall = per_run["wall_s"]["median"] if per_run["wall_s"] else float("nan")
    warm = float(np.mean(per_run["worker_warm_up_s"])) if per_run["worker_warm_up_s"] else 0.0
    runs_wall = tm["design_s"] - warm          # the rounds of parallel runs, without the workers' start
    if res.get("complete") and n == n_design:
        projected = wall
        runs_part = runs_wall + sum(r["wall_time"] or 0.0 for r in verify)
        how = "measured: the whole study (design runs, fit, optimum, verification run, report)"
    else:
        # the design phase scaled by rounds of `workers` parallel runs, plus one verification run
        runs_part = runs_wall * rounds_full / max(rounds, 1) + med_wall
        projected = (wall - tm["design_s"]) + warm + runs_part
        how = (f"projected from {n} runs: design phase x {rounds_full}/{rounds} rounds, plus one verification "
               f"run; fit and report not included")
    out = {"study": spec["name"], "full_maneuver": abs(v_end - full_v_end) < 1e-9, "v_end_kmh": v_end,
           "workers": workers, "design_runs": n_design, "runs_executed": n, "runs_ok": len(ok),
           "verify_runs": len(verify), "wall_s": wall, "timings": tm,
           "runs_per_min": 60.0 * n / tm["design_s"] if tm["design_s"] > 0 else None,
           "projected_study_wall_s": projected, "projection": how, "per_run": per_run}
    # the same study with the simulation (recorded run and pre-roll) at real-time factor `rtf`: the
    # run part of the wall scales with the run time, the rest (start, fit, report) stays
    if per_run["setup_s"] and per_run["simulated_s"]:
        pre_sim = judder_braking().settings.pre_roll
        pre_wall = per_run["stages_mean_s"].get("pre_roll_s", 0.0)
        run_rtf = per_run["setup_s"]["mean"] - pre_wall + (per_run["simulated_s"]["mean"] + pre_sim) / rtf
        scale = run_rtf / per_run["wall_s"]["mean"]
        out["at_rtf"] = {"rtf": rtf, "run_s": run_rtf, "projected_study_wall_s": projected - runs_part * (1 - scale)}
    if per_run["cpu_s"] and per_run["wall_s"]:
        # on a shared machine a run's wall exceeds its CPU time by what the other processes take
        out["per_run"]["wall_per_cpu"] = per_run["wall_s"]["mean"] / per_run["cpu_s"]["mean"]
    return out


def _study_text(r: dict) -> str:
    pr = r["per_run"]
    head = (f"study {r['study']}: {r['runs_executed']} of {r['design_runs']} design runs ({r['runs_ok']} ok) on "
            f"{r['workers']} workers in {r['wall_s']:.1f} s; {r['runs_per_min']:.2f} runs/min")
    if not r["full_maneuver"]:
        head += f"\n  SHORTENED maneuver: 180 -> {r['v_end_kmh']:.0f} km/h, not the full run (180 -> 70 km/h)"
    lines = [head, f"  projected study wall {r['projected_study_wall_s']:.1f} s ({r['projection']})"]
    if pr["setup_s"]:
        lines.append(f"  per run: wall {pr['wall_s']['mean']:.2f} s = set-up {pr['setup_s']['mean']:.2f} s + "
                     f"simulation loop {pr['loop_s']['mean']:.2f} s ({pr['simulated_s']['mean']:.2f} s simulated)")
        if "wall_per_cpu" in pr:
            lines.append(f"  per run CPU {pr['cpu_s']['mean']:.2f} s (wall / CPU {pr['wall_per_cpu']:.2f}: above 1 "
                         f"the machine is shared or oversubscribed)")
        lines.append("  set-up stages (mean s): " + ", ".join(f"{k.removesuffix('_s')} {v:.3f}"
                                                           for k, v in pr["stages_mean_s"].items()))
        lines.append("  set-up stages (mean CPU s): " + ", ".join(f"{k.removesuffix('_s')} {v:.3f}"
                                                               for k, v in pr["stages_cpu_mean_s"].items()))
    if "at_rtf" in r:
        a = r["at_rtf"]
        lines.append(f"  at real-time factor {a['rtf']:g}: {a['run_s']:.2f} s per run, study about "
                     f"{a['projected_study_wall_s']:.1f} s")
    return "\n".join(lines)


def _start_time() -> float:
    """Wall time of a fresh process to import judder, compile (or load) the model and call f once."""
    code = ("import time; t=time.perf_counter(); from judder.bench import core_model; "
            "from judder.mbs.compile import compile_model; import numpy as np; m,_=core_model(); "
            "cm=compile_model(m); cm.f(0.0, cm.y0); print(time.perf_counter()-t)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def register(app: typer.Typer) -> None:
    import typer

    from judder.console import emit
    bench = typer.Typer(help="Speed benchmarks (figures printed; nothing asserted).", no_args_is_help=True)
    app.add_typer(bench, name="bench")

    @bench.command("core")
    def core_cmd(t_sim: float = typer.Option(1.0, "--t-sim", help="Simulated seconds for the step timing."),
                 as_json: bool = typer.Option(False, "--json"),
                 cold: bool = typer.Option(False, "--cold", help="Also measure a cold start (empties the cache).")):
        """Multibody core: us per RHS / Jacobian / step and real-time factor at h = 0.5 ms."""
        res = {}
        if cold:
            from judder.mbs.codegen import cache_dir
            for p in Path(cache_dir()).glob("judder_gen_*"):
                p.unlink()
            import shutil
            shutil.rmtree(Path(cache_dir()) / "__pycache__", ignore_errors=True)
            res["cold_start_s"] = _start_time()
        res["warm_start_s"] = _start_time()
        res.update(bench_core(t_sim=t_sim))
        md = res["model"]
        text = (f"{md['states']} states ({md['bodies']} bodies, {md['bushings']} bushings)\n"
                f"  rhs      {res['us_per_rhs']:8.2f} us\n  jacobian {res['us_per_jacobian']:8.1f} us "
                f"({res['model']['jacobian_colours']} colours)\n  factor   {res['us_per_factorisation']:8.1f} us\n"
                f"  solve    {res['us_per_newton_solve']:8.2f} us\n"
                f"  step     {res['us_per_step']:8.2f} us (h = {res['step_h'] * 1e3:.2f} ms)\n"
                f"  real-time factor {res['real_time_factor']:.1f}\n"
                + (f"  cold start {res['cold_start_s']:.2f} s\n" if "cold_start_s" in res else "")
                + f"  warm start {res['warm_start_s']:.2f} s")
        emit(res, as_json, text)

    @bench.command("start")
    def start_cmd(repeats: int = typer.Option(3, "--repeats", help="Processes per figure (the best is kept)."),
                  as_json: bool = typer.Option(False, "--json")):
        """Start-up of whole processes: judder --help, judder validate of the default car, launch to the
        first steps of a cached small model (wall seconds, best of --repeats)."""
        from judder.errors import ModelError
        if repeats < 1:
            raise ModelError(f"must be at least 1, got {repeats}", field="--repeats")
        res = bench_start(repeats)
        tg, pyc = res["targets_s"], res.get("with_bytecode")
        lines = [f"{k[:-2]:26s} {res[k]:6.2f} s (target {tg[k]:.1f} s)"
                 + (f", {pyc[k]:.2f} s with .pyc files" if pyc else "") for k in tg]
        lines.append(f"{'first_step, Numba cache':26s} {res['first_step_jit_s']:6.2f} s (JUDDER_AOT=0; "
                     f"ahead-of-time build {'used above' if res['aot_build'] else 'absent: run judder compile'})")
        lines.append(f"{'numba_floor (one cached fn)':26s} {res['numba_floor_s']:6.2f} s")
        emit(res, as_json, "\n".join(lines))

    @bench.command("judder")
    def judder_cmd(v_end_kmh: float = typer.Option(70.0, "--v-end", help="End speed [km/h] (70: the full run)."),
                   model: Path = typer.Option(None, "--model", help="Model file (default: the shipped car)."),
                   set_: list[str] = typer.Option(None, "--set", help="Model override PATH=VALUE (repeatable), "
                                                  "e.g. parameters.steering_type=hydraulic."),
                   as_json: bool = typer.Option(False, "--json")):
        """The judder braking maneuver on the default car: wall time and real-time factor (the
        first-run compile and the pre-roll are reported apart)."""
        from judder.model.overrides import parse_set
        res = bench_judder(v_end_kmh, parse_set(set_), model)
        emit(res, as_json, f"judder braking 180 -> {v_end_kmh:.0f} km/h: {res['simulated_s']:.2f} s simulated in "
                           f"{res['loop_wall_s']:.2f} s (real-time factor {res['real_time_factor']:.2f}); "
                           f"set-up (load, compile or cache, statics, pre-roll) {res['setup_s']:.2f} s")

    @bench.command("study")
    def study_cmd(runs: int = typer.Option(None, "--runs", help="Run only the first N design runs (default all 25)."),
                  workers: int = typer.Option(2, "--workers", help="Local worker processes."),
                  v_end_kmh: float = typer.Option(None, "--v-end", help="End speed [km/h]; above 70 shortens every "
                                                  "run (a quick check, not the full study)."),
                  rtf: float = typer.Option(5.0, "--rtf", help="Real-time factor for the projection."),
                  keep: Path = typer.Option(None, "--keep", help="Run in this folder and keep the study file."),
                  as_json: bool = typer.Option(False, "--json")):
        """The 25-run CCD study on the default car through `judder study`: wall, runs/min, set-up vs loop."""
        res = bench_study(runs, workers, v_end_kmh, rtf, keep)
        emit(res, as_json, _study_text(res))

    @bench.command("tire")
    def tire_cmd(model: str = typer.Option("mf", "--model", help="mf (the Magic Formula, per shipped file) or "
                                           "brush_ring (the brush contact in time, per evaluation and per step)"),
                 v_end_kmh: float = typer.Option(120.0, "--v-end", help="brush_ring: end speed of the judder runs "
                                                 "[km/h] (70: the full run)"),
                 as_json: bool = typer.Option(False, "--json")):
        """One Magic Formula evaluation (combined slip, all forces and moments), per shipped file; or
        the brush-ring tyre's cost (--model brush_ring)."""
        from judder.errors import ModelError
        if model == "brush_ring":
            if not 20.0 <= v_end_kmh < 180.0:
                raise ModelError(f"must be in [20, 180) km/h, got {v_end_kmh:g}", field="--v-end")
            res = bench_tire_brush(v_end_kmh)
            emit(res, as_json, "brush-ring tyre:\n" + "\n".join(
                f"  {k:6s} grid {v:8.0f} ns per evaluation" for k, v in res["ns_per_evaluation"].items())
                + f"\n  on the car: {res['us_per_tyre_per_step_above_mf']:.2f} us per tyre per step above the MF"
                f" contact (target {res['target_us']:.0f}); real-time factor brush"
                f" {res['real_time_factor']['brush']:.2f}, ring + MF {res['real_time_factor']['ring']:.2f}")
            return
        if model != "mf":
            raise ModelError(f"unknown model {model!r}; one of mf, brush_ring", field="--model")
        res = bench_tire()
        emit(res, as_json, "ns per Magic Formula evaluation:\n" + "\n".join(
            f"  {k:34s} {v:8.1f} ns" for k, v in res["ns_per_evaluation"].items()))

    @bench.command("elements")
    def elements_cmd(as_json: bool = typer.Option(False, "--json")):
        """Cost of one element evaluation, per family (ns)."""
        res = bench_elements()
        lines = [f"  {k:16s} " + ("   (no benchmark spec)" if v is None else f"{v:8.1f} ns")
                 for k, v in res["ns_per_element"].items()]
        emit(res, as_json, "ns per element evaluation:\n" + "\n".join(lines))


if __name__ == "__main__":
    print(json.dumps(bench_core(), indent=2))
