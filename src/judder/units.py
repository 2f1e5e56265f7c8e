"""Quantities with units in model files. Everything inside judder is SI (angles in radians).

A model file may write ``"2.5 kgf/mm"``, ``"140 kgf*m"`` or ``30`` (a plain number is SI). ``to_si``
converts to a float in the SI unit of the expected dimension and raises a ModelError naming the
field when the dimension is wrong.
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
    import pint
    # pint's parsed definitions cached on disk (keyed by their content): 0.06 s instead of 0.3 s to
    # start every process (a study worker, a CLI call); without a writable cache, parse as usual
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


def _quantity_to_si(q: pint.Quantity, dimension: str, value: Any, file, field) -> float:
    import pint
    ureg = registry()
    target = _si(dimension)
    if q.dimensionless and q.units == ureg.dimensionless:
        return float(q.magnitude)  # a bare number written as a string: SI
    try:
        return float(q.to(target).magnitude)
    except pint.DimensionalityError:
        want = str(ureg.Quantity(1.0, target).dimensionality)
        raise ModelError(f"expected {dimension} [{want}], got {_dim_text(q)} (from {value!r})",
                         file=file, field=field) from None


def format_si(x: float, dimension: str) -> str:
    """A float in SI as a string with its unit, for reports."""
    return f"{x:.6g} {SI_UNITS[dimension]}"
