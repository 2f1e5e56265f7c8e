"""Property files: curves and tables (CSV), tyre files (.tir) referenced from model files.

A reference is a mapping with the single key ``file``::

    force_curve: {file: curves/damper.csv}

resolved relative to the file that contains it (the model file, or the template file for values a
template writes). The loader checks that the file exists and is readable and replaces the mapping
by the absolute path (a string); the element that uses it reads it (``read_table`` for CSV,
``judder.tire.tir.read_tir`` for ``.tir``).

CSV tables: one header row, then numbers. A header cell may carry a unit in brackets,
``velocity [m/s]``, ``force [kN]``; values are converted to SI (``deg`` -> rad, ``kN`` -> N). Lines
starting with ``#`` are comments. A reader that knows what a column holds asks for it with its
dimension (``read_table(path, dimensions=...)`` or ``Table.column(name, dimension)``): a header unit of
another dimension (``deflection [s]``) is refused; a column without a unit is taken as SI.

Trust (docs/limits.md): a reference must lie in the model file's folder tree or in judder's data
folder unless the load allows files outside (``load_model(..., allow_outside=True)``, ``judder
--allow-outside``, ``JUDDER_ALLOW_OUTSIDE=1``). Errors about a file's content name the file, line and
column but quote no cell, row or line of it (a model could point at any file the user can read).
"""

from __future__ import annotations

import contextlib
import contextvars
import csv
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from judder.errors import ModelError
from judder.model.errors import at
from judder.model.yamlio import Loc, SourceMap

DATA_DIR = Path(__file__).resolve().parent.parent / "data"
ALLOW_OUTSIDE_ENV = "JUDDER_ALLOW_OUTSIDE"
# folders the files of the model being loaded must lie in (None: anywhere); set by ``confined``
_ROOTS: contextvars.ContextVar[tuple[Path, ...] | None] = contextvars.ContextVar("judder_roots", default=None)


def allow_outside_default() -> bool:
    return os.environ.get(ALLOW_OUTSIDE_ENV, "").strip().lower() in ("1", "true", "yes", "on")


@contextlib.contextmanager
def confined(model_file: str | None, allow_outside: bool | None = None) -> Iterator[None]:
    """While loading ``model_file``: the property files and templates it names must lie in its folder
    tree or in judder's data folder (a model without a file: the working directory's tree), unless
    ``allow_outside`` (default: the environment variable ``JUDDER_ALLOW_OUTSIDE``)."""
    if allow_outside is None:
        allow_outside = allow_outside_default()
    base = Path(model_file).resolve().parent if model_file else Path.cwd().resolve()
    token = _ROOTS.set(None if allow_outside else (base, DATA_DIR))
    try:
        yield
    finally:
        _ROOTS.reset(token)


def outside_reason(p: Path, what: str) -> str | None:
    """Why the resolved path ``p`` may not be read while loading (None: it may)."""
    roots = _ROOTS.get()
    if roots is None or any(p.is_relative_to(r) for r in roots):
        return None
    return (f"{what} {str(p)!r} lies outside the model's folder {str(roots[0])!r} and judder's data "
            f"folder; allow it with --allow-outside (load_model(..., allow_outside=True), "
            f"{ALLOW_OUTSIDE_ENV}=1)")


def is_file_ref(v: Any) -> bool:
    return isinstance(v, dict) and len(v) == 1 and "file" in v


def resolve_files(doc: Any, smap: SourceMap, base_file: str | None, path: Loc = ()) -> Any:
    """Replace every ``{file: REL}`` in ``doc`` (in place) by the absolute path; ModelError if the
    file is missing or unreadable."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            if is_file_ref(v):
                doc[k] = _resolve(v["file"], smap, base_file, path + (k,))
            else:
                resolve_files(v, smap, base_file, path + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            if is_file_ref(v):
                doc[i] = _resolve(v["file"], smap, base_file, path + (i,))
            else:
                resolve_files(v, smap, base_file, path + (i,))
    return doc


def _resolve(name: Any, smap: SourceMap, base_file: str | None, path: Loc) -> str:
    src, _ = smap.locate(path)
    origin = src or base_file
    if not isinstance(name, str) or not name.strip():
        raise at(smap, path, f"a property file reference needs a file name, got {name!r}", base_file)
    base = Path(origin).resolve().parent if origin else Path.cwd()
    try:
        p = (base / name).resolve()
        found = p.is_file()
    except (OSError, ValueError):  # e.g. a NUL byte or a name too long for the file system
        found, p = False, base / repr(name)
    if not found:
        raise at(smap, path, f"property file {name!r} not found (looked for {p})", base_file)
    outside = outside_reason(p, "property file")
    if outside:
        raise at(smap, path, outside, base_file)
    if not os.access(p, os.R_OK):
        raise at(smap, path, f"property file {name!r} is not readable", base_file)
    return str(p)


# --- CSV tables -----------------------------------------------------------------------------------
_HEADER = re.compile(r"^\s*(.*?)\s*(?:\[(.*)\])?\s*$")
_PLAIN_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_ .\-]{0,39}$")


def quoted_name(name: str) -> str:
    """A column or key name for a message: quoted when it looks like a name, else left out (a
    message quotes nothing else of a file's content)."""
    return repr(name) if _PLAIN_NAME.match(name) else "(a name that is not plain text)"


@dataclass
class Table:
    """Columns of a CSV table in SI: ``table["velocity"]`` is a float array."""
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    file: str | None = None
    header_units: dict[str, str] = field(default_factory=dict)   # as written in the header ("mm")
    raw: dict[str, np.ndarray] = field(default_factory=dict, repr=False)  # as written, unconverted

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            from judder.model.errors import did_you_mean
            known = [n for n in self.columns if _PLAIN_NAME.match(n)]
            raise ModelError(f"no column {quoted_name(name)}" + did_you_mean(name, known),
                             file=self.file) from None

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def column(self, name: str, dimension: str, field: str | None = None) -> np.ndarray:
        """Column ``name`` in the SI unit of ``dimension``; ModelError if its header unit has another
        dimension. Without a unit in the header the values are taken as SI."""
        values = self[name]
        unit = self.header_units.get(name, "")
        if not unit:
            return values
        try:
            f, _ = _si_factor(unit, self.file, name, dimension)
        except ModelError as exc:
            raise ModelError(exc.reason, file=self.file, line=exc.line, field=field) from None
        return np.asarray(self.raw[name] * f, float) if name in self.raw else values


_PLAIN_UNIT = re.compile(r"^[\w\s*/^.()%\u00b0\u00b5\u00b7+\-]{1,60}$")


def _si_factor(unit: str, file: str | None, column: str, dimension: str | None = None,
               line: int = 1) -> tuple[float, str]:
    """Factor to SI and the SI unit text for a unit string from a header; with ``dimension`` (what
    the reader expects in that column) by ``to_si``'s rule, so a rate counts as the model's do."""
    from judder.units import SI_UNITS, check_unit_text, fast_unit_factor, rate_kind, to_si
    col = quoted_name(column)
    if not _PLAIN_UNIT.match(unit):
        raise ModelError(f"the unit of column {col} is not a unit name", file=file, line=line)
    check_unit_text(unit, file=file, field=f"column {col} unit")
    fast = fast_unit_factor(unit, dimension)
    if fast is not None:                 # pint's result, without importing pint (judder.units)
        return fast
    from judder.units import ureg
    try:
        q = ureg.Quantity(1.0, unit)
        base = q.to_base_units()
    except Exception:
        raise ModelError(f"unknown unit [{unit}] in column {col}", file=file, line=line) from None
    if dimension is not None:
        try:
            return to_si(q, dimension), SI_UNITS[dimension]
        except ModelError as exc:
            raise ModelError(f"column {col} [{unit}]: {exc.reason}", file=file, line=line) from None
    if base.dimensionless:  # pint keeps radians as a base unit of dimensionless angles
        return float(base.magnitude), ("rad" if "radian" in str(base.units) else "")
    if q.dimensionality == ureg.Unit("Hz").dimensionality:   # Hz and rad/s alike to pint
        kind = rate_kind(q)
        if kind == "angular":
            return to_si(q, "angular_velocity"), "rad/s"
        if kind != "mixed":
            return to_si(q, "frequency"), "Hz"
    angular = "radian" in str(base.units)
    for si in SI_UNITS.values():
        if ("rad" in si) != angular:
            continue
        try:
            return float(q.to(si).magnitude), si
        except Exception:
            continue
    return float(base.magnitude), f"{base.units:~}"


def read_table(path: str | Path, dimensions: dict[str, str] | None = None) -> Table:
    """Read a CSV table with a header row into SI columns (see the module docstring).

    ``dimensions`` (column -> a key of ``judder.units.SI_UNITS``) checks and converts those columns
    by ``to_si``'s rule: a ``frequency`` column in ``[rpm]`` is read in Hz, not in rad/s; a column
    whose unit has another dimension is an error. Messages quote no cell of the file."""
    dimensions = dimensions or {}
    p = str(path)
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = [(n, r) for n, r in enumerate(csv.reader(fh), start=1)
                    if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    except UnicodeDecodeError as exc:
        raise ModelError(f"not a text table (a byte that is not UTF-8 at offset {exc.start})", file=p) from None
    except csv.Error as exc:  # e.g. a NUL byte; csv's message names no content
        raise ModelError(f"not a CSV table ({exc})", file=p) from None
    except OSError as exc:
        raise ModelError(f"cannot read table: {exc.strerror or exc}", file=p) from None
    if not rows:
        raise ModelError("empty table: expected a header row and data rows", file=p)
    hline, header = rows[0]
    names, factors, units, given = [], [], {}, {}
    for c, cell in enumerate(header, start=1):
        m = _HEADER.match(cell)
        if m is None:       # a line break inside a quoted header cell
            raise ModelError(f"header cell {c}: {cell!r} is not a column name with an optional [unit]",
                             file=p, line=hline)
        name, unit = m.group(1), (m.group(2) or "").strip()
        if not name or name in names:
            raise ModelError(f"header cell {c}: column names must be given and distinct", file=p, line=hline)
        f, si = _si_factor(unit, p, name, dimensions.get(name), hline) if unit else (1.0, "")
        names.append(name)
        factors.append(f)
        units[name] = si
        given[name] = unit
    if len(rows) < 2:
        raise ModelError("the table has a header but no data rows", file=p, line=hline)
    raw = np.empty((len(rows) - 1, len(names)))
    for r, (line, row) in enumerate(rows[1:]):
        if len(row) != len(names):
            raise ModelError(f"expected {len(names)} values, got {len(row)}", file=p, line=line)
        for c, cell in enumerate(row):
            try:
                raw[r, c] = float(cell)
            except ValueError:
                raise ModelError(f"not a number in column {c + 1} ({quoted_name(names[c])})", file=p,
                                 line=line) from None
    data = raw * np.asarray(factors)
    bad = np.argwhere(~np.isfinite(data))
    if len(bad):
        r, c = bad[0]
        raise ModelError(f"a value in column {c + 1} ({quoted_name(names[c])}) is not finite", file=p,
                         line=rows[1 + r][0])
    return Table({n: data[:, c].copy() for c, n in enumerate(names)}, units, p, given,
                 {n: raw[:, c].copy() for c, n in enumerate(names)})
