"""The ``judder`` command line (typer). Every command has a Python function behind it and ``--json``.

Sub-command groups live next to the code they drive (``judder.tire.cli``, ``judder.doe.cli``, ...) and
are registered here with one line each. Errors a user causes are printed in one or two lines and
exit with status 2; no traceback.
"""

from __future__ import annotations

import json
import sys

import typer

from judder.errors import Interrupted, JudderError, ModelError, SimulationError, StudyError

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="judder: brake-judder and steering-vibration simulation.")


def _version_callback(value: bool) -> None:
    if value:
        from judder import __version__  # importlib.metadata: 0.02-0.05 s, for --version only
        typer.echo(f"judder {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version_callback, is_eager=True,
                                       help="Print the version and exit."),
          allow_outside: bool = typer.Option(False, "--allow-outside", help="Let models read property "
                                             "files and templates outside their folder tree (docs/limits.md).")
          ) -> None:
    """judder: brake-judder and steering-vibration simulation."""
    if allow_outside:   # every command and a study's workers load models through load_model
        import os

        from judder.model.properties import ALLOW_OUTSIDE_ENV
        os.environ[ALLOW_OUTSIDE_ENV] = "1"


from judder.console import emit  # noqa: E402,F401  (the groups import it from judder.console)

# --- sub-command registration: one line per group -------------------------------------------------
# (each module defines `register(app)` adding its commands; the names it adds are listed so that a
# command imports its own group only: importing all ten cost `judder validate` 0.02 s with .pyc
# files, 0.06 s compiling them; tests/test_cli_groups.py checks the lists against what registers)
_GROUPS = {
    "judder.model.cli": ("validate",),
    "judder.doe.cli": ("study", "rsm", "doe"),
    "judder.tire.cli": ("tire",),
    "judder.solve.cli": ("simulate", "statics", "modes", "frf", "paths"),
    "judder.bench": ("bench",),
    "judder.demo": ("demo",),
    "judder.vehicle.cli": ("car",),
    "judder.maneuvers.cli": ("run", "sweep", "btv-paths"),
    "judder.measurement.cli": ("compare", "calibrate"),
    "judder.rigs.steering_cli": ("steering",),
    "judder.mbs.warmup": ("compile",),
}
_registered: set[str] = set()


def _command_name(args: list[str]) -> str | None:
    """The command word of ``args``: the first that is not an option (the root's options are flags)."""
    return next((a for a in args if not a.startswith("-")), None)


def _register_groups(args: list[str] | None = None) -> None:
    """Register the group that defines the command in ``args``; every group for ``--help``, no
    command or a word no group lists (click's "no such command" then names the close ones). Each
    group once per process (``main`` may run many times in one)."""
    import importlib
    name = _command_name(args) if args is not None else None
    mods = [m for m, names in _GROUPS.items() if name in names] or list(_GROUPS)
    for mod in mods:
        if mod in _registered:
            continue
        _registered.add(mod)
        try:
            importlib.import_module(mod).register(app)
        except ModuleNotFoundError as exc:  # a group still being written must not break the others
            if exc.name != mod:
                raise


def _click_exceptions() -> dict[str, tuple[type, ...]]:
    """The exception classes the installed typer raises: since typer 0.2x its own copy of click
    (``typer._click``), before that click itself. Both are looked up, so an upgrade either way keeps
    usage errors short (the traceback and status 1 of issue 17 came from catching only click's)."""
    import importlib
    mods = []
    for name in ("typer._click.exceptions", "click.exceptions"):
        try:
            mods.append(importlib.import_module(name))
        except ImportError:
            pass

    def pick(attr: str, *extra: type) -> tuple[type, ...]:
        return tuple({*extra, *(getattr(m, attr) for m in mods if hasattr(m, attr))})
    return {"click": pick("ClickException"), "exit": pick("Exit", typer.Exit), "abort": pick("Abort", typer.Abort),
            "help": pick("NoArgsIsHelpError"), "usage": pick("UsageError")}


def _usage_error(exc) -> None:
    """Two lines: the command's usage and what was wrong (click's own message)."""
    ctx = getattr(exc, "ctx", None)
    if ctx is not None:
        typer.echo(ctx.get_usage(), err=True)
        hint = f" (see '{ctx.command_path} --help')"
    else:
        hint = ""
    typer.echo(f"error: {exc.format_message()}{hint}", err=True)


def _terminate_as_interrupt():
    """SIGTERM stops a job like Ctrl-C (pool workers ended, finished runs kept, status 143).
    Returns the handler it replaced (restored when ``main`` returns to a caller in Python)."""
    import signal

    def handler(signum, frame):
        raise Interrupted("terminated (SIGTERM)", code=128 + signum)
    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread (an embedding application): leave signals alone
        return None


def _run(args: list[str]) -> int:
    """Parse and invoke without typer's standalone handling (which turns Ctrl-C into an exit code
    the caller cannot tell from a command's return value); every outcome is handled in ``main``."""
    cmd = typer.main.get_command(app)
    with cmd.make_context("judder", args) as ctx:
        cmd.invoke(ctx)
    return 0


def main() -> None:
    """Entry point of the console script: run the app, turn judder errors into short messages.

    Exit status: 0 done, 2 bad input or usage (one or two lines, no traceback), 130 interrupted
    (where it stopped), 1 aborted."""
    from judder.blas import limit_blas_threads
    limit_blas_threads()      # one BLAS thread unless JUDDER_BLAS_THREADS says otherwise (judder.blas)
    _register_groups(sys.argv[1:])
    previous = _terminate_as_interrupt()
    as_json = "--json" in sys.argv
    ex = _click_exceptions()
    try:
        code = _run(sys.argv[1:])
    except ex["exit"] as exc:
        code = exc.exit_code
    except ex["help"] as exc:   # a group called without a command: its help
        exc.show()
        code = 2
    except ex["usage"] as exc:
        _usage_error(exc)
        code = 2
    except ex["click"] as exc:
        exc.show()
        code = exc.exit_code
    except (ModelError, SimulationError, StudyError, JudderError) as exc:
        if as_json:
            d = exc.to_dict() if hasattr(exc, "to_dict") else {"error": type(exc).__name__, "reason": str(exc)}
            typer.echo(json.dumps(d), err=False)
        else:
            typer.echo(f"error: {exc}", err=True)
        code = 2
    except KeyboardInterrupt as exc:   # judder.errors.Interrupted says where the job stopped
        where = getattr(exc, "where", "")
        if as_json:
            typer.echo(json.dumps({"error": "Interrupted", "reason": where or "interrupted"}))
        typer.echo(f"interrupted: {where}" if where else "interrupted", err=True)
        code = getattr(exc, "code", 130)
    except (ex["abort"] + (EOFError,)):
        typer.echo("aborted", err=True)
        code = 1
    finally:
        if previous is not None:
            import signal
            signal.signal(signal.SIGTERM, previous)
    sys.exit(code)


if __name__ == "__main__":
    main()
