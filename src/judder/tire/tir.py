"""Reader of TeimOrbit property files (``.tir``): blocks, sub-blocks, tables, comments, strings.

This layer knows the syntax only; ``params.py`` turns a parsed file into SI ``TireParameters``.

Syntax handled (names are case-insensitive and stored upper-case):

- ``[BLOCK]`` headers; ``(SUBBLOCK)`` headers inside a block (keys then live in ``BLOCK.SUBBLOCK``);
- ``KEY = value`` with a number, a quoted string (``'...'`` or ``"..."``) or a bare word;
- ``{col col ...}`` table headers followed by rows of numbers (e.g. ``[SHAPE]``,
  ``[DEFLECTION_LOAD_CURVE]``);
- comments from ``$`` or ``!`` to the end of the line, outside quotes; blank lines; CRLF or LF.

A block that appears twice is merged; a key given twice keeps the later value (both are recorded
in ``TirFile.duplicates`` so a caller can warn). A table given twice is replaced by the later one.
A number that is not finite (``1e400``, an overflow) is an error with its line and key.

Errors name the file, the line and the key, and quote nothing else of the file (a model may point at
any file: docs/limits.md).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from judder.errors import ModelError

_KEY_RE = re.compile(r"^([A-Za-z_][A-Za-z0-9_\-.]*)\s*=\s*(.*)$")
_BLOCK_RE = re.compile(r"^[A-Z0-9_][A-Z0-9_ \-.]{0,59}$")
_NUM_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")


@dataclass
class Entry:
    """One ``KEY = value``: the value (float or str) and the 1-based line it came from."""

    value: float | str
    line: int
    raw: str


@dataclass
class Table:
    """A ``{col col}`` table: column names and a (rows, cols) array."""

    columns: list[str]
    data: np.ndarray
    line: int


@dataclass
class TirFile:
    """A parsed ``.tir`` file: ``blocks[BLOCK][KEY] -> Entry`` and ``tables[BLOCK] -> Table``."""

    path: str | None
    blocks: dict[str, dict[str, Entry]] = field(default_factory=dict)
    tables: dict[str, Table] = field(default_factory=dict)
    duplicates: list[str] = field(default_factory=list)

    def get(self, block: str, key: str) -> Entry | None:
        return self.blocks.get(block.upper(), {}).get(key.upper())


def _strip_comment(line: str) -> str:
    """Drop a ``$``/``!`` comment that is not inside a quoted string."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return line[:i]
    return line


def _parse_number(text: str) -> float | None:
    t = text.strip()
    if _NUM_RE.match(t):
        return float(t.replace("d", "e").replace("D", "e"))
    return None


def _finite(x: float, *, path, lineno: int, key: str | None) -> float:
    if not math.isfinite(x):
        raise ModelError("number out of range (not finite in double precision)", file=path, line=lineno,
                         field=key)
    return x


def _key_name(key: str) -> str:
    return key if len(key) <= 40 else key[:40] + "..."


def _parse_value(text: str, *, path, lineno: int, key: str) -> float | str:
    t = text.strip()
    if not t:
        raise ModelError(f"no value after '{key} ='", file=path, line=lineno, field=key)
    if t[0] in "'\"":
        q = t[0]
        end = t.find(q, 1)
        if end < 0:
            raise ModelError("unterminated string (no closing quote)", file=path, line=lineno, field=key)
        if t[end + 1:].strip():
            raise ModelError("unexpected text after the string", file=path, line=lineno, field=key)
        return t[1:end]
    num = _parse_number(t)
    if num is not None:
        return _finite(num, path=path, lineno=lineno, key=key)
    if len(t.split()) > 1:
        raise ModelError("the value is neither a number nor a single word or quoted string",
                         file=path, line=lineno, field=key)
    return t  # a bare word, e.g. TYRESIDE = LEFT


def parse_tir_text(text: str, path: str | Path | None = None) -> TirFile:
    """Parse the text of a ``.tir`` file. Raises ``ModelError`` with the line of the first problem."""
    path = None if path is None else str(path)
    tir = TirFile(path=path)
    block: str | None = None
    scope: str | None = None
    table: dict | None = None  # the table being read: columns, rows, line, scope

    def close_table():
        nonlocal table
        if table is not None:
            ncol = len(table["columns"])
            data = np.array(table["rows"], dtype=np.float64).reshape(-1, ncol)
            if table["scope"] in tir.tables:
                tir.duplicates.append(f"table [{table['scope']}] (line {table['line']})")
            tir.tables[table["scope"]] = Table(table["columns"], data, table["line"])
            table = None

    if text.startswith("\ufeff"):
        text = text[1:]
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).strip()
        if not line:
            continue
        if line[0] == "[":
            close_table()
            if not line.endswith("]") or line.count("]") != 1:
                raise ModelError("unterminated block header (expected '[NAME]')", file=path, line=lineno)
            block = line[1:-1].strip().upper()
            if not block:
                raise ModelError("empty block name '[]'", file=path, line=lineno)
            if not _BLOCK_RE.match(block):
                raise ModelError("a block name is letters, digits and _ (at most 60)", file=path, line=lineno)
            if block in tir.blocks:
                tir.duplicates.append(f"block [{block}] again at line {lineno}")
            scope = block
            tir.blocks.setdefault(scope, {})
            continue
        if line[0] == "(":
            close_table()
            if not line.endswith(")"):
                raise ModelError("unterminated sub-block header (expected '(NAME)')", file=path, line=lineno)
            if block is None:
                raise ModelError("sub-block outside any [BLOCK]", file=path, line=lineno)
            sub = line[1:-1].strip().upper()
            if not _BLOCK_RE.match(sub):
                raise ModelError("a sub-block name is letters, digits and _ (at most 60)", file=path, line=lineno)
            scope = f"{block}.{sub}"
            tir.blocks.setdefault(scope, {})
            continue
        if line[0] == "{":
            close_table()
            if not line.endswith("}"):
                raise ModelError("unterminated table header (expected '{col col}')", file=path, line=lineno)
            if block is None:
                raise ModelError("table header outside any [BLOCK]", file=path, line=lineno)
            cols = [c.lower() for c in line[1:-1].replace(",", " ").split()]
            if not cols:
                raise ModelError("table header without column names", file=path, line=lineno)
            table = {"columns": cols, "rows": [], "line": lineno, "scope": scope}
            continue
        m = _KEY_RE.match(line)
        if m:
            close_table()
            key = _key_name(m.group(1).upper())
            if block is None:
                raise ModelError("a key outside any [BLOCK]", file=path, line=lineno, field=key)
            value = _parse_value(m.group(2), path=path, lineno=lineno, key=key)
            entries = tir.blocks[scope]
            if key in entries:
                tir.duplicates.append(f"{scope}.{key} at lines {entries[key].line} and {lineno}")
            entries[key] = Entry(value, lineno, m.group(2).strip())
            continue
        if table is not None:
            nums = [_parse_number(t) for t in line.replace(",", " ").split()]
            if all(n is not None for n in nums):
                if len(nums) != len(table["columns"]):
                    raise ModelError(f"table row has {len(nums)} values, the header (line {table['line']}) "
                                     f"has {len(table['columns'])}",
                                     file=path, line=lineno, field=table["scope"])
                table["rows"].extend(_finite(x, path=path, lineno=lineno, key=table["scope"]) for x in nums)
                continue
            raise ModelError("non-numeric value in a table row", file=path, line=lineno,
                             field=table["scope"])
        raise ModelError("the line is neither '[BLOCK]', 'KEY = value' nor a table row",
                         file=path, line=lineno, field=scope)
    close_table()
    return tir


def read_tir_file(path: str | Path) -> TirFile:
    """Read and parse a ``.tir`` file (any line endings; Latin-1 fallback for odd bytes)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ModelError(f"cannot read tyre property file: {exc.strerror}", file=str(p)) from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_tir_text(text, p)


def load_tir(path: str | Path):
    """Read a ``.tir`` file into SI ``TireParameters`` (see ``judder.tire.params``)."""
    from judder.tire.params import load_tir as _load
    return _load(path)
