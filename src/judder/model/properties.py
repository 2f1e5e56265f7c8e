"""Property files: curves and tables (CSV), tyre files (.tir) referenced from model files.

A reference is a mapping with the single key ``file``::

    force_curve: {file: curves/damper.csv}

resolved relative to the file that contains it (the model file, or the template file for values a
template writes). The loader checks that the file exists and is readable and replaces the mapping
by the absolute path (a string); the element that uses it reads it (``read_table`` for CSV,
``judder.tire.tir.read_tir`` for ``.tir``).

CSV tables: one header row, then numbers. A header cell may carry a unit in brackets,
``velocity [m/s]``, ``force [kN]``; values are converted to SI (``deg`` -> rad, ``kN`` -> N). Lines
starting with ``#`` are comments.
"""

from __future__ import annotations

import csv
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from judder.errors import ModelError
from judder.model.errors import at
from judder.model.yamlio import Loc, SourceMap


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
    if not os.access(p, os.R_OK):
        raise at(smap, path, f"property file {name!r} is not readable", base_file)
    return str(p)


# --- CSV tables -----------------------------------------------------------------------------------
_HEADER = re.compile(r"^\s*(.*?)\s*(?:\[(.*)\])?\s*$")


@dataclass
class Table:
    """Columns of a CSV table in SI: ``table["velocity"]`` is a float array."""
    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)
    file: str | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.columns[name]
        except KeyError:
            from judder.model.errors import did_you_mean
            raise ModelError(f"no column {name!r}" + did_you_mean(name, self.columns),
                             file=self.file) from None

    @property
    def names(self) -> list[str]:
        return list(self.columns)


def _si_factor(unit: str, file: str, column: str, dimension: str | None = None) -> tuple[float, str]:
    """Factor to SI and the SI unit text for a unit string from a header; with ``dimension`` (what
    the reader expects in that column) by ``to_si``'s rule, so a rate counts as the model's do."""
    from judder.units import SI_UNITS, check_unit_text, rate_kind, to_si, ureg
    check_unit_text(unit, file=file, field=f"column {column!r} unit")
    try:
        q = ureg.Quantity(1.0, unit)
        base = q.to_base_units()
    except Exception as exc:
        raise ModelError(f"unknown unit [{unit}] in column {column!r}: {exc}", file=file, line=1) from None
    if dimension is not None:
        try:
            return to_si(q, dimension), SI_UNITS[dimension]
        except ModelError as exc:
            raise ModelError(f"column {column!r} [{unit}]: {exc.reason}", file=file, line=1) from None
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
    by ``to_si``'s rule: a ``frequency`` column in ``[rpm]`` is read in Hz, not in rad/s."""
    dimensions = dimensions or {}
    p = str(path)
    try:
        with open(p, newline="", encoding="utf-8") as fh:
            rows = [(n, r) for n, r in enumerate(csv.reader(fh), start=1)
                    if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ModelError(f"cannot read table: {exc}", file=p) from None
    if not rows:
        raise ModelError("empty table: expected a header row and data rows", file=p)
    hline, header = rows[0]
    names, factors, units = [], [], {}
    for cell in header:
        m = _HEADER.match(cell)
        name, unit = m.group(1), (m.group(2) or "").strip()
        if not name or name in names:
            raise ModelError(f"header cell {cell!r}: column names must be given and distinct",
                             file=p, line=hline)
        f, si = _si_factor(unit, p, name, dimensions.get(name)) if unit else (1.0, "")
        names.append(name)
        factors.append(f)
        units[name] = si
    data = np.empty((len(rows) - 1, len(names)))
    for r, (line, row) in enumerate(rows[1:]):
        if len(row) != len(names):
            raise ModelError(f"expected {len(names)} values, got {len(row)}", file=p, line=line)
        for c, cell in enumerate(row):
            try:
                data[r, c] = float(cell) * factors[c]
            except ValueError:
                raise ModelError(f"not a number in column {names[c]!r}: {cell!r}", file=p,
                                 line=line) from None
    if not np.all(np.isfinite(data)):
        raise ModelError("table contains values that are not finite", file=p)
    return Table({n: data[:, c].copy() for c, n in enumerate(names)}, units, p)
