"""``njit`` that imports Numba on first use (issue 19).

Importing Numba costs a process about 0.25 s, and every element module defines its kernel with
``njit`` at import: a command that only reads and checks a model (``judder validate``, ``--help``)
would pay it for nothing. Until Numba is needed, ``njit`` returns a ``Lazy`` holding the Python
function and its options. ``activate()`` (the model compiler calls it before it loads the
generated code; calling a lazy function from Python does it too) imports Numba, makes each lazy
function a dispatcher and puts the dispatcher in place of the lazy one in the globals of every
module, because compiled code finds its callees there (a kernel calling ``deflection`` of
another module reads it from its own module's globals). Functions defined after activation get
Numba's ``njit`` directly, so nothing differs once Numba runs.
"""

from __future__ import annotations

import sys

_lazy: list[Lazy] = []
_numba_njit = None
_cache_for = None           # judder.mbs.kernel_cache.cache_for once configured


class Lazy:
    """A function awaiting ``numba.njit(**options)``; calling it activates Numba first."""

    def __init__(self, func, options: dict):
        self.py_func = func
        self.options = options
        self.dispatcher = None
        self.__name__ = func.__name__
        self.__qualname__ = func.__qualname__
        self.__module__ = func.__module__
        self.__doc__ = func.__doc__

    def build(self):
        """The compiled object that replaces this one at activation: a dispatcher, cached under the
        compiled closure's hash when the function is part of it (judder.mbs.kernel_cache)."""
        return _dispatcher(self.py_func, self.options)

    def __call__(self, *args, **kwargs):
        if self.dispatcher is None:
            activate()
        return self.dispatcher(*args, **kwargs)

    def __getattr__(self, name):         # a dispatcher's attributes (signatures, inspect_types...)
        if name.startswith("__"):
            raise AttributeError(name)
        if self.dispatcher is None:
            activate()
        return getattr(self.dispatcher, name)


def _dispatcher(func, options: dict):
    cache = _cache_for(func) if _cache_for is not None else None
    if cache is None:
        return _numba_njit(**options)(func)
    d = _numba_njit(**{k: v for k, v in options.items() if k != "cache"})(func)
    d._cache = cache                    # what njit(cache=True) sets, with the closure's locator
    return d


def njit(*args, **options):
    """``numba.njit``, deferred until Numba is active (same call forms: ``@njit``, ``@njit(...)``)."""
    if _numba_njit is not None:
        if args and callable(args[0]) and not options:
            return _dispatcher(args[0], {})
        if args:
            return _numba_njit(*args, **options)
        return lambda func: _dispatcher(func, options)
    if args and callable(args[0]) and not options:
        f = Lazy(args[0], {})
        _lazy.append(f)
        return f

    def wrap(func):
        f = Lazy(func, options)
        _lazy.append(f)
        return f
    return wrap


class LazyBuilt(Lazy):
    """A compiled-code helper that is not a plain ``njit`` function (a Numba ``intrinsic``):
    ``make()`` builds it when Numba activates; until then it stands in the module's globals."""

    def __init__(self, make):
        super().__init__(make, {})

    def build(self):
        return self.py_func()


def built(make):
    """Register ``make`` (returning a Numba object, e.g. an ``intrinsic``) to run at activation."""
    if _numba_njit is not None:
        return make()
    f = LazyBuilt(make)
    _lazy.append(f)
    return f


def activate() -> None:
    """Import Numba, compile-on-call dispatchers for every lazy function, patched into every
    module's globals. Idempotent."""
    global _numba_njit, _cache_for
    if _numba_njit is not None and not _lazy:
        return
    from numba import njit as numba_njit
    if _numba_njit is None:
        _cache_for = _closure_cache()
    _numba_njit = numba_njit
    while _lazy:                          # dispatchers made in definition order (callees first)
        f = _lazy.pop(0)
        f.dispatcher = f.build()
    # every module, not judder's alone: a test or a user's module that imported a kernel before
    # activation and compiles its own njit code around it needs the dispatcher too (a few ms)
    for mod in list(sys.modules.values()):
        d = getattr(mod, "__dict__", None)
        if not isinstance(d, dict):
            continue
        for key, val in list(d.items()):
            if type(val) in (Lazy, LazyBuilt):   # type, not isinstance: a proxy global may react to __class__
                d[key] = val.dispatcher


def _closure_cache():
    """``kernel_cache.cache_for`` configured for this process's closure, or None where the cache
    folder cannot be used (each function then caches, or not, as its options say)."""
    from judder.mbs import codegen, kernel_cache
    try:
        stamp, files = codegen.closure()
        kernel_cache.configure(codegen.cache_dir(), stamp, files)
    except OSError:
        return None
    return kernel_cache.cache_for


def active() -> bool:
    return _numba_njit is not None
