"""Pydantic field types that accept numbers or strings with units and hold SI floats.

``Length`` accepts ``0.35``, ``"350 mm"``; ``Vec3[...]`` accepts a list of three such values. A value of
the wrong dimension fails validation with a message naming both dimensions; the loader turns that
into a ModelError with the file, line and field path.
"""

from __future__ import annotations

from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, PlainSerializer

from judder.errors import ModelError
from judder.units import to_si


def _scalar(dimension: str):
    def conv(v: Any) -> float:
        try:
            return to_si(v, dimension)
        except ModelError as exc:
            raise ValueError(exc.reason) from None
    return conv


def _vector(dimension: str, n: int):
    def conv(v: Any) -> tuple:
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if not isinstance(v, (list, tuple)) or len(v) != n:
            raise ValueError(f"expected a list of {n} values ({dimension}), got {v!r}")
        try:
            return tuple(to_si(x, dimension) for x in v)
        except ModelError as exc:
            raise ValueError(exc.reason) from None
    return conv


def Q(dimension: str):
    """A scalar field of the given dimension (a key of ``judder.units.SI_UNITS``)."""
    return Annotated[float, BeforeValidator(_scalar(dimension))]


def V3(dimension: str):
    """A 3-vector field of the given dimension."""
    return Annotated[tuple[float, float, float], BeforeValidator(_vector(dimension, 3)),
                     PlainSerializer(_as_list)]


def _as_list(v):
    # in a union with a marker reference ("body.marker") the serializer also sees strings
    return list(v) if isinstance(v, (tuple, list)) else v


Length = Q("length")
Mass = Q("mass")
Time = Q("time")
Angle = Q("angle")
Force = Q("force")
Torque = Q("torque")
Stiffness = Q("stiffness")
RotStiffness = Q("rot_stiffness")
Damping = Q("damping")
RotDamping = Q("rot_damping")
Velocity = Q("velocity")
Frequency = Q("frequency")
Number = Q("dimensionless")

Point3 = V3("length")
Vel3 = V3("velocity")
AngVel3 = V3("angular_velocity")
Acc3 = V3("acceleration")
Force3 = V3("force")
Torque3 = V3("torque")
Stiff3 = V3("stiffness")
RotStiff3 = V3("rot_stiffness")
Damp3 = V3("damping")
RotDamp3 = V3("rot_damping")
Dir3 = V3("dimensionless")
Angle3 = V3("angle")
