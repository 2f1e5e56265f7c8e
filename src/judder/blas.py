"""BLAS threads: one per process by default, where judder calls LAPACK on small problems.

OpenBLAS starts one thread per core. On the dense problems judder solves (a few hundred unknowns:
the statics' minimum-norm steps, the kinematics rig's least squares, dense FRF solves) the threads
gain little and stall when the other cores are busy, as with a study's second worker: LAPACK calls of
5-10 ms took 0.2-0.7 s (docs/architecture.md). ``limit_blas_threads`` caps the BLAS libraries
already loaded (threadpoolctl) and, through ``OPENBLAS_NUM_THREADS``/``MKL_NUM_THREADS``, those
loaded later and child processes. ``JUDDER_BLAS_THREADS`` sets the cap (0: the libraries' own).
The CLI and each study worker call it at their start; results do not depend on it.
"""

from __future__ import annotations

import contextlib
import functools
import os

_ENV_VARS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
_STATE: dict = {"limit": None, "done": False}


def _cap() -> int | None:
    raw = os.environ.get("JUDDER_BLAS_THREADS", "1").strip()
    try:
        n = int(raw)
    except ValueError:
        n = 1
    return n if n > 0 else None


def limit_blas_threads() -> int | None:
    """Cap BLAS threads in this process (once; later calls return the same cap). The cap, or None."""
    if _STATE["done"]:
        return _STATE["limit"]
    _STATE["done"] = True
    n = _cap()
    if n is None:
        return None
    for var in _ENV_VARS:
        os.environ[var] = str(n)
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:       # an environment not yet refreshed from pyproject: the env vars still act
        pass                  # on libraries loaded from now on
    else:
        _STATE["controller"] = threadpool_limits(limits=n, user_api="blas")
    _STATE["limit"] = n
    return n


def blas_threads() -> int:
    """The largest thread count among the BLAS libraries loaded in this process (1 when none are)."""
    from threadpoolctl import threadpool_info
    return max([d["num_threads"] for d in threadpool_info() if d.get("user_api") == "blas"], default=1)


@functools.lru_cache(maxsize=1)
def _controller():
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:
        return None
    return ThreadpoolController()     # lists the loaded libraries once (3 ms); a limit then costs ~0.1 ms


@contextlib.contextmanager
def one_thread():
    """BLAS at one thread inside the block, restored after: for a library function's small LAPACK
    call (the statics' step) in a process that has not capped its threads (a notebook, a test)."""
    ctl = _controller()
    if ctl is None:
        yield
        return
    with ctl.limit(limits=1, user_api="blas"):
        yield
