"""Generates the compiled model code: the right-hand side calling every registered element family,
followed by the solver loops of ``judder.solve.kernels`` (included as source, so they call this
right-hand side directly and Numba can cache the whole at once).

The file is written to a cache folder under a name that hashes the judder source files it depends
on (the module-level import closure of what it imports, ``kernel_sources``): editing an element or
solver source, or a helper they import, makes a new file, so a stale Numba cache is never used;
editing a report, a maneuver or the command line does not recompile anything.
"""

from __future__ import annotations

import ast
import contextlib
import hashlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import judder
from judder.elements.registry import families
from judder.io import atomic_write

_PKG = Path(judder.__file__).parent
_TEMPLATES = [_PKG / "solve" / "newton.py", _PKG / "solve" / "tangents.py",
              _PKG / "solve" / "kernels.py"]   # appended in this order
_MARK = "# --- BEGIN KERNELS ---"


_CACHE: dict[str, Path] = {}


def cache_dir() -> Path:
    """``$JUDDER_CACHE_DIR``, else ``$XDG_CACHE_HOME/judder`` or ``~/.cache/judder``. One that cannot
    be written is replaced, for this process, by a private temporary directory, with a message
    naming both and the variable to set (an unwritable cache used to fail every run)."""
    d = os.environ.get("JUDDER_CACHE_DIR")
    p = Path(d) if d else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "judder"
    if str(p) in _CACHE:
        return _CACHE[str(p)]
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=p)
        os.close(fd)
        os.unlink(probe)
        use = p
    except OSError as exc:
        use = Path(tempfile.mkdtemp(prefix="judder-cache-"))   # private (0700), never shared
        print(f"judder: cache directory {p} is not writable ({exc.strerror}); compiling into {use} for "
              "this run (set JUDDER_CACHE_DIR to a writable directory to keep the compiled code)",
              file=sys.stderr)
    _CACHE[str(p)] = use
    return use


def _module_file(name: str, root: Path) -> Path | None:
    parts = name.split(".")[1:]
    base = root.joinpath(*parts) if parts else root
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _imports(f: Path) -> set[str]:
    """The judder modules ``f`` imports at module level (where a compiled kernel's helpers come
    from: Numba resolves a kernel's callees from its module's globals, never from a function's own
    imports). ``from judder.x import y`` counts ``judder.x.y`` too, in case y is a module."""
    out: set[str] = set()
    for node in ast.parse(f.read_text()).body:
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "judder"}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and node.module.split(".")[0] == "judder":
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


def kernel_sources(modules: list[str], root: Path = _PKG) -> list[Path]:
    """The source files of ``modules`` and of every judder module they import at module level,
    transitively, with the packages' ``__init__`` files (sorted)."""
    seen: set[Path] = set()
    todo = list(modules)
    while todo:
        name = todo.pop()
        parts = name.split(".")
        for k in range(1, len(parts) + 1):          # the packages on the way are imported too
            f = _module_file(".".join(parts[:k]), root)
            if f is not None and f not in seen:
                seen.add(f)
                todo.extend(_imports(f))
    return sorted(seen)


def _kernel_modules() -> list[str]:
    mods = ["judder.mbs.arrays", "judder.mbs.bodies", "judder.mbs.signals", "judder.mbs.borrow",
            "judder.elements.registry",
            "judder.solve.newton",
            "judder.solve.tangents",
            "judder.solve.kernels"]
    return mods + [f.kernel.__module__ for f in families().values()]


def _stamps(files: list[Path]) -> dict:
    """(mtime_ns, size) of the files and mtime_ns of their folders: a folder's time changes when a
    module is added to it or removed, which may change the import closure."""
    return {"files": {str(f): [f.stat().st_mtime_ns, f.stat().st_size] for f in files},
            "dirs": {str(d): d.stat().st_mtime_ns for d in sorted({f.parent for f in files})}}


def _source_hash(root: Path = _PKG, modules: list[str] | None = None) -> str:
    """Hash of the judder source files the generated module depends on (``kernel_sources``)."""
    return closure(root, modules)[0]


def closure(root: Path = _PKG, modules: list[str] | None = None) -> tuple[str, list[str]]:
    """(hash, files) of the judder source files compiled code can reach (``kernel_sources``): the
    generated module's name covers the hash, and judder.mbs.kernel_cache keys the kernels by it.

    Parsing the closure's 50 files costs a process about 0.1 s, so the hash is kept in the cache
    folder with the files' and folders' stamps (as Python keeps .pyc files by time and size) and
    used while every stamp is the same; otherwise, or if the index is unreadable, recomputed."""
    import json
    from importlib.metadata import version
    numba_version = version("numba")     # not numba.__version__: importing Numba costs 0.3 s
    mods = modules or _kernel_modules()
    key = hashlib.sha256(json.dumps([str(root), mods, numba_version]).encode()).hexdigest()[:16]
    index = cache_dir() / f"source_hash_{key}.json"
    try:
        saved = json.loads(index.read_text())
        files = [Path(p) for p in saved["stamps"]["files"]]
        if _stamps(files) == saved["stamps"]:
            return saved["hash"], [str(f) for f in files]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        pass                             # absent, damaged or a file gone: recomputed below
    files = kernel_sources(mods, root)
    stamps = _stamps(files)              # before reading: an edit from here on shows next time
    h = hashlib.sha256()
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    h.update(numba_version.encode())
    digest = h.hexdigest()[:16]
    try:
        with atomic_write(index) as tmp:
            tmp.write_text(json.dumps({"hash": digest, "stamps": stamps}))
    except OSError:
        pass                             # an unwritable cache: the hash is recomputed next time
    return digest, [str(f) for f in files]


def kernel_call(k: int, fam) -> list[str]:
    """The generated lines calling family ``fam``'s kernel (imported as ``_k<k>``) on its rows (the
    compile helpers of judder.mbs.warmup compile each kernel for the types of these arguments)."""
    return [f"    if rng[{k}, 1] > rng[{k}, 0]:",
            f"        _k{k}(t, y, u, ip[rng[{k}, 0]:rng[{k}, 1]], fp[rng[{k}, 0]:rng[{k}, 1]], tab, "
            f"kin, F, ydot, eout{', W[3]' if fam.local else ''})"]


def _source() -> str:
    fams = list(families().values())
    lines = ["# generated by judder.mbs.codegen: do not edit", "import math", "import numpy as np",
             "from numba import njit",
             "from judder.mbs.bodies import body_kinematics, body_dynamics, body_kinematics_one, body_dynamics_one",
             "from judder.mbs.bodies import MASSLESS, massless_dynamics_one",
             "from judder.mbs.signals import eval_inputs", "from judder.mbs.arrays import ModelArrays",
             "from judder.mbs.borrow import borrowed, scratch"]
    for k, f in enumerate(fams):
        lines.append(f"from {f.kernel.__module__} import {f.kernel.__name__} as _k{k}")
    lines += ["", "", "@njit(cache=True)", "def rhs(t, y, u, ydot, M, W):",
              "    nb, bp, grav, ip, fp, tab, rng = M.nb, M.bodies, M.gravity, M.ip, M.fp, M.tab, M.rng",
              "    kin, F, eout = W[0], W[1], W[2]",
              "    body_kinematics(y, nb, kin)",
              "    F[:, :] = 0.0",
              "    ydot[:] = 0.0"]
    for k, f in enumerate(fams):
        lines += kernel_call(k, f)
    lines += ["    body_dynamics(y, nb, bp, grav, kin, F, ydot)", "", ""]
    # the element forces alone, on the kinematics already in W (the grouped Jacobian's sub-models)
    lines += ["@njit(cache=True)", "def rhs_elements(t, y, u, ydot, M, W):",
              "    ip, fp, tab, rng = M.ip, M.fp, M.tab, M.rng",
              "    kin, F, eout = W[0], W[1], W[2]"]
    for k, f in enumerate(fams):
        lines += kernel_call(k, f)
    lines += ["", ""]
    # the kinematics and the outputs of the families ``fsel`` marks (what a step's sensors read)
    lines += ["@njit(cache=True)", "def rhs_outputs(t, y, u, ydot, M, W, fsel):",
              "    nb, ip, fp, tab, rng = M.nb, M.ip, M.fp, M.tab, M.rng",
              "    kin, F, eout = W[0], W[1], W[2]",
              "    body_kinematics(y, nb, kin)",
              "    F[:, :] = 0.0",
              "    ydot[:] = 0.0"]
    for k, f in enumerate(fams):
        lines += [f"    if fsel[{k}]:"] + ["    " + ln for ln in kernel_call(k, f)]
    lines += ["", ""]
    body = ""
    for f in _TEMPLATES:
        tpl = f.read_text()
        body += tpl[tpl.index(_MARK) + len(_MARK):]
    return "\n".join(lines) + body


_loaded = None


def compiled_module():
    """The generated module (written and imported once per process)."""
    global _loaded
    if _loaded is not None:
        return _loaded
    from judder.startup import gc_deferred
    with gc_deferred():  # Numba's import and set-up: 0.05 s of cycle collections otherwise
        mod = _load_module()
    _loaded = mod
    return mod


def _numba_setup() -> None:
    """What Numba does on the first call of any compiled function (its typing and lowering
    registries: 0.15 s), done here with the rest of the set-up; left to that first call if Numba's
    internals move."""
    try:
        from numba.core.registry import cpu_target
        with _blas_check_from_files():
            cpu_target.target_context.refresh()
    except (ImportError, AttributeError):
        pass


@contextlib.contextmanager
def _blas_check_from_files():
    """Numba's arraymath, imported by that set-up, asks once whether BLAS is there by importing
    scipy.linalg (0.15-0.2 s a process; judder's compiled code calls no BLAS). While the set-up runs,
    that first question is answered from the installed files (scipy's cython_blas extension);
    every later call, as when Numba compiles an np.dot, is Numba's own check."""
    linalg = None
    if "numba.np.arraymath" not in sys.modules:
        try:
            import numba.np.linalg as linalg
            spec = importlib.util.find_spec("scipy")
            root = Path(spec.origin).parent / "linalg" if spec and spec.origin else None
            if root is None or not any(root.glob("cython_blas*")):
                linalg = None           # not installed: Numba's own check says so
        except (ImportError, AttributeError, ValueError):
            linalg = None
    if linalg is None:
        yield
        return
    real = linalg.ensure_blas
    asked = []

    def ensure_blas():
        if asked:
            return real()
        asked.append(True)

    linalg.ensure_blas = ensure_blas       # bound by arraymath as it is imported
    try:
        yield
    finally:
        linalg.ensure_blas = real


PRUNE_AFTER_S = 30 * 86400


def _mark_used(marker: Path) -> None:
    """Record a use (a marker's time: touching the cached source itself would make a Numba that
    stamps files by their time recompile)."""
    try:
        marker.touch()
    except OSError:
        pass


def prune_cache(folder: Path, keep: str, now: float | None = None) -> list[str]:
    """Remove the generated modules other than ``keep`` (with their Numba cache files) and the
    kernels' folders that no process has used for PRUNE_AFTER_S. Returns what went. A cache file
    another process still wanted costs it a compile, never a wrong result."""
    import shutil
    import time
    now = time.time() if now is None else now
    gone = []

    def last_use(*paths) -> float:
        return max((p.stat().st_mtime for p in paths if p.exists()), default=now)
    try:
        for py in folder.glob("judder_gen_*.py"):
            name = py.stem
            if name == keep or now - last_use(py, folder / f"{name}.used") < PRUNE_AFTER_S:
                continue
            for f in [py, folder / f"{name}.used", *(folder / "__pycache__").glob(f"{name}.*")]:
                f.unlink(missing_ok=True)
            gone.append(name)
        kernels = folder / "kernels"
        for d in kernels.iterdir() if kernels.is_dir() else ():
            if d.is_dir() and now - last_use(d, d / ".used") >= PRUNE_AFTER_S:
                shutil.rmtree(d, ignore_errors=True)
                gone.append(f"kernels/{d.name}")
    except OSError:
        pass                             # a cache we cannot tidy still works
    return gone


def module_name(src: str | None = None) -> str:
    """The generated module's name. It covers the generated text too: a process whose registry
    predates an edit writes a module under another name instead of a stale one under this name."""
    src = _source() if src is None else src
    return "judder_gen_" + hashlib.sha256((_source_hash() + src).encode()).hexdigest()[:16]


def _load_module():
    from judder.jit import activate
    activate()           # Numba now: the generated code's callees must be dispatchers (judder.jit)
    _numba_setup()
    src = _source()
    name = module_name(src)
    path = cache_dir() / f"{name}.py"
    # the name hashes the text, so a file there with other text is damaged (truncated by a full
    # disk or a killed writer): written again, which also makes Numba drop its cache of it
    damaged = path.exists() and path.read_bytes() != src.encode()
    if damaged:
        print(f"judder: the cached module {path} was damaged; written again (JUDDER_CACHE_DIR sets where "
              "the cache lives)", file=sys.stderr)
    if damaged or not path.exists():
        with atomic_write(path) as tmp:   # a unique temporary name: concurrent processes may both write
            tmp.write_text(src, encoding="utf-8")
        prune_cache(cache_dir(), name)   # a new version: what no process has used for a month goes
    _mark_used(cache_dir() / f"{name}.used")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod
