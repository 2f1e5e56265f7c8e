"""Numba's cache for the element kernels and their helpers, keyed by the compiled code's sources.

Numba keys a cached function by its own source file only: a kernel whose helper in another file
changed would load stale code that still calls the old helper (a tyre helper's cache had to be
deleted by hand). The functions of the compiled closure (``codegen.closure``: the element families,
the tyre and body helpers they call) are cached here instead, under
``<cache>/kernels/<closure hash>/<module>/``, with the closure's hash as the stamp: an edit to any
file of the closure makes a new folder, as it makes a new generated module.

Cached one by one, the kernels can be compiled by several processes at once and loaded by the one
that compiles the generated right-hand side (``judder compile``, judder/mbs/warmup.py). Loading a
cached kernel links the same optimised bitcode into the right-hand side as compiling it in-process
(Numba keeps it beside the object code), so the generated code, and every number, is the same.
Imported at Numba's activation (judder.jit) only.
"""

from __future__ import annotations

import os

from numba.core.caching import CompileResultCacheImpl, FunctionCache, _CacheLocator

_state: dict = {"folder": None, "stamp": None, "files": frozenset()}


class _ClosureLocator(_CacheLocator):
    """A function of the closure: its folder under the closure's hash, the hash as its stamp."""

    def __init__(self, py_func, path: str, stamp: str):
        self._lineno = py_func.__code__.co_firstlineno
        self._path = path
        self._stamp = stamp

    def ensure_cache_path(self):
        os.makedirs(self._path, exist_ok=True)    # codegen.cache_dir() has checked it is writable

    def get_cache_path(self):
        return self._path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if _state["folder"] is None or os.path.realpath(py_file) not in _state["files"]:
            return None                  # not ours: Numba's own locators decide
        self = cls(py_func, os.path.join(_state["folder"], py_func.__module__), _state["stamp"])
        try:
            self.ensure_cache_path()
        except OSError:
            return None
        return self


class _ClosureImpl(CompileResultCacheImpl):
    _locator_classes = [_ClosureLocator, *CompileResultCacheImpl._locator_classes]


class ClosureCache(FunctionCache):
    _impl_class = _ClosureImpl


def configure(folder: str, stamp: str, files) -> None:
    """Cache the functions defined in ``files`` under ``folder``/``stamp``."""
    _state["folder"] = os.path.join(str(folder), "kernels", stamp)
    _state["stamp"] = stamp
    try:                                 # a use, for codegen.prune_cache
        os.makedirs(_state["folder"], exist_ok=True)
        with open(os.path.join(_state["folder"], ".used"), "a"):
            os.utime(os.path.join(_state["folder"], ".used"))
    except OSError:
        pass
    _state["files"] = frozenset(os.path.realpath(str(f)) for f in files)


class _OnFirstUse:
    """A ``ClosureCache`` made when the dispatcher first compiles: a process that loads the
    generated code from Numba's cache never compiles a kernel, and making ~200 caches (a folder,
    a locator each) at activation cost every process about 20 ms."""

    def __init__(self, py_func):
        self._py_func = py_func
        self._cache = None

    def __getattr__(self, name):
        if self._cache is None:
            self._cache = ClosureCache(self._py_func)
        return getattr(self._cache, name)


def cache_for(py_func):
    """A cache under the closure's hash for ``py_func`` if it is defined in the closure, else None."""
    code = getattr(py_func, "__code__", None)
    if _state["folder"] is None or code is None or os.path.realpath(code.co_filename) not in _state["files"]:
        return None
    return _OnFirstUse(py_func)


def folder() -> str | None:
    return _state["folder"]
