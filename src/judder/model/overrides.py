"""Overrides: set values of a raw model by dotted path, ``{"elements.front_spring.stiffness": "26 N/mm"}``.

Paths address mapping keys and list indices (``bodies.chassis.com.2``). Names may contain dots
(subsystem members such as ``front_left.spring``): at each level the longest matching key wins.
Every step must exist, except the last one when it is a field the schema allows there but the file
left at its default (``elements.damper.free_length``). ``parameters.NAME`` and ``subsystems.*`` are
applied before templates are expanded and parameters substituted; all others after.
"""

from __future__ import annotations

import copy
import typing
from typing import Any

import yaml

from judder.errors import ModelError
from judder.model.suggest import did_you_mean
from judder.model.yamlio import Loc, SourceMap

PRE_SECTIONS = ("parameters", "subsystems")


def _key_options(node: Any) -> list[str]:
    if isinstance(node, dict):
        return [str(k) for k in node]
    if isinstance(node, list):
        return [str(i) for i in range(len(node))]
    return []


def resolve_path(doc: Any, path: str, *, allow_missing: bool = False, smap: SourceMap | None = None,
                 file: str | None = None) -> Loc:
    """The raw path (keys, indices) of a dotted path. With ``allow_missing`` the last key may be new
    if the schema has that field there."""
    parts = [p for p in str(path).split(".")]
    if not path or any(p == "" for p in parts):
        raise ModelError(f"bad override path {path!r}", file=file, field=str(path))
    out: list[str | int] = []
    node = doc
    i = 0
    while i < len(parts):
        if isinstance(node, dict):
            for j in range(len(parts), i, -1):  # longest key first: names may contain dots
                key = ".".join(parts[i:j])
                if key in node:
                    out.append(key)
                    node = node[key]
                    i = j
                    break
            else:
                rest = ".".join(parts[i:])
                fields = fields_at(doc, tuple(out))
                if allow_missing and i == len(parts) - 1 and fields and rest in fields:
                    out.append(rest)
                    return tuple(out)
                raise _missing(doc, tuple(out), parts[i], rest, path, smap, file, fields)
        elif isinstance(node, list):
            try:
                k = int(parts[i])
            except ValueError:
                k = -1
            if not 0 <= k < len(node):
                raise _missing(doc, tuple(out), parts[i], parts[i], path, smap, file, None)
            out.append(k)
            node = node[k]
            i += 1
        else:
            raise _missing(doc, tuple(out), parts[i], parts[i], path, smap, file, None)
    return tuple(out)


def _missing(doc, prefix: Loc, part, rest, path, smap, file, fields) -> ModelError:
    node = doc
    for p in prefix:
        node = node[p]
    options = set(_key_options(node)) | set(fields or ())
    near = ".".join(str(p) for p in prefix) or "<top level>"
    if isinstance(node, (dict, list)):
        reason = f"override path {path!r} does not exist: no {part!r} in {near}" + did_you_mean(part, options)
    else:
        reason = f"override path {path!r} does not exist: {near} is a value, not a mapping or list"
    src, line = (smap.locate(prefix) if smap is not None else (None, None))
    return ModelError(reason, file=src or file, line=line, field=str(path))


def fields_at(doc: Any, path: Loc) -> set[str] | None:
    """Field names the schema allows at ``path`` of a raw model, or None if unknown there."""
    cls = _schema_at(doc, path)
    return set(cls.model_fields) if cls is not None else None


def _by_tag(union: Any, tag: Any):
    for cls in typing.get_args(union) or (union,):
        cls = typing.get_args(cls)[0] if typing.get_origin(cls) is typing.Annotated else cls
        for sub in typing.get_args(cls) or (cls,):
            fields = getattr(sub, "model_fields", None)
            if fields and "type" in fields and tag in typing.get_args(fields["type"].annotation):
                return sub
    return None


def _schema_at(doc: Any, path: Loc):
    from judder.model import schema as S
    node = doc
    for p in path:
        if not isinstance(node, (dict, list)):
            return None
        try:
            node = node[p]
        except (KeyError, IndexError, TypeError):
            return None
    tag = node.get("type") if isinstance(node, dict) else None
    n = len(path)
    if n == 0:
        return S.Model
    head = path[0]
    if head == "simulation" and n == 1:
        return S.SimulationSettings
    if head == "bodies" and n == 2:
        return S.Body
    if head == "bodies" and n == 4 and path[2] == "markers":
        return S.Marker
    if path[-1] == "orientation":
        return S.Orientation
    if head == "inputs" and n == 2:
        return S.Input
    if head == "inputs" and n == 3 and path[2] == "signal":
        return _by_tag(S.Signal, tag or "constant")
    if head == "sensors" and n == 2:
        return _by_tag(S.Sensor, tag)
    if head == "elements" and n == 2:
        from judder.elements.registry import family_of
        try:
            return _by_tag(family_of(tag).schema, tag)
        except (KeyError, TypeError):
            return None
    return None


def split_overrides(overrides: dict[str, Any] | None) -> tuple[dict, dict]:
    """(applied before template expansion, applied after)."""
    pre, post = {}, {}
    for k, v in (overrides or {}).items():
        (pre if str(k).split(".", 1)[0] in PRE_SECTIONS else post)[str(k)] = v
    return pre, post


def apply_overrides(raw: dict, overrides: dict[str, Any] | None, *, smap: SourceMap | None = None,
                    file: str | None = None) -> dict:
    """A copy of ``raw`` with each ``path: value`` set. Unknown paths raise ModelError."""
    out = copy.deepcopy(raw)
    for path, value in (overrides or {}).items():
        loc = resolve_path(out, path, allow_missing=True, smap=smap, file=file)
        node = out
        for p in loc[:-1]:
            node = node[p]
        node[loc[-1]] = copy.deepcopy(value)
        if smap is not None:  # an error in an overridden value is the override's, not the file's
            smap.drop(loc)
            smap.overridden.add(tuple(loc))
    return out


def parse_set(items: list[str] | None) -> dict[str, Any]:
    """``["a.b=26 N/mm", "c=[1, 2, 3]"]`` -> ``{"a.b": "26 N/mm", "c": [1, 2, 3]}`` (values as YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        path, eq, text = item.partition("=")
        path = path.strip()
        if not eq or not path:
            raise ModelError(f"--set expects PATH=VALUE, got {item!r}", field=path or None)
        try:
            out[path] = yaml.safe_load(text) if text.strip() else ""
        except yaml.YAMLError as exc:
            first = str(exc).splitlines()[0]
            raise ModelError(f"cannot read the value {text!r}: {first}", field=path) from None
    return out

