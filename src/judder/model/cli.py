"""``judder validate``: load a model file, report what it contains or the first error.

Valid means a run will not fail on the model's content: besides the schema, ``validate`` packs the
model as a run does (``compile_model``: every property file read by the element that uses it, curve
tables and ``.tir`` files checked, units of the input signals and of the CSV columns), without the
compiled code (no Numba compilation)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import typer


def validate(path: str | Path, overrides: dict[str, Any] | None = None, *,
             allow_outside: bool | None = None) -> dict:
    """Load, validate and pack ``path`` (with ``overrides``); the summary of the model as a dict.

    Raises ModelError on bad input."""
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model, model_hash
    m = load_model(path, overrides, allow_outside=allow_outside)
    compile_model(m, str(path))     # the packing stage of a run: reads and checks every property file
    types = Counter(e.type for e in m.elements.values())
    return {
        "file": str(path),
        "name": m.name,
        "bodies": len(m.bodies),
        "elements": len(m.elements),
        "elements_by_type": dict(sorted(types.items())),
        "inputs": len(m.inputs),
        "sensors": len(m.sensors),
        "dof": 6 * len(m.bodies),
        "parameters": len(m.parameters),
        "model_hash": model_hash(m),
    }


def _text(s: dict) -> str:
    by_type = ", ".join(f"{n} {t}" for t, n in s["elements_by_type"].items()) or "none"
    return (f"{s['file']}: model {s['name']!r} is valid\n"
            f"  bodies: {s['bodies']} ({s['dof']} degrees of freedom)\n"
            f"  elements: {s['elements']} ({by_type})\n"
            f"  inputs: {s['inputs']}, sensors: {s['sensors']}, parameters: {s['parameters']}\n"
            f"  model hash: {s['model_hash'][:16]}")


def register(app: typer.Typer) -> None:
    from judder.console import emit

    @app.command("validate")
    def validate_cmd(
        model: Path = typer.Argument(..., help="Model file (YAML)."),
        set_: list[str] = typer.Option(None, "--set", help="Override PATH=VALUE (repeatable), "
                                       "e.g. --set elements.spring.stiffness='26 N/mm'."),
        as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
        allow_outside: bool = typer.Option(False, "--allow-outside", help="Allow property files and "
                                           "templates outside the model's folder tree (docs/limits.md)."),
    ) -> None:
        """Check a model file and print a summary (bodies, elements by type, inputs, sensors, DOF)."""
        from judder.model.overrides import parse_set
        from judder.startup import gc_deferred
        with gc_deferred():      # one model read: a start-up's allocations, no garbage worth collecting
            summary = validate(model, parse_set(set_), allow_outside=allow_outside or None)
        emit(summary, as_json, _text(summary))
