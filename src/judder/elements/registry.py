"""The registry of element families. Adding a family: write its module, add it to ``_MODULES``."""

from __future__ import annotations

import importlib
from functools import lru_cache

from judder.elements.base import Family

_MODULES = [
    "judder.elements.bushing",
    "judder.elements.bushing_nonlinear",
    "judder.elements.joint",
    "judder.elements.spring_damper",
    "judder.elements.applied",
    "judder.elements.road_spring",
    "judder.elements.tire_mf",
    "judder.elements.tire_brush",
    "judder.elements.coil_spring",
    "judder.elements.damper",
    "judder.elements.rack_pinion",
    "judder.elements.column",
    "judder.elements.hands",
    "judder.elements.wheel_bearing",
    "judder.elements.brake",
    "judder.elements.aero",
    "judder.elements.hydraulic_chamber",
    "judder.elements.hydraulic_cylinder",
    "judder.elements.hydraulic_valve",
    "judder.elements.hydraulic_supply",
    "judder.elements.eps_assist",
    "judder.elements.tire_ring",
    "judder.elements.imbalance",
    "judder.elements.non_uniformity",
    "judder.elements.rate_feedback",
]


@lru_cache(maxsize=None)
def families() -> dict[str, Family]:
    """Family name -> Family, in a fixed order (the compiled model calls kernels in this order)."""
    out: dict[str, Family] = {}
    for mod in _MODULES:
        fam: Family = importlib.import_module(mod).FAMILY
        out[fam.name] = fam
    return out


def family_of(tag: str) -> Family:
    for fam in families().values():
        if tag in fam.tags:
            return fam
    raise KeyError(tag)


def module_names() -> list[str]:
    return list(_MODULES)
