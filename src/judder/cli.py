"""The ``judder`` command line (typer). Every command has a Python function behind it and ``--json``.

Sub-command groups live next to the code they drive (``judder.tire.cli``, ``judder.doe.cli``, ...) and
are registered here with one line each. Errors a user causes are printed in one or two lines and
exit with status 2; no traceback.
"""

from __future__ import annotations

import json
import sys

import typer

from judder import __version__
from judder.errors import JudderError, ModelError, SimulationError, StudyError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="judder: brake-judder and steering-vibration simulation.")


def _version_callback(value: bool) -> None:
    if value:
        typer.echo(f"judder {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """judder: brake-judder and steering-vibration simulation."""


def emit(obj, as_json: bool, text: str | None = None) -> None:
    """Print ``obj`` as JSON (``--json``) or ``text`` for people."""
    if as_json:
        typer.echo(json.dumps(obj, indent=2, default=float))
    else:
        typer.echo(text if text is not None else json.dumps(obj, indent=2, default=float))


# --- sub-command registration: one line per group -------------------------------------------------
# (each module defines `register(app)` adding its commands)
_GROUPS = [
    "judder.model.cli",
    "judder.doe.cli",
    "judder.tire.cli",
    "judder.solve.cli",
    "judder.bench",
    "judder.demo",
    "judder.vehicle.cli",
    "judder.maneuvers.cli",
    "judder.measurement.cli",
]


def _register_groups() -> None:
    import importlib
    for mod in _GROUPS:
        try:
            importlib.import_module(mod).register(app)
        except ModuleNotFoundError as exc:  # a group still being written must not break the others
            if exc.name != mod:
                raise


def main() -> None:
    """Entry point of the console script: run the app, turn judder errors into short messages."""
    from judder.blas import limit_blas_threads
    limit_blas_threads()      # one BLAS thread unless JUDDER_BLAS_THREADS says otherwise (judder.blas)
    _register_groups()
    as_json = "--json" in sys.argv
    try:
        app(standalone_mode=False)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except (ModelError, SimulationError, StudyError, JudderError) as exc:
        if as_json:
            d = exc.to_dict() if hasattr(exc, "to_dict") else {"error": type(exc).__name__, "reason": str(exc)}
            typer.echo(json.dumps(d), err=False)
        else:
            typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)
    except Exception as exc:  # click usage errors and the like
        import click
        if isinstance(exc, click.exceptions.ClickException):
            exc.show()
            sys.exit(exc.exit_code)
        if isinstance(exc, click.exceptions.Abort):
            sys.exit(1)
        raise


if __name__ == "__main__":
    main()
