"""Factors of a designed experiment: levels in engineering units, coded units, model parameters.

A factor has a *natural* value in the unit an engineer writes (Shore A, deg, kgf/mm, a scale factor)
and a *coded* value, -1 at the low level and +1 at the high level. Coding is linear between the
two levels. The factor sets one or several model parameters (dotted override paths) through a
transform, always in SI:

- ``linear``: the natural value itself, converted to SI with ``unit``/``dimension``;
- ``scale``: natural value (dimensionless) times a base value per path;
- ``shore``: base stiffness per path times Gent's factor E(S)/E(S_ref) (judder.materials);
- ``angle``: a natural value in degrees (or ``unit``) set as radians.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from judder.errors import ModelError
from judder.materials import hardness_stiffness_factor
from judder.units import parse_quantity, to_si

TRANSFORMS = ("linear", "scale", "shore", "angle")


def _split_level(value: Any, name: str, which: str) -> tuple[float, str | None]:
    """A level as (magnitude, unit text or None)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value), None
    q = parse_quantity(value, field=f"factors.{name}.{which}")
    unit = None if q.dimensionless and str(q.units) == "dimensionless" else f"{q.units:~}"
    return float(q.magnitude), unit


@dataclass
class Factor:
    """One factor. ``low``/``high`` (and optionally ``centre``) are numbers in ``unit`` or strings
    such as ``"2.25 kgf/mm"``; ``base`` is one SI value (or quantity string) for every path, or a
    mapping path -> value, needed by the ``scale`` and ``shore`` transforms."""

    name: str
    paths: Sequence[str]
    low: Any
    high: Any
    centre: Any = None
    transform: str = "linear"
    unit: str | None = None
    dimension: str = "dimensionless"
    base: Any = None
    base_dimension: str | None = None
    shore_ref: float | None = None
    label: str = ""
    _si_per_unit: float = field(init=False, repr=False, default=1.0)
    _base: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        where = f"factors.{self.name}"
        if isinstance(self.paths, str):
            self.paths = [self.paths]
        self.paths = tuple(self.paths)
        if not self.paths:
            raise ModelError("a factor must set at least one parameter path", field=f"{where}.paths")
        if self.transform not in TRANSFORMS:
            raise ModelError(
                f"unknown transform {self.transform!r}; use one of {', '.join(TRANSFORMS)}",
                field=f"{where}.transform",
            )
        lo, ulo = _split_level(self.low, self.name, "low")
        hi, uhi = _split_level(self.high, self.name, "high")
        if ulo != uhi:
            raise ModelError(f"low and high levels have different units ({ulo} vs {uhi})", field=where)
        if ulo is not None:
            if self.unit is not None and self.unit != ulo:
                raise ModelError(f"levels are in {ulo} but unit says {self.unit}", field=f"{where}.unit")
            self.unit = ulo
        if not hi > lo:
            raise ModelError(f"high level ({hi}) must be above low level ({lo})", field=where)
        self.low, self.high = lo, hi
        mid = 0.5 * (lo + hi)
        if self.centre is None:
            self.centre = mid
        else:
            c, _ = _split_level(self.centre, self.name, "centre")
            # Coding is linear between low and high; a stated centre is only a rounded midpoint
            # (paper J's damper: 1.49/1.65/1.82). Refuse a centre that would need nonlinear coding.
            if abs(c - mid) > 0.05 * (hi - lo) / 2:
                raise ModelError(
                    f"centre {c} is not the midpoint {mid:g} of the levels (coding is linear)",
                    field=f"{where}.centre",
                )
            self.centre = c
        if self.transform == "angle":
            self.dimension = "angle"
            if self.unit is None:
                self.unit = "deg"
        from judder.model.suggest import did_you_mean
        from judder.units import SI_UNITS
        for key in ("dimension", "base_dimension"):
            d = getattr(self, key)
            if d is not None and d not in SI_UNITS:
                raise ModelError(f"unknown dimension {d!r}" + did_you_mean(str(d), SI_UNITS), field=f"{where}.{key}")
        if self.unit is not None:
            self._si_per_unit = to_si(f"1 {self.unit}", self.dimension, field=f"{where}.unit")
        if self.transform in ("scale", "shore"):
            if self.base is None:
                raise ModelError(f"transform {self.transform!r} needs a base value", field=f"{where}.base")
            raw = self.base if isinstance(self.base, Mapping) else {p: self.base for p in self.paths}
            missing = [p for p in self.paths if p not in raw]
            if missing:
                raise ModelError(f"no base value for {missing}", field=f"{where}.base")
            bdim = self.base_dimension or ("stiffness" if self.transform == "shore" else "dimensionless")
            self._base = {p: to_si(raw[p], bdim, field=f"{where}.base.{p}") for p in self.paths}
        if self.transform == "shore":
            self.shore_ref = float(self.centre if self.shore_ref is None else self.shore_ref)
            hardness_stiffness_factor([lo, hi], self.shore_ref)  # validates the range early

    # --- coding ---------------------------------------------------------------------------------
    @property
    def half_range(self) -> float:
        return 0.5 * (self.high - self.low)

    @property
    def midpoint(self) -> float:
        return 0.5 * (self.high + self.low)

    def to_natural(self, coded):
        """Natural value(s) in ``unit`` from coded value(s) (-1 low, +1 high)."""
        return self.midpoint + self.half_range * np.asarray(coded, dtype=float)

    def to_coded(self, natural):
        return (np.asarray(natural, dtype=float) - self.midpoint) / self.half_range

    # --- parameters -----------------------------------------------------------------------------
    def parameters(self, natural) -> dict[str, Any]:
        """Model parameter values in SI, one entry per path (arrays when ``natural`` is one)."""
        x = np.asarray(natural, dtype=float)
        if self.transform in ("linear", "angle"):
            v = x * self._si_per_unit
            return {p: v for p in self.paths}
        if self.transform == "scale":
            return {p: x * b for p, b in self._base.items()}
        f = hardness_stiffness_factor(x, self.shore_ref)
        return {p: f * b for p, b in self._base.items()}

    def describe(self) -> dict:
        return {
            "name": self.name,
            "label": self.label,
            "paths": list(self.paths),
            "low": self.low,
            "centre": self.centre,
            "high": self.high,
            "unit": self.unit,
            "transform": self.transform,
        }


def _as_2d(values, k: int) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.shape[1] != k:
        raise ValueError(f"expected {k} columns (one per factor), got {a.shape[1]}")
    return a


def to_natural(coded, factors: Sequence[Factor]) -> np.ndarray:
    """Coded matrix (n, k) -> natural matrix (n, k), column j in factor j's unit."""
    c = _as_2d(coded, len(factors))
    return np.column_stack([f.to_natural(c[:, j]) for j, f in enumerate(factors)])


def to_coded(natural, factors: Sequence[Factor]) -> np.ndarray:
    n = _as_2d(natural, len(factors))
    return np.column_stack([f.to_coded(n[:, j]) for j, f in enumerate(factors)])


def parameters(natural_row, factors: Sequence[Factor]) -> dict[str, float]:
    """The override dict ``{path: SI value}`` for one run given its natural factor values."""
    out: dict[str, float] = {}
    for f, x in zip(factors, np.ravel(np.asarray(natural_row, dtype=float)), strict=True):
        for p, v in f.parameters(x).items():
            if p in out:
                raise ModelError(f"parameter {p} is set by two factors", field=f"factors.{f.name}.paths")
            out[p] = float(v)
    return out
