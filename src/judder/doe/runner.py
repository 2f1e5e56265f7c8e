"""Running an evaluator over many parameter sets: a local process pool or a Dask cluster.

An *evaluator* is a picklable callable ``f(params: dict[str, float]) -> dict[str, float]``. Each run
is wrapped so that an exception becomes a 'failed' result with its error text instead of stopping
the study. Results come back to the calling process one at a time through ``on_done``, which
stores them, so storage never depends on the backend.
"""

from __future__ import annotations

import functools
import importlib
import os
import socket
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Sequence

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


def execute(evaluator: Callable, params: dict) -> dict:
    """One run, in whatever process the backend chose. Never raises for the evaluator's errors."""
    t0 = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        out = evaluator(params)
        if not isinstance(out, dict):
            raise TypeError(f"evaluator returned {type(out).__name__}, expected a dict of responses")
        responses = {str(k): float(v) for k, v in out.items()}
        return {
            "status": "ok",
            "responses": responses,
            "error": None,
            "wall_time": time.perf_counter() - t0,
            "worker": worker,
        }
    except Exception as exc:  # the run failed; the study goes on
        tb = traceback.format_exc(limit=4)
        return {
            "status": "failed",
            "responses": None,
            "error": f"{type(exc).__name__}: {exc}\n{tb}",
            "wall_time": time.perf_counter() - t0,
            "worker": worker,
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
) -> int:
    """Evaluate ``tasks`` = [(key, params), ...]; call ``on_done(key, result)`` as each finishes.

    ``scheduler='tcp://host:port'`` uses that Dask cluster; otherwise a local process pool with
    ``workers`` processes (0 runs in this process, for debugging). Returns the number of runs done.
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
        else:
            _run_pool(evaluator, tasks, finish, workers)
    return done


def _run_pool(evaluator, tasks, finish, workers: int) -> None:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futs = {pool.submit(execute, evaluator, params): key for key, params in tasks}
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
    except ImportError:  # pragma: no cover - dask is a dependency
        raise StudyError("the Dask backend needs the 'distributed' package") from None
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
