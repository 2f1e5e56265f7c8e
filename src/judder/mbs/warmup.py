"""``judder compile``: the shipped code compiled once, ahead of the first run, on every core (issue 19).

A cold first run compiles for about two minutes on one core: the element kernels (about 90 s of
it, one after another, as the generated right-hand side calls them), then the solver loops that
call the right-hand side. The kernels are cached one by one (judder.mbs.kernel_cache), so helper
processes can compile some of them while this process compiles the right-hand side: it goes
through the families in the generated code's order, each helper from the other end, and whichever
arrives at a kernel the other has cached loads it. Helper 0 then compiles the solver functions
that do not call the right-hand side (the structured Newton solve) and, once it can, the sensors
and the partial Jacobian, which the integrator calls; this process compiles the integrator last.
Every function is compiled for the argument types the real calls give it (the types of a small
model's arrays), so the integrator and the runs load what the helpers wrote. The numbers are the
same as from a single-process compile: each function's optimised code is the same whichever
process made it (docs/architecture.md, "What is compiled when").
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

# what the runs call from Python, cached by Numba one by one (judder.mbs.aot.ENTRIES adds the
# analyses' helpers, some of which Numba does not cache on their own, and the tyre's)
ENTRY_POINTS = ("f_eval", "jacobian", "integrate", "sensors_eval")


def up_to_date() -> bool:
    """Whether this version's generated module already has cached code for every entry point the
    runs call from Python (Numba's index files beside it; their names carry the function)."""
    from judder.mbs.codegen import cache_dir, module_name
    name = module_name()
    folder = cache_dir() / "__pycache__"
    if not folder.is_dir():
        return False
    have = {p.name for p in folder.glob(f"{name}.*.nbi")}
    return all(any(n.startswith(f"{name}.{e}-") for n in have) for e in ENTRY_POINTS)


def _sample():
    """A small compiled model whose arrays give the argument types of the real calls."""
    from judder.mbs.compile import compile_model
    from judder.model.examples import example_path
    from judder.model.load import load_model
    return compile_model(load_model(example_path("quarter_car")))


def _kernel_args(cm, fam) -> tuple:
    import numpy as np
    W = cm.work()
    args = (0.0, cm.y0.copy(), W[4], cm.M.ip[0:0], cm.M.fp[0:0], cm.M.tab, W[0], W[1], np.empty(cm.n), W[2])
    return args + ((W[3],) if fam.local else ())


def _compile(disp, args) -> None:
    """Compile ``disp`` for the types of ``args`` (a Numba type stands for itself)."""
    from numba import typeof, types
    disp.compile(tuple(a if isinstance(a, types.Type) else typeof(a) for a in args))


def helper(k: int, n_helpers: int, rhs_wait_s: float = 600.0) -> None:
    """What helper k of ``n_helpers`` compiles (``python -m judder.mbs.warmup --helper k n``)."""
    import numpy as np

    from judder.elements.registry import families
    from judder.mbs.codegen import cache_dir, compiled_module, module_name
    from judder.solve.simulate import newton_workspace
    code = compiled_module()             # activates Numba with the closure's kernel cache
    cm = _sample()
    fams = list(families().values())[::-1][k::n_helpers]
    for fam in fams:                     # from the end of the generated code's order
        _compile(fam.kernel, _kernel_args(cm, fam))
    if k != 0:
        return
    NW = newton_workspace(cm)
    n, nb = cm.n, cm.nb
    J = np.zeros((n, n))
    r = np.zeros(n)
    y = cm.y0.copy()
    RB = (NW.rb_ptr, NW.rb_idx)
    from numba import types
    for name, args in (("schur_factor", (J, 1e-4, nb, NW)), ("schur_solve", (r, nb, NW)),
                       # the integrator passes its direction flag as a constant: literal types
                       ("transport", (r, nb, NW.trot, types.literal(False))),
                       ("transport", (r, nb, NW.trot, types.literal(True))),
                       ("transport_rotations", (y, nb, NW.qJ, NW.trot)), ("normalise_quaternions", (y, nb)),
                       ("record_quaternions", (y, nb, NW.qJ)), ("partial_ok", (0, y, nb, NW.qJ, RB)),
                       ("pose_predict", (y, r, y, 1e-4, nb))):
        _compile(getattr(code, name), args)
    # the rest calls the right-hand side: wait until this process's partner has cached it (or has
    # stopped: then this process has nothing left to help with)
    rhs_index = cache_dir() / "__pycache__"
    name = module_name()
    t_end = time.monotonic() + rhs_wait_s
    parent = os.getppid()
    while not any(rhs_index.glob(f"{name}.rhs-*.nbi")) and time.monotonic() < t_end:
        if os.getppid() != parent:
            return
        time.sleep(0.5)
    W = cm.work()
    du = np.zeros(0)
    ydot = np.empty(n)
    out = np.empty(max(len(cm.channel_names), 1))
    _compile(code.sensors_eval, (0.0, y, cm.M, W, du, ydot, cm.chi, cm.chf, out))
    _compile(code.sensors_step, (0.0, y, cm.M, W, du, ydot, cm.chi, cm.chf, out, NW))
    _compile(code.sensors_first, (0.0, y, cm.M, W, du, ydot, cm.chi, cm.chf, out, NW))
    _compile(code.laws_quiet, (W, NW))
    _compile(code.jacobian_part, (0.0, y, cm.M, W, du, cm.typ, cm.rptr, cm.ridx, cm.JG, J,
                                  (NW.rg_ptr, NW.rg_idx), 0))


def _main_workload() -> None:
    """What this process compiles: the shipped judder run, briefly (statics, pre-roll, the loop:
    every entry point the runs call), on the default car."""
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    run = run_maneuver(judder_braking(speed_end="179.5 km/h"), None, progress=False)
    import numpy as np
    cm = run.cm
    cm.sensors(0.0, cm.y0)              # the sensors from Python (a helper may have done it)
    W = cm.work()                       # the analyses' calls (linearize, paths, sweeps), for their types
    cm.call("sensors_of", cm.y0.copy(), W, cm.f(0.0, cm.y0, W=W), cm.chi, cm.chf,
            np.empty(len(cm.channel_names)))
    cm.call("eval_inputs", 0.0, cm.M.sig_kind, cm.M.sig_par, cm.M.sig_tab, np.empty(len(cm.input_names)))
    from judder.tire import default_tire_path
    from judder.tire.rig import tire_eval
    tire_eval(default_tire_path(), fz=4000.0)   # `judder tire eval` (judder.mbs.aot builds it too)


def compile_all(jobs: int | None = None, say=None) -> dict:
    """Compile the shipped code unless it is cached; ``jobs`` processes (default: every core).
    Returns what was done and how long it took."""
    from judder.mbs.codegen import cache_dir
    say = say or (lambda msg: print(msg, file=sys.stderr))
    from judder.mbs import aot
    t0 = time.perf_counter()
    if up_to_date():
        built = False
        if not aot.up_to_date():         # the JIT's code is cached: the build only needs the types
            with aot.recording() as types:
                _main_workload()
            built = aot.build(types, say)
        return {"compiled": False, "aot_built": built, "wall_s": time.perf_counter() - t0, "jobs": 0}
    cores = os.cpu_count() or 1
    jobs = max(1, min(jobs, cores) if jobs else cores)     # more processes than cores only compete
    n_helpers = jobs - 1
    say(f"judder: compiling the element kernels and the solver once for this version, in {jobs} "
        f"process{'es' if jobs > 1 else ''} (a minute or two)")
    env = {**os.environ, "JUDDER_CACHE_DIR": str(cache_dir())}   # the helpers use this process's cache
    # stderr to files, not pipes: a full pipe would stall a helper until this process reads it
    logs = [tempfile.TemporaryFile(mode="w+") for _ in range(n_helpers)]
    procs = [subprocess.Popen([sys.executable, "-m", "judder.mbs.warmup", "--helper", str(k), str(n_helpers)],
                              env=env, stdout=subprocess.DEVNULL, stderr=logs[k]) for k in range(n_helpers)]
    try:
        with aot.recording() as types:
            _main_workload()
    except BaseException:       # interrupted or failed: the helpers stop with it, nothing is half-written
        for p in procs:         # (Numba writes each cache file under a temporary name, then renames it)
            p.kill()
            p.wait()
        raise
    else:
        failed = []
        for p, log in zip(procs, logs):
            try:
                p.wait(timeout=120)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            if p.returncode:
                log.seek(0)
                failed.append(log.read().strip().splitlines()[-1:] or [f"exit {p.returncode}"])
    finally:
        for log in logs:
            log.close()
    for msg in failed:       # a helper only saves time: its failure is reported, never fatal
        say(f"judder: a compile helper stopped ({msg[0]}); this process compiled the rest")
    built = aot.build(types, say) if not aot.up_to_date() else False
    wall = time.perf_counter() - t0
    say(f"judder: compiled in {wall:.0f} s")
    return {"compiled": True, "aot_built": built, "wall_s": wall, "jobs": jobs, "helpers_failed": len(failed)}


def register(app) -> None:
    import typer

    @app.command("compile")
    def compile_cmd(jobs: int = typer.Option(0, "--jobs", "-j",
                                             help="Processes (default 0: one per core; at most one per core).")):
        """Compile the element kernels and the solver now (once per version), on every core, so
        the first run does not; nothing is done when the compiled code is cached."""
        from judder.errors import ModelError
        if jobs < 0:
            raise ModelError(f"must be 0 (one per core) or more, got {jobs}", field="--jobs")
        r = compile_all(jobs or None)
        if not r["compiled"] and not r["aot_built"]:
            print("judder: the compiled code is up to date", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--helper":
        helper(int(sys.argv[2]), int(sys.argv[3]))
    else:
        sys.exit("usage: python -m judder.mbs.warmup --helper K N")
