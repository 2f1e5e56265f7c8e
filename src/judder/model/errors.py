"""Turning validation failures into ModelErrors that name the file, the line and the field."""

from __future__ import annotations

import re
from typing import Any

from pydantic import ValidationError

from judder.errors import ModelError
from judder.model.suggest import did_you_mean  # noqa: F401  (imported from here by many modules)
from judder.model.yamlio import Loc, SourceMap, dotted


def real_path(doc: Any, loc: tuple) -> Loc:
    """A pydantic ``loc`` reduced to the keys that exist in the raw data.

    Pydantic inserts the tag of a discriminated union (``elements.x.spring_damper.stiffness``) and
    the member type of a plain union (``...point.tuple[float, float, float].1``); those are skipped.
    """
    out: list[str | int] = []
    node = doc
    for part in loc:
        if isinstance(node, dict) and part in node:
            out.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            out.append(part)
            node = node[part]
        elif isinstance(node, dict) and part == node.get("type"):
            continue  # the tag of a discriminated union
        elif isinstance(node, dict) and isinstance(part, str) and not _looks_like_type(part):
            out.append(part)  # a missing or unknown key: still the field the user has to see
            node = None
        # else: a union member's name; skip it
    return tuple(out)


def _looks_like_type(part: str) -> bool:
    plain = {"str", "int", "float", "bool", "list", "dict", "tuple"}
    return "[" in part or part in plain or part[:1].isupper()


_PATH_PREFIX = re.compile(r"^((?:bodies|elements|sensors|inputs|simulation|parameters)\.[^\s:]+): (.*)$",
                          re.S)


_UNKNOWN_REF = re.compile(r"unknown (body|element|input) '([^']*)'")


def _clean(msg: str) -> str:
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            return msg[len(prefix):]
    return msg


def _resolve_prefix(doc: Any, text: str) -> Loc:
    """A dotted path written by a validator (names may contain dots) -> the raw path."""
    from judder.model.overrides import resolve_path
    try:
        return resolve_path(doc, text, allow_missing=True)
    except ModelError:
        return tuple(text.split("."))


def from_validation_error(exc: ValidationError, doc: Any, smap: SourceMap, file: str | None) -> ModelError:
    """The first error of a pydantic ValidationError as a ModelError (the rest are counted)."""
    errs = exc.errors(include_url=False)
    e = errs[0]
    path = real_path(doc, tuple(e.get("loc", ())))
    msg = _clean(str(e.get("msg", "invalid value")))
    kind = e.get("type", "")
    if kind == "extra_forbidden":
        from judder.model.overrides import fields_at
        fields = fields_at(doc, path[:-1])
        msg = f"unknown field {path[-1]!r}" + (did_you_mean(str(path[-1]), fields) if fields else "")
    elif kind == "missing":
        msg = f"missing required field {path[-1]!r}" if path else "missing required field"
    m = _PATH_PREFIX.match(msg)
    if m and (not path or len(path) == 0):
        path = _resolve_prefix(doc, m.group(1))
        msg = m.group(2)
    ref = _UNKNOWN_REF.search(msg)
    if ref and "did you mean" not in msg and isinstance(doc, dict):
        section = {"body": "bodies", "element": "elements", "input": "inputs"}[ref.group(1)]
        names = set(doc.get(section) or {}) | ({"ground"} if section == "bodies" else set())
        msg += did_you_mean(ref.group(2), names)
    src_file, line = smap.locate(path)
    if any(path[:k] in smap.overridden for k in range(len(path) + 1)):
        msg += " (value set by an override)"
    if src_file is not None and file is not None and src_file != file:
        msg += f" (from a template used by {file})"
    if len(errs) > 1:
        msg += f" (and {len(errs) - 1} more error{'s' if len(errs) > 2 else ''})"
    return ModelError(msg, file=src_file or file, line=line, field=dotted(path) or None)


def at(smap: SourceMap, path: Loc, reason: str, file: str | None) -> ModelError:
    """A ModelError for ``path`` with the file and line the SourceMap knows."""
    src, line = smap.locate(path)
    return ModelError(reason, file=src or file, line=line, field=dotted(path) or None)
