"""Quantities with units in model files. Everything inside judder is SI (angles in radians).

A model file may write ``"2.5 kgf/mm"``, ``"140 kgf*m"`` or ``30`` (a plain number is SI). ``to_si``
converts to a float in the SI unit of the expected dimension and raises a ModelError naming the
field when the dimension is wrong.

Rates (``frequency`` in Hz, ``angular_velocity`` in rad/s): pint takes the radian as dimensionless,
so on its own it converts "10 Hz" to 10 rad/s and "600 rpm" to 62.8 Hz. ``to_si`` counts instead
(``rate_kind``): a unit with an angle (rad/s, deg/s, rpm, turn/s) is angular, hertz (any prefix)
counts cycles, one revolution or cycle being 2 pi rad. So "10 Hz" as an angular velocity is
62.83 rad/s and "600 rpm" as a frequency is 10 Hz. A bare "1/s" (or "1/min") names neither: as a
frequency it is Hz (SI: Hz = 1/s), as an angular velocity it is refused (write rad/s or Hz).
"""

from __future__ import annotations

import functools
import math
import re
from typing import TYPE_CHECKING, Any

from judder.errors import ModelError

if TYPE_CHECKING:
    import pint

# pint (0.18 s to import, with the dask it pulls in) is imported on the first quantity with units:
# a model written in plain SI numbers, the benchmarks and a study worker's loop never need it.
# ``ureg`` and ``Q_`` stay importable from here (module __getattr__).


@functools.lru_cache(maxsize=None)
def registry() -> pint.UnitRegistry:
    """The unit registry, made on first use."""
    # pint's parsed definitions cached on disk (keyed by their content): 0.06 s instead of 0.3 s to
    # start every process (a study worker, a CLI call); without a writable cache, parse as usual.
    # The cache holds pickles (docs/limits.md): JUDDER_PINT_CACHE=0 turns it off
    import os

    import pint
    if os.environ.get("JUDDER_PINT_CACHE", "").strip().lower() in ("0", "false", "no", "off"):
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    try:
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def __getattr__(name: str):
    if name == "ureg":
        return registry()
    if name == "Q_":
        return registry().Quantity
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

# Expected dimension name -> SI unit used inside judder.
SI_UNITS: dict[str, str] = {
    "dimensionless": "dimensionless",
    "length": "m",
    "mass": "kg",
    "time": "s",
    "angle": "rad",
    "force": "N",
    "torque": "N*m",
    "stiffness": "N/m",
    "rot_stiffness": "N*m/rad",
    "damping": "N*s/m",
    "rot_damping": "N*m*s/rad",
    "inertia": "kg*m^2",
    "velocity": "m/s",
    "angular_velocity": "rad/s",
    "acceleration": "m/s^2",
    "frequency": "Hz",
    "pressure": "Pa",
    "power": "W",
    "energy": "J",
    "area": "m^2",
    "density": "kg/m^3",
}


@functools.lru_cache(maxsize=None)
def _si(dimension: str) -> pint.Unit:
    return registry().Unit(SI_UNITS[dimension])


def _dim_text(q: pint.Quantity) -> str:
    d = str(q.dimensionality)
    return "dimensionless" if d == "dimensionless" else d


# pint evaluates '**' / '^' with Python's integer power: '9**9**9 kg' never returns. A unit string
# may hold powers of plain numbers up to this size, never chained and never computed exponents.
MAX_EXPONENT = 16
MAX_QUANTITY_TEXT = 1000
_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_SUPERSCRIPT_RUN = re.compile("[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+")
_POWER = re.compile(r"(\*\*|\^)\s*(\(?\s*[+-]?\s*(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\s*\)?)?")


def check_unit_text(text: str, *, field: str | None = None, file: str | None = None) -> None:
    """Refuse a quantity or unit string that would make pint do unbounded work (before pint sees it):
    longer than MAX_QUANTITY_TEXT, an exponent that is not a plain number, larger than MAX_EXPONENT,
    or chained (``a**b**c``)."""
    if len(text) > MAX_QUANTITY_TEXT:
        raise ModelError(f"quantity text of {len(text)} characters; at most {MAX_QUANTITY_TEXT}",
                         file=file, field=field)
    t = _SUPERSCRIPT_RUN.sub(lambda m: "**" + m.group().translate(_SUPERSCRIPTS), text)
    for m in _POWER.finditer(t):
        exp = m.group(2)
        if exp is None or (exp.strip().startswith("(") != exp.strip().endswith(")")):
            raise ModelError(f"exponent in {text!r} must be a plain number", file=file, field=field)
        if abs(float(exp.strip(" ()").replace(" ", ""))) > MAX_EXPONENT:
            raise ModelError(f"exponent {exp.strip()} in {text!r} is too large (at most {MAX_EXPONENT})",
                             file=file, field=field)
        if t[m.end():].lstrip().startswith(("**", "^")):
            raise ModelError(f"chained exponents in {text!r}: write one power", file=file, field=field)


def parse_quantity(value: Any, *, field: str | None = None, file: str | None = None) -> pint.Quantity:
    """Parse a number or a string with units into a pint quantity."""
    if isinstance(value, str):
        check_unit_text(value, field=field, file=file)
    import pint
    ureg = registry()
    if isinstance(value, bool):
        raise ModelError(f"expected a number or a quantity with units, got {value!r}", file=file, field=field)
    if isinstance(value, (int, float)):
        return ureg.Quantity(float(value), "dimensionless")
    if isinstance(value, pint.Quantity):
        return value
    if isinstance(value, str):
        try:
            q = ureg.Quantity(value.strip())
        except Exception as exc:  # pint raises several unrelated types
            raise ModelError(f"cannot read quantity {value!r}: {exc}", file=file, field=field) from None
        if not isinstance(q, pint.Quantity):
            q = ureg.Quantity(float(q), "dimensionless")
        return q
    raise ModelError(f"expected a number or a quantity with units, got {type(value).__name__}",
                     file=file, field=field)


def to_si(value: Any, dimension: str, *, field: str | None = None, file: str | None = None) -> float:
    """Convert ``value`` to a float in the SI unit of ``dimension`` (a key of SI_UNITS).

    Plain numbers are taken as SI already. Angles: ``"30 deg"`` -> 0.5236 rad. A wrong dimension raises
    ModelError with both dimensions, e.g. ``front.spring.stiffness: expected stiffness [mass] /
    [time] ** 2, got [length]``.
    """
    if dimension not in SI_UNITS:
        raise ValueError(f"unknown dimension {dimension!r}")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        x = float(value)
    elif isinstance(value, str):
        try:
            x = _text_to_si(value, dimension)
        except ModelError as exc:
            raise ModelError(exc.reason, file=file, field=field) from None
    else:
        x = _quantity_to_si(parse_quantity(value, field=field, file=file), dimension, value, file, field)
    if not math.isfinite(x):
        raise ModelError(f"value {value!r} is not finite", file=file, field=field)
    return x


@functools.lru_cache(maxsize=16384)
def _text_to_si(text: str, dimension: str) -> float:
    # a model file repeats the same few hundred unit strings, and a study loads it once a run: pint
    # parses each string once a process (errors are not cached: they are raised every time)
    return _quantity_to_si(parse_quantity(text), dimension, text, None, None)


def rate_kind(q: pint.Quantity) -> str:
    """How a quantity of dimension 1/[time] counts (module docstring): ``"angular"`` (an angle per
    time), ``"cyclic"`` (hertz), ``"bare"`` (1/s, 1/min) or ``"mixed"`` (e.g. rad^2/s, Hz*s/min...)."""
    ureg = registry()
    rad = dict(q.to_root_units().unit_items()).get("radian", 0)
    hz = sum(e for n, e in q.unit_items()
             if any(u == "hertz" for _, u, _ in ureg.parse_unit_name(n)))
    if rad == 1 and hz in (0, 1):
        return "angular"          # an angle per time; an extra hertz factor cannot turn it cyclic
    if rad == 0 and hz == 1:
        return "cyclic"
    if rad == 0 and hz == 0:
        return "bare"
    return "mixed"


_RATES = ("frequency", "angular_velocity")


def _rate_to_si(q: pint.Quantity, dimension: str, value: Any, file, field) -> float:
    """Hz or rad/s of a rate by the counting rule of the module docstring."""
    kind = rate_kind(q)
    if kind == "angular":
        w = float(q.to_root_units().magnitude)      # root units of an angle rate: rad/s
        return w if dimension == "angular_velocity" else w / (2.0 * math.pi)
    if kind == "cyclic" or (kind == "bare" and dimension == "frequency"):
        f = float(q.to("Hz").magnitude)
        return f if dimension == "frequency" else 2.0 * math.pi * f
    if kind == "bare":
        raise ModelError(f"{value!r} is ambiguous as an angular velocity (radians or cycles per time?): "
                         "write rad/s, deg/s, rpm or Hz", file=file, field=field)
    raise ModelError(f"{value!r} is neither an angle nor cycles per time: write rad/s, deg/s or rpm for "
                     "an angular velocity, Hz for a frequency", file=file, field=field)


def _quantity_to_si(q: pint.Quantity, dimension: str, value: Any, file, field) -> float:
    import pint
    ureg = registry()
    target = _si(dimension)
    if q.dimensionless and q.units == ureg.dimensionless:
        return float(q.magnitude)  # a bare number written as a string: SI
    if dimension in _RATES and q.dimensionality == target.dimensionality:
        return _rate_to_si(q, dimension, value, file, field)
    try:
        return float(q.to(target).magnitude)
    except pint.DimensionalityError:
        want = str(ureg.Quantity(1.0, target).dimensionality)
        raise ModelError(f"expected {dimension} [{want}], got {_dim_text(q)} (from {value!r})",
                         file=file, field=field) from None


def format_si(x: float, dimension: str) -> str:
    """A float in SI as a string with its unit, for reports."""
    return f"{x:.6g} {SI_UNITS[dimension]}"
