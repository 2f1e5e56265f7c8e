"""Running an evaluator over many parameter sets: a local process pool or a Dask cluster.

An *evaluator* is a picklable callable ``f(params: dict[str, float]) -> dict[str, float]``. Each run
is wrapped so that an exception becomes a 'failed' result with its error text instead of stopping
the study. Results come back to the calling process one at a time through ``on_done``, which
stores them, so storage never depends on the backend.

An evaluator may also return ``"_info"``: a dict of diagnostics (set-up and simulation seconds)
kept apart from the responses. A function evaluator may carry a ``warm_up()`` attribute: the local
pool's workers call it once when they start (imports, loading compiled code), so its cost is paid
per process rather than inside the first run's time. A study keeps one pool for the design runs and
the verification runs, so the workers start (and warm up) once.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import os
import signal
import socket
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Iterator, Sequence

from judder.blas import limit_blas_threads
from judder.errors import ModelError, StudyError


def load_evaluator(spec: str, options: dict | None = None, *, file=None) -> Callable:
    """``"package.module:function"`` (+ keyword options bound with functools.partial, picklable)."""
    mod_name, sep, attr = spec.partition(":")
    if not sep or not mod_name or not attr:
        raise ModelError(
            f"evaluator must be 'package.module:function', got {spec!r}", file=file, field="evaluator"
        )
    try:
        obj = importlib.import_module(mod_name)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise ModelError(f"cannot load evaluator {spec!r}: {exc}", file=file, field="evaluator") from None
    if not callable(obj):
        raise ModelError(f"evaluator {spec!r} is not callable", file=file, field="evaluator")
    return functools.partial(obj, **options) if options else obj


# this process's share of a study: runs done here and the warm-up's cost (for the run diagnostics)
_PROCESS = {"runs": 0, "warm_up_s": None}


def _warm_up_hook(evaluator: Callable) -> Callable | None:
    fn = evaluator.func if isinstance(evaluator, functools.partial) else evaluator
    return getattr(fn, "warm_up", None)


def _die_with_parent(parent_pid: int) -> None:
    """A worker must not outlive the study process (a killed study left workers running for ever,
    holding the study file and hundreds of MB each). Linux: the kernel sends SIGKILL when the
    parent goes (prctl PR_SET_PDEATHSIG); everywhere: a thread that exits when the parent is gone
    (a changed parent pid, or the study process no longer there: forkserver workers)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes
            PR_SET_PDEATHSIG = 1
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    ppid = os.getppid()

    def gone() -> bool:
        if os.getppid() != ppid:
            return True
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            return True
        except OSError:  # exists, not ours to signal
            pass
        return False

    if gone():  # the parent died before the prctl above took effect
        os._exit(1)

    def watch() -> None:
        while not gone():
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="judder-parent-watchdog", daemon=True).start()


def _init_worker(evaluator: Callable, parent_pid: int | None = None) -> None:
    """A pool worker's start: tied to its parent's life, deaf to Ctrl-C (the study process handles
    it and stops the pool), its own run count (a forked worker inherits its parent's), then the
    evaluator's ``warm_up()`` if it has one. A failing warm-up is ignored: the runs then fail with
    the real error, recorded like any other. BLAS is capped first (judder.blas): the workers share
    the cores, where threaded OpenBLAS stalls."""
    limit_blas_threads()
    if parent_pid is not None:
        _die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _PROCESS["runs"] = 0
    hook = _warm_up_hook(evaluator)
    t0 = time.perf_counter()
    if hook is not None:
        with contextlib.suppress(Exception):
            hook()
    _PROCESS["warm_up_s"] = time.perf_counter() - t0


def execute(evaluator: Callable, params: dict) -> dict:
    """One run, in whatever process the backend chose. Never raises for the evaluator's errors."""
    t0 = time.perf_counter()
    limit_blas_threads()      # once a process: a Dask worker has no initialiser of ours
    worker = f"{socket.gethostname()}:{os.getpid()}"
    _PROCESS["runs"] += 1
    info: dict = {"process_run": _PROCESS["runs"]}
    if _PROCESS["runs"] == 1 and _PROCESS["warm_up_s"] is not None:
        info["warm_up_s"] = _PROCESS["warm_up_s"]
    try:
        out = evaluator(params)
        if not isinstance(out, dict):
            raise TypeError(f"evaluator returned {type(out).__name__}, expected a dict of responses")
        extra = out.get("_info")
        if isinstance(extra, dict):
            info.update(extra)
        responses = {str(k): float(v) for k, v in out.items() if not str(k).startswith("_")}
        return {
            "status": "ok",
            "responses": responses,
            "error": None,
            "wall_time": time.perf_counter() - t0,
            "worker": worker,
            "info": info,
        }
    except Exception as exc:  # the run failed; the study goes on
        tb = traceback.format_exc(limit=4)
        return {
            "status": "failed",
            "responses": None,
            "error": f"{type(exc).__name__}: {exc}\n{tb}",
            "wall_time": time.perf_counter() - t0,
            "worker": worker,
            "info": info,
        }


def _progress(total: int, enabled: bool | None, label: str):
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    console = Console(stderr=True)
    disable = (not console.is_terminal) if enabled is None else not enabled
    prog = Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        console=console,
        disable=disable,
        transient=False,
    )
    return prog, prog.add_task(label, total=total)


def run_tasks(
    evaluator: Callable,
    tasks: Sequence[tuple[Any, dict]],
    on_done: Callable[[Any, dict], None],
    *,
    workers: int = 2,
    scheduler: str | None = None,
    progress: bool | None = None,
    label: str = "runs",
    pool: ProcessPoolExecutor | None = None,
) -> int:
    """Evaluate ``tasks`` = [(key, params), ...]; call ``on_done(key, result)`` as each finishes.

    ``scheduler='tcp://host:port'`` uses that Dask cluster; otherwise a local process pool with
    ``workers`` processes (0 runs in this process, for debugging), or ``pool`` (from
    :func:`worker_pool`) when given. Returns the number of runs done.
    """
    if not tasks:
        return 0
    prog, tid = _progress(len(tasks), progress, label)
    done = 0

    def finish(key, res):
        nonlocal done
        on_done(key, res)
        done += 1
        prog.advance(tid)

    with prog:
        if scheduler:
            _run_dask(evaluator, tasks, finish, scheduler)
        elif workers <= 0:
            for key, params in tasks:
                finish(key, execute(evaluator, params))
        elif pool is not None:
            _run_pool(pool, evaluator, tasks, finish)
        else:
            with worker_pool(evaluator, workers) as own:
                _run_pool(own, evaluator, tasks, finish)
    return done


@contextlib.contextmanager
def worker_pool(evaluator: Callable, workers: int, scheduler: str | None = None) -> Iterator:
    """A local process pool whose workers warm the evaluator up once, or None where no local pool is
    used (a Dask scheduler, or ``workers`` 0); to share between several :func:`run_tasks` calls."""
    if scheduler or workers <= 0:
        yield None
        return
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(evaluator, os.getpid()))
    try:
        yield pool
    except BaseException:  # an interrupt or an error: the runs in flight are not waited for
        _stop(pool)
        raise
    pool.shutdown(wait=True)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the workers now (shutdown alone waits for running runs)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(Exception):
            p.terminate()
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(5)
            if p.is_alive():
                p.kill()


def _run_pool(pool: ProcessPoolExecutor, evaluator, tasks, finish) -> None:
    try:
        futs = {pool.submit(execute, evaluator, params): key for key, params in tasks}
    except BrokenProcessPool:
        raise StudyError("the worker pool is broken (a worker died in an earlier step)") from None
    try:
        for fut in as_completed(futs):
            finish(futs[fut], fut.result())
    except BrokenProcessPool:
        left = sum(1 for f in futs if not f.done() or f.exception() is not None)
        raise StudyError(
            f"a worker process died (the evaluator crashed the interpreter?); "
            f"{left} runs unfinished, resume the study to retry them"
        ) from None
    except BaseException:
        for f in futs:
            f.cancel()
        raise


def _run_dask(evaluator, tasks, finish, scheduler: str) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:  # an optional extra since issue 21
        raise StudyError(
            "a Dask scheduler needs the 'distributed' package: pip install 'judder[dask]' (or run without --scheduler)"
        ) from None
    try:
        client = Client(scheduler, timeout="15s")
    except (OSError, TimeoutError) as exc:
        raise StudyError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        futs = {}
        for key, params in tasks:
            futs[client.submit(execute, evaluator, params, pure=False)] = key
        for fut in dask_completed(list(futs)):
            finish(futs[fut], fut.result())
    finally:
        client.close()
