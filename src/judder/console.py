"""What every command prints through: JSON for ``--json``, text for people. Kept apart from the root
``judder.cli`` so that the command groups (``judder.*.cli``) import it without importing the root,
which imports them (no cycle)."""

from __future__ import annotations

import json


def emit(obj, as_json: bool, text: str | None = None) -> None:
    """Print ``obj`` as JSON (``--json``) or ``text`` for people."""
    import typer
    if as_json:
        typer.echo(json.dumps(obj, indent=2, default=float))
    else:
        typer.echo(text if text is not None else json.dumps(obj, indent=2, default=float))
