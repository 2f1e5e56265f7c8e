"""YAML loading that remembers where every value came from.

PyYAML composes a node tree whose nodes carry start marks; we build plain Python data from it
ourselves and record, for every field path (a tuple of keys and list indices), the file and 1-based
line of the value. Pydantic error locations are then mapped back to lines (``SourceMap.locate``).
Duplicate keys in a mapping are an error (PyYAML would silently keep the last one).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from judder.errors import ModelError

Loc = tuple[str | int, ...]


def dotted(path: Loc) -> str:
    """``("bodies", "chassis", "com", 2)`` -> ``"bodies.chassis.com.2"``."""
    return ".".join(str(p) for p in path)


class SourceMap:
    """Field path -> (file, line). Lookups fall back to the nearest recorded parent path, so an error
    on a missing field points at the mapping that lacks it."""

    def __init__(self) -> None:
        self._lines: dict[Loc, tuple[str | None, int]] = {}
        self.overridden: set[Loc] = set()  # paths whose value an override set

    def set(self, path: Loc, file: str | None, line: int) -> None:
        self._lines[tuple(path)] = (file, line)

    def get(self, path: Loc) -> tuple[str | None, int] | None:
        return self._lines.get(tuple(path))

    def locate(self, path: Loc) -> tuple[str | None, int | None]:
        p = tuple(path)
        while True:
            hit = self._lines.get(p)
            if hit is not None:
                return hit
            if not p:
                return None, None
            p = p[:-1]

    def items(self):
        return self._lines.items()

    def under(self, prefix: Loc):
        """Entries at or below ``prefix``, with the prefix removed."""
        n = len(prefix)
        return [(p[n:], v) for p, v in self._lines.items() if p[:n] == tuple(prefix)]

    def graft(self, prefix: Loc, other: SourceMap, other_prefix: Loc = ()) -> None:
        """Copy ``other``'s entries under ``other_prefix`` to live under ``prefix`` here."""
        for p, v in other.under(other_prefix):
            self._lines[tuple(prefix) + p] = v

    def drop(self, prefix: Loc) -> None:
        n = len(prefix)
        for p in [p for p in self._lines if p[:n] == tuple(prefix)]:
            del self._lines[p]


# libyaml's parser when PyYAML has it (5-10x faster; same nodes and marks), else the Python one
class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    pass


# An alias makes the builder (and everything after it: validation, hashing) walk its anchor's tree
# again; nested aliases multiply ("billion laughs": a few hundred bytes -> minutes and gigabytes).
# Values reached again through aliases are counted and refused beyond this many.
MAX_ALIAS_VALUES = 100_000


class _Walk:
    """Per document: the nodes built once, and the values built again through aliases."""

    def __init__(self) -> None:
        self.seen: set[int] = set()
        self.repeated = 0


def _build(loader: _Loader, node: yaml.Node, path: Loc, smap: SourceMap, file: str | None,
           walk: _Walk | None = None) -> Any:
    walk = walk if walk is not None else _Walk()
    if id(node) in walk.seen:
        walk.repeated += 1
        if walk.repeated > MAX_ALIAS_VALUES:
            raise ModelError(f"YAML aliases expand to more than {MAX_ALIAS_VALUES} values (anchor on this "
                             "line); write the data out or use a property file", file=file,
                             line=node.start_mark.line + 1, field=dotted(path) or None)
    else:
        walk.seen.add(id(node))
    smap.set(path, file, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)  # resolves YAML merge keys (<<)
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            key = loader.construct_object(knode, deep=True)
            if not isinstance(key, (str, int, float, bool)) or isinstance(key, bool):
                raise ModelError(f"mapping keys must be names, got {key!r}", file=file,
                                 line=knode.start_mark.line + 1, field=dotted(path) or None)
            key = str(key) if not isinstance(key, str) else key
            if key in out:
                first = smap.get(path + (key,))
                where = f" (first given on line {first[1]})" if first else ""
                raise ModelError(f"duplicate key {key!r}{where}", file=file,
                                 line=knode.start_mark.line + 1, field=dotted(path + (key,)))
            out[key] = _build(loader, vnode, path + (key,), smap, file, walk)
            # the key's line is where people look for a field; the value may start later
            smap.set(path + (key,), file, knode.start_mark.line + 1)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_build(loader, v, path + (i,), smap, file, walk) for i, v in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def load_yaml_text(text: str, file: str | Path | None = None) -> tuple[Any, SourceMap]:
    """Parse YAML text into plain data and a SourceMap. Malformed YAML -> ModelError with its line."""
    fname = None if file is None else str(file)
    smap = SourceMap()
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None, smap
        data = _build(loader, node, (), smap, fname)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        reason = " ".join(str(s) for s in (exc.context, exc.problem) if s) or str(exc)
        cm = exc.context_mark
        if cm is not None and mark is not None and cm.line != mark.line:
            reason += f" (the construct began on line {cm.line + 1})"
        raise ModelError(f"malformed YAML: {reason}", file=fname, line=line) from None
    except yaml.YAMLError as exc:
        raise ModelError(f"malformed YAML: {exc}", file=fname) from None
    except RecursionError:
        raise ModelError("YAML nested too deeply", file=fname) from None
    finally:
        loader.dispose()
    return data, smap


def load_yaml(path: str | Path) -> tuple[Any, SourceMap]:
    """Read a YAML file (UTF-8) into plain data and a SourceMap."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ModelError("file not found", file=str(p)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"cannot read file: {exc}", file=str(p)) from None
    return load_yaml_text(text, p)
