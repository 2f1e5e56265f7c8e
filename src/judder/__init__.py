"""judder: brake-judder and steering-vibration simulation for chassis and NVH engineers."""

from judder.errors import JudderError, ModelError, SimulationError, StudyError

__all__ = ["__version__", "JudderError", "ModelError", "SimulationError", "StudyError"]


def __getattr__(name: str):
    # the version is looked up on first use: importlib.metadata costs a process about 0.05 s to import
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version
        try:
            v = version("judder")
        except PackageNotFoundError:  # running from a source tree without installation
            v = "0.0.0+unknown"
        globals()["__version__"] = v
        return v
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
