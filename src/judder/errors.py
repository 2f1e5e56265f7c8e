"""The error hierarchy. Every error a user can cause is one of these, with enough context to fix it."""

from __future__ import annotations


class JudderError(Exception):
    """Base of every error judder raises on purpose."""


class ModelError(JudderError):
    """Bad input: a model, property or study file, or a parameter override.

    ``file`` is the file (or ``None`` for a description built in Python), ``line`` the 1-based line
    where YAML gives it, ``field`` the dotted path of the offending field, ``reason`` what is wrong.
    """

    def __init__(self, reason: str, *, file: str | None = None, line: int | None = None,
                 field: str | None = None):
        self.reason = reason
        self.file = None if file is None else str(file)
        self.line = line
        self.field = field
        super().__init__(self.one_line())

    def __str__(self) -> str:   # from the fields: a caller may add the file after construction
        return self.one_line()

    def one_line(self) -> str:
        # "file:line: field: reason"; a description built in Python or a command option has no file
        parts = [f"{self.file}:{self.line}" if self.file and self.line is not None else self.file, self.field]
        return ": ".join([p for p in parts if p] + [self.reason])

    def to_dict(self) -> dict:
        return {"error": "ModelError", "file": self.file, "line": self.line, "field": self.field,
                "reason": self.reason}


class SimulationError(JudderError):
    """A simulation that cannot go on: the time it stopped, the element responsible, why."""

    def __init__(self, reason: str, *, time: float | None = None, element: str | None = None):
        self.reason = reason
        self.time = time
        self.element = element
        parts = []
        if time is not None:
            parts.append(f"t = {time:.6g} s")
        if element:
            parts.append(f"element {element}")
        prefix = ", ".join(parts)
        super().__init__(f"{prefix}: {reason}" if prefix else reason)

    def to_dict(self) -> dict:
        return {"error": "SimulationError", "time": self.time, "element": self.element,
                "reason": self.reason}


class StudyError(JudderError):
    """A design-of-experiments study that cannot be set up or continued."""

    def to_dict(self) -> dict:
        return {"error": "StudyError", "reason": str(self)}


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) or SIGTERM, with where the job stopped ("t = 1.25 s of 3 s", "12 of 25 runs
    stored"). A KeyboardInterrupt, so ``except Exception`` (a study's per-run error capture) lets it
    through; the CLI prints it and exits with status 130."""

    def __init__(self, where: str = "", code: int = 130):
        self.where = where
        self.code = code  # exit status: 128 + the signal (130 Ctrl-C, 143 SIGTERM)
        super().__init__(where)
