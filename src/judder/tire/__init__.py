"""judder.tire: Magic Formula tyres (MF 5.2/6.1/6.2) from ``.tir`` files, transient slip, test rig.

    from judder.tire import load_tir, evaluate, default_tire_path
    P = load_tir(default_tire_path())
    r = evaluate(P, fz=4000.0, kappa=0.05, alpha=0.02, vx=20.0)   # dict of arrays, SI

Compiled kernels for the multibody core: ``mf.mf_steady`` and ``transient.slip_derivatives`` read
the flat array ``P.p`` (slots in ``_layout``). See docs/tyres.md.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

DEFAULT_TIRE = "PacejkaBook_Defaults.tir"


def data_dir() -> Path:
    """Directory of the shipped ``.tir`` files."""
    return Path(str(resources.files("judder") / "data" / "tires"))


def default_tire_path() -> Path:
    """The default passenger-car tyre (205/60 R15 class, MF 6.1, Pacejka 2012 book values)."""
    return data_dir() / DEFAULT_TIRE


def evaluate(params, *args, **kwargs):
    """Vectorised steady-state Magic Formula; see ``judder.tire.mf.evaluate``."""
    from judder.tire.mf import evaluate as _evaluate
    return _evaluate(params, *args, **kwargs)


def __getattr__(name: str):
    # the .tir reader on first use: importing the package (the CLI's tyre group, a kernel's
    # `from judder.tire import _layout`) must not load NumPy and the reader for nothing
    if name in ("TireParameters", "build_parameters", "load_tir"):
        from judder.tire import params
        return getattr(params, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["TireParameters", "build_parameters", "load_tir", "evaluate", "default_tire_path", "data_dir",
           "DEFAULT_TIRE"]
