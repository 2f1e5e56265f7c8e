"""judder: brake-judder and steering-vibration simulation for chassis and NVH engineers."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("judder")
except PackageNotFoundError:  # running from a source tree without installation
    __version__ = "0.0.0+unknown"

from judder.errors import JudderError, ModelError, SimulationError, StudyError  # noqa: E402

__all__ = ["__version__", "JudderError", "ModelError", "SimulationError", "StudyError"]
