"""Example models shipped with judder (``src/judder/data/models``)."""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent.parent / "data" / "models"


def list_examples() -> list[str]:
    """Names of the shipped example models."""
    return sorted(p.stem for p in MODELS_DIR.glob("*.yaml"))


def example_path(name: str) -> Path:
    """Path of a shipped example model, e.g. ``example_path("quarter_car")``."""
    p = MODELS_DIR / (name if name.endswith(".yaml") else f"{name}.yaml")
    if not p.is_file():
        from judder.errors import ModelError
        from judder.model.errors import did_you_mean
        raise ModelError(f"no example model {name!r}" + did_you_mean(name, list_examples()))
    return p
