"""judder.doe: designs of experiments, screening, response surfaces, optimisation and studies.

Submodules import lazily so that ``import judder.doe`` stays cheap (no statsmodels/matplotlib):
factors, designs, screening, rsm, optimize, study, store, runner, report, testfunctions, cli.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Factor": "factors",
    "Design": "designs",
    "full_factorial": "designs",
    "fractional_factorial": "designs",
    "plackett_burman": "designs",
    "central_composite": "designs",
    "box_behnken": "designs",
    "latin_hypercube": "designs",
    "make_design": "designs",
    "main_effects": "screening",
    "lenth": "screening",
    "ResponseSurface": "rsm",
    "optimize": "optimize",
    "optimize_surface": "optimize",
    "optimize_evaluator": "optimize",
    "Study": "study",
    "run_study": "study",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"judder.doe.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module 'judder.doe' has no attribute {name!r}")
