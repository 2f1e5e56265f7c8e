"""The runs' entry points compiled ahead of time into an extension module (issue 19).

A process that loads Numba's cache pays Numba's start (its import, its typing and lowering
registries, the cached code's bitcode) before its first step: 0.5-0.6 s on a 2-core machine,
more than the whole start-up target. ``judder compile`` therefore also builds the functions the
runs call from Python (``ENTRIES``: the generated module's entry points and the Magic Formula behind
``judder tire eval``) with Numba's ahead-of-time compiler (``numba.pycc``) into one extension
module per generated module, for this machine's CPU (as the JIT compiles), under
``<cache>/aot/``. It links the same kernels the JIT compiled, so the numbers are the same to the
bit (tests/test_aot.py). A run calls it when it exists and was built for the run's argument types
(``entry``), and otherwise the JIT's dispatcher, which imports Numba then; nothing but speed
depends on it. ``JUDDER_AOT=0`` turns it off.

The module's file name is a key of the generated module's name (which covers judder's compiled
sources and Numba's version), the CPU, and the Python and NumPy versions, so a change of any loads nothing
stale. The library's own name adds its hash, and a manifest written after it names it, with each
function's argument types as ``fingerprint`` gives them and the library's SHA-256: a library whose
bytes differ from the hash is not loaded but removed, and a build replacing another never touches
a file a process may be loading.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

# what the runs and analyses call from Python: the generated module's entry points (None), and the Magic
# Formula's vectorised evaluation behind `judder tire eval` (module, function). The build compiles
# each one's own body with Python's error model; _eval_many's divides nothing, and every callee is
# linked as the JIT compiled it (the tyre's with NumPy's error model)
ENTRIES = {"integrate": None, "f_eval": None, "jacobian": None, "sensors_eval": None, "sensors_of": None,
           "eval_inputs": None, "mf_eval_many": ("judder.tire.mf", "_eval_many")}
FORMAT = 3                       # what this file builds; a change of it makes new names


def enabled() -> bool:
    return os.environ.get("JUDDER_AOT", "1").strip().lower() not in ("0", "off", "no", "false")


_memo: dict[int, tuple] = {}    # id -> (tuple, its fingerprint), the last few: see fingerprint


def fingerprint(x) -> str:
    """The type Numba gives ``x`` as an argument, in the terms that decide it: an array's dtype,
    dimensions, layout, whether it is writeable and aligned; a tuple's class and items; a scalar's
    Python type (so a NumPy scalar is not a float).

    A tuple's items cannot be replaced, so a tuple's fingerprint is kept while the tuple is (the
    model's arrays, the work arrays a loop passes again: cm.f costs 14 us, the car's fingerprint
    13 us and a kept one 1 us). Only an item changed in place afterwards (its ``shape``, ``dtype``
    or ``flags.writeable`` assigned) would escape it, which judder never does to these arrays."""
    if isinstance(x, np.ndarray):
        f = x.flags
        return (f"{x.dtype.str}/{x.ndim}{'C' if f.c_contiguous else 'F' if f.f_contiguous else 'A'}"
                f"{'' if f.writeable else 'r'}{'' if f.aligned else 'u'}")
    if isinstance(x, tuple):
        hit = _memo.get(id(x))
        if hit is not None and hit[0] is x:
            return hit[1]
        cls = type(x)
        fp = f"{cls.__module__}.{cls.__qualname__}({','.join([fingerprint(v) for v in x])})"
        if len(_memo) >= 16:             # a few kept alive at most (the id is only safe while it is)
            _memo.pop(next(iter(_memo)))
        _memo[id(x)] = (x, fp)
        return fp
    if type(x) is int and not -(2 ** 63) <= x < 2 ** 63:
        return "bigint"
    return f"{type(x).__module__}.{type(x).__qualname__}"


def signature(args: tuple) -> str:
    """``fingerprint`` of a call's arguments (the argument tuple itself is not kept: it holds the
    run's arrays)."""
    return ";".join([fingerprint(a) for a in args])


def _cpu() -> str:
    """What the CPU can run: its model and feature flags (Linux), else what platform says."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            want = {}
            for line in f:
                k, _, v = line.partition(":")
                k = k.strip()
                if k in ("model name", "flags", "Features", "CPU part") and k not in want:
                    want[k] = v.strip()
                if not line.strip() and want:        # the first processor's block is enough
                    break
        if want:
            return repr(sorted(want.items()))
    except OSError:
        pass
    return f"{platform.machine()} {platform.processor()}"


def build_name(gen_name: str) -> str:
    """The extension module's name for generated module ``gen_name`` on this machine (that name
    covers Numba's version: judder.mbs.codegen.closure hashes it with the sources)."""
    what = repr((FORMAT, gen_name, _cpu(), sys.version, sys.implementation.cache_tag, np.__version__))
    return "judder_aot_" + hashlib.sha256(what.encode()).hexdigest()[:16]


def folder() -> Path:
    from judder.mbs.codegen import cache_dir
    return cache_dir() / "aot"


_state: dict = {}                # this process's build: module, manifest (or None when there is none)
_recording: dict | None = None   # name -> Numba argument types, while ``build`` records a workload


def _load():
    if "mod" in _state:
        return _state["mod"], _state["manifest"]
    mod = manifest = None
    if enabled():
        from judder.mbs.codegen import module_name
        name = build_name(module_name())
        man = folder() / f"{name}.json"
        so = None
        if man.exists():
            text = None
            try:
                text = man.read_text(encoding="utf-8")
                manifest = json.loads(text)
                if not (isinstance(manifest, dict) and isinstance(manifest.get("entries"), dict)
                        and isinstance(manifest.get("sha256"), str)):
                    raise ValueError("it is not a manifest of this format")
                lib = manifest["library"]
                if not (isinstance(lib, str) and lib.startswith(name + ".") and lib.endswith(".so")
                        and "/" not in lib and "\\" not in lib):
                    raise ValueError(f"the manifest names {lib!r}, not a library of this build")
                so = folder() / lib
                # a damaged library would crash the process as it loads (a bus error), not raise:
                # its hash is checked first (3 ms)
                if hashlib.sha256(so.read_bytes()).hexdigest() != manifest["sha256"]:
                    raise ImportError("its contents are not what was built")
                spec = importlib.util.spec_from_file_location(name, so)
                mod = importlib.util.module_from_spec(spec)
                spec.loader.exec_module(mod)
                if any(not hasattr(mod, e) for e in manifest["entries"]):
                    raise ImportError("an entry point is missing")
                if time.time() - man.stat().st_mtime > 86400:
                    os.utime(man)          # last used: prune() removes builds unused for a month
            except (OSError, ImportError, ValueError, KeyError, TypeError) as exc:
                print(f"judder: the ahead-of-time build {so or man} could not be loaded ({exc}); it was "
                      "removed, this run uses Numba's cache and `judder compile` builds it again",
                      file=sys.stderr)
                _remove(man, text, so)
                mod = manifest = None
    _state.update(mod=mod, manifest=manifest)
    return mod, manifest


def _remove(man: Path, text: str | None, so: Path | None) -> None:
    """Remove a build that failed to load, unless another process has just replaced its manifest
    (a new build's library has a new name: nothing this process read is in use by it)."""
    try:
        if text is None or man.read_text(encoding="utf-8") == text:
            man.unlink(missing_ok=True)
            if so is not None:
                so.unlink(missing_ok=True)
    except OSError:
        pass


def entry(name: str, args: tuple):
    """The ahead-of-time build's ``name`` when there is one for the types of ``args``, else None
    (the caller then calls the JIT's dispatcher)."""
    if _recording is not None and name not in _recording:
        from numba import typeof
        _recording[name] = (tuple(typeof(a) for a in args), signature(args))
    mod, manifest = _load()
    if mod is None or manifest["entries"].get(name) != signature(args):
        return None
    return getattr(mod, name)


def loaded() -> bool:
    """Whether this process has a build to call (judder bench start reports it)."""
    return _load()[0] is not None


def up_to_date() -> bool:
    """Whether this version has a build of every entry point, or cannot have one: turned off, or
    its build failed on this machine (``<name>.failed`` says why; removing it tries again)."""
    if not enabled():
        return True
    from judder.mbs.codegen import module_name
    if (folder() / f"{build_name(module_name())}.failed").exists():
        return True
    mod, manifest = _load()
    return mod is not None and all(e in manifest["entries"] for e in ENTRIES)


@contextlib.contextmanager
def recording():
    """Within: each entry point's first call records its arguments' types (a dict, given)."""
    global _recording
    import numba  # noqa: F401 - the recorded types are Numba's
    _recording = {}
    try:
        yield _recording
    finally:
        _recording = None


def build(types: dict, say=None) -> bool:
    """Build ``ENTRIES`` with ``numba.pycc`` for the argument types ``recording`` gave into the
    cache. Returns whether it built; a machine without a C compiler (or anything else the build
    lacks) gets one line saying so, and the runs use Numba's cache as before."""
    import tempfile
    import warnings

    from judder.io import atomic_write
    from judder.mbs.codegen import compiled_module, module_name
    say = say or (lambda msg: print(msg, file=sys.stderr))
    if not enabled():
        return False
    missing = [e for e in ENTRIES if e not in types]
    if missing:
        raise RuntimeError(f"the recorded workload did not call {', '.join(missing)}")
    code = compiled_module()
    name = build_name(module_name())
    out = folder()
    t0 = time.perf_counter()
    say("judder: building the runs' entry points ahead of time (about 20 s; a cached run then starts "
        "without Numba)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")          # pycc is pending deprecation: nothing to act on
            from numba.pycc import CC
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix=".build-", dir=out) as tmp:
            cc = CC(name, source_module=code)
            cc.output_dir = tmp
            cc.output_file = f"{name}.so"
            cc.target_cpu = "host"                   # the JIT's code is this CPU's: the same here
            for e, where in ENTRIES.items():
                disp = getattr(code, e) if where is None else getattr(importlib.import_module(where[0]), where[1])
                sig = types[e][0]
                cres = disp.overloads.get(sig)
                if cres is None:
                    disp.compile(sig)
                    cres = disp.overloads[sig]
                cc.export(e, cres.signature)(disp.py_func)
            saved, tempfile.tempdir = tempfile.tempdir, tmp   # pycc's own work folder inside
            try:                                               # ours: gone however the build ends
                cc.compile()
            finally:
                tempfile.tempdir = saved
            lib = (Path(tmp) / f"{name}.so").read_bytes()
        digest = hashlib.sha256(lib).hexdigest()
        # named by its hash: a process loading the build this one replaces still finds its file
        library = f"{name}.{digest[:16]}.so"
        with atomic_write(out / library) as t:
            t.write_bytes(lib)
        manifest = {"generated_module": module_name(), "entries": {e: types[e][1] for e in ENTRIES},
                    "library": library, "sha256": digest}
        with atomic_write(out / f"{name}.json") as t:
            t.write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    except Exception as exc:     # noqa: BLE001 - any failure of an optional build is reported, not fatal
        why = f"{type(exc).__name__}: {str(exc).strip()[:300]}"
        marker = out / f"{name}.failed"
        try:                     # not tried again by every judder compile of this version
            with atomic_write(marker) as t:
                t.write_text(why + "\n", encoding="utf-8")
        except OSError:
            pass
        say(f"judder: no ahead-of-time build ({why}); runs load Numba's cache (about 0.5 s more a "
            f"process). Remove {marker} to try again")
        return False
    _state.clear()
    say(f"judder: ahead-of-time build done in {time.perf_counter() - t0:.0f} s")
    prune(name)
    return True


def prune(keep: str) -> None:
    """Remove the builds other than ``keep`` that no process has loaded for a month, libraries no
    manifest names (a day old: a process may still be loading a replaced one), and what a killed
    build left (its folder, a day old)."""
    import shutil

    from judder.mbs.codegen import PRUNE_AFTER_S
    now = time.time()
    try:
        used = set()
        for p in folder().glob("judder_aot_*.json"):
            if p.stem != keep and now - p.stat().st_mtime > PRUNE_AFTER_S:
                p.unlink(missing_ok=True)
                continue
            try:
                used.add(json.loads(p.read_text(encoding="utf-8"))["library"])
            except (OSError, ValueError, KeyError, TypeError):
                pass
        for f in folder().glob("judder_aot_*.so"):   # replaced builds' libraries, unused a day
            if f.name not in used and now - f.stat().st_mtime > 86400:
                f.unlink(missing_ok=True)
        for p in folder().glob("judder_aot_*.failed"):
            if p.stem != keep and now - p.stat().st_mtime > PRUNE_AFTER_S:
                p.unlink(missing_ok=True)
        for d in folder().glob(".build-*"):
            if now - d.stat().st_mtime > 86400:
                shutil.rmtree(d, ignore_errors=True)
    except OSError:
        pass                             # a cache we cannot tidy still works
