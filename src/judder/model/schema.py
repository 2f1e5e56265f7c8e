"""The model description: pydantic v2 schema of a multibody vehicle model, all values in SI.

A model has bodies (with markers), named inputs with default signals, force elements (a union over
the element families registered in ``judder.elements.registry``, discriminated by ``type``) and
sensors. Points are given in ground coordinates at the design (initial) pose, as on a hardpoint
sheet; a point may also be written ``"body.marker"``. The same objects can be built from Python.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from judder.model.quantity import V3, AngVel3, Dir3, Mass, Point3, Q, Vel3

GROUND = "ground"


class Strict(BaseModel):
    """Base of every schema object: unknown keys are errors, values are re-validated on assignment."""
    model_config = ConfigDict(extra="forbid", validate_assignment=True, defer_build=True)


class Orientation(Strict):
    """A frame's axes in ground coordinates: roll-pitch-yaw angles (ISO 8855, R = Rz(yaw) Ry(pitch)
    Rx(roll)) or a z axis with an optional x axis (projected to be orthogonal)."""
    rpy: V3("angle") | None = None
    z_axis: Dir3 | None = None
    x_axis: Dir3 | None = None

    @model_validator(mode="after")
    def _one_way(self):
        if self.rpy is not None and (self.z_axis is not None or self.x_axis is not None):
            raise ValueError("give either rpy or z_axis/x_axis, not both")
        for name in ("z_axis", "x_axis"):
            v = getattr(self, name)
            if v is not None and np.linalg.norm(v) < 1e-12:
                raise ValueError(f"{name} must not be the zero vector")
        return self

    def matrix(self) -> np.ndarray:
        """Rotation matrix whose columns are the frame's axes in ground."""
        from judder.mbs.rotations import frame_from_axes, rpy_matrix
        if self.rpy is not None:
            return rpy_matrix(*self.rpy)
        if self.z_axis is not None or self.x_axis is not None:
            return frame_from_axes(self.z_axis, self.x_axis)
        return np.eye(3)


PointRef = Union[Point3, str]
"""A point: ``[x, y, z]`` in ground at the design pose, or ``"body.marker"``."""


class Marker(Strict):
    position: Point3
    orientation: Orientation | None = None


def _inertia_matrix(v: Any) -> np.ndarray:
    from judder.units import to_si
    a = np.asarray(v, dtype=object)
    if a.shape == (3,):
        m = np.diag([to_si(x, "inertia") for x in a])
    elif a.shape == (6,):  # Ixx, Iyy, Izz, Ixy, Ixz, Iyz (products as entries of the tensor)
        ixx, iyy, izz, ixy, ixz, iyz = (to_si(x, "inertia") for x in a)
        m = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    elif a.shape == (3, 3):
        m = np.array([[to_si(x, "inertia") for x in row] for row in a])
    else:
        raise ValueError("inertia must be [Ixx, Iyy, Izz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 matrix")
    return m


# Plausible bodies (docs/limits.md): outside these a model is a typing error (1e-300 kg ran to
# 1e293 m/s^2), not a vehicle; the integrator stops at the same position and speed bounds
MASS_RANGE = (1e-6, 1e7)           # kg, exclusive: a 1 mg part to a 10 000 t load
INERTIA_RANGE = (1e-12, 1e9)       # kg m^2, principal moments, exclusive
POSITION_BOUND = 1e6               # m from the origin
SPEED_BOUND = 1e4                  # m/s


class Body(Strict):
    """A rigid body. ``com`` is the centre of mass in ground at the design pose; ``inertia`` is about the
    centre of mass in the body axes (``orientation``, default aligned with ground). Mass, principal
    moments, position and speed must lie in the plausible ranges above.

    A zero-mass link (paper S): ``massless: true`` or ``mass: 0``; its inertia is then optional and
    ignored, and its pose follows from the balance of the forces of its elements
    (docs/architecture.md, "Zero-mass links")."""
    mass: Mass
    inertia: Any = None
    com: Point3
    orientation: Orientation | None = None
    velocity: Vel3 = (0.0, 0.0, 0.0)
    angular_velocity: AngVel3 = (0.0, 0.0, 0.0)
    markers: dict[str, Marker] = Field(default_factory=dict)
    # the canonical form (and so the model hash) says it by mass 0: existing models hash as before
    massless: bool = Field(False, exclude=True)

    @model_validator(mode="before")
    @classmethod
    def _massless_mass(cls, data):
        if isinstance(data, dict) and data.get("massless") is True and "mass" not in data:
            data = {**data, "mass": 0.0}
        return data

    @model_validator(mode="after")
    def _massless_consistent(self):
        if self.massless and self.mass != 0.0:
            raise ValueError(f"massless: true with mass {self.mass:g} kg: give one of them (a zero-mass "
                             "link has mass 0)")
        if self.mass > 0.0 and self.inertia is None:
            raise ValueError("inertia is required for a body with mass (it is optional only for a "
                             "massless link)")
        return self

    @property
    def is_massless(self) -> bool:
        return self.mass == 0.0

    @field_validator("markers")
    @classmethod
    def _marker_names(cls, m):
        bad = [k for k in m if "." in k or not k]
        if bad:
            raise ValueError(f"marker names must be non-empty and contain no '.': {bad}")
        return m

    @field_validator("mass")
    @classmethod
    def _positive_mass(cls, m):
        if m == 0.0:
            return 0.0                 # a zero-mass link
        if not m > 0:
            raise ValueError(f"mass must be positive, or 0 for a zero-mass link (massless: true), got {m} kg")
        lo, hi = MASS_RANGE
        if not lo < m < hi:
            raise ValueError(f"mass {m:g} kg is outside the plausible range {lo:g} kg < mass < {hi:g} kg "
                             "(a zero-mass link: mass 0 or massless: true)")
        return m

    @field_validator("com")
    @classmethod
    def _plausible_position(cls, c):
        if not float(np.linalg.norm(c)) <= POSITION_BOUND:
            raise ValueError(f"centre of mass {float(np.linalg.norm(c)):g} m from the origin; at most "
                             f"{POSITION_BOUND:g} m")
        return c

    @field_validator("velocity")
    @classmethod
    def _plausible_speed(cls, v):
        if not float(np.linalg.norm(v)) <= SPEED_BOUND:
            raise ValueError(f"speed {float(np.linalg.norm(v)):g} m/s; at most {SPEED_BOUND:g} m/s")
        return v

    @field_validator("inertia")
    @classmethod
    def _inertia(cls, v):
        from judder.errors import ModelError
        if v is None:
            return None
        try:
            m = _inertia_matrix(v)
        except ModelError as exc:
            raise ValueError(exc.reason) from None
        except (TypeError, ValueError) as exc:
            raise ValueError(str(exc)) from None
        if not np.allclose(m, m.T, rtol=1e-12, atol=1e-15):
            raise ValueError("inertia tensor must be symmetric")
        ev = np.linalg.eigvalsh(m)
        if ev.min() <= 0:
            raise ValueError(f"inertia tensor must be positive definite (eigenvalues {ev.tolist()})")
        s = np.sort(ev)
        if s[2] > s[0] + s[1] + 1e-9 * s[2]:
            raise ValueError(f"principal moments {s.tolist()} violate the triangle inequality")
        lo, hi = INERTIA_RANGE
        if not (lo < s[0] and s[2] < hi):
            raise ValueError(f"principal moments {s.tolist()} kg*m^2 outside the plausible range "
                             f"{lo:g} < I < {hi:g} kg*m^2")
        return m.tolist()

    def inertia_matrix(self) -> np.ndarray:
        """The inertia tensor (zero for a massless link, whatever its ``inertia`` says)."""
        if self.is_massless or self.inertia is None:
            return np.zeros((3, 3))
        return np.asarray(self.inertia, dtype=float)


# --- signals: time histories of inputs ------------------------------------------------------------
class ConstantSignal(Strict):
    type: Literal["constant"] = "constant"
    value: Any = 0.0


class SineSignal(Strict):
    type: Literal["sine"]
    amplitude: Any
    frequency: Q("frequency")
    phase: Q("angle") = 0.0
    offset: Any = 0.0
    start: Q("time") = 0.0


class StepSignal(Strict):
    type: Literal["step"]
    time: Q("time")
    before: Any = 0.0
    after: Any
    rise: Q("time") = 0.0


class TableSignal(Strict):
    """Piecewise linear in time, held constant outside the table."""
    type: Literal["table"]
    t: list[Q("time")]
    values: list[Any]

    @model_validator(mode="after")
    def _check(self):
        if len(self.t) != len(self.values) or len(self.t) < 2:
            raise ValueError("t and values must have the same length (at least 2)")
        if np.any(np.diff(self.t) <= 0):
            raise ValueError("t must be strictly increasing")
        return self


class ChirpSignal(Strict):
    """Linear sine sweep from f0 to f1 over [start, start + duration]."""
    type: Literal["chirp"]
    amplitude: Any
    f0: Q("frequency")
    f1: Q("frequency")
    duration: Q("time")
    start: Q("time") = 0.0


Signal = Annotated[Union[ConstantSignal, SineSignal, StepSignal, TableSignal, ChirpSignal],
                   Field(discriminator="type")]


class Input(Strict):
    """A named model input ``u``: road height at a wheel, a brake torque command, ... Its ``signal`` is
    the default time history; linearisation perturbs it."""
    dimension: str = "dimensionless"
    signal: Signal = Field(default_factory=ConstantSignal)

    @field_validator("dimension")
    @classmethod
    def _dim(cls, d):
        from judder.units import SI_UNITS
        if d not in SI_UNITS:
            raise ValueError(f"unknown dimension {d!r}; one of {sorted(SI_UNITS)}")
        return d


# --- sensors --------------------------------------------------------------------------------------
MarkerQuantity = Literal["pos", "vel", "acc", "angvel", "angacc"]


class MarkerSensor(Strict):
    """Kinematics of a point on a body. ``frame``: components in ground or in the body axes.
    ``directions`` adds named projections, e.g. ``{lat: [0, 1, 0]}`` gives ``acc_lat``."""
    type: Literal["marker"]
    body: str
    point: PointRef
    frame: Literal["ground", "body"] = "ground"
    quantities: list[MarkerQuantity] = Field(default_factory=lambda: ["pos", "vel", "acc"])
    directions: dict[str, Dir3] = Field(default_factory=dict)


class RelativeSensor(Strict):
    """Displacement and velocity of point ``point_j`` on ``j`` relative to ``point_i`` on ``i``, in the
    ground axes or in ``i``'s axes."""
    type: Literal["relative"]
    i: str
    j: str
    point_i: PointRef
    point_j: PointRef
    frame: Literal["ground", "i"] = "ground"


class ElementSensor(Strict):
    """The outputs of a force element (forces, deflections; see each family's ``outputs``)."""
    type: Literal["element"]
    element: str


class BodySensor(Strict):
    """Centre-of-mass position, velocity and acceleration (ground axes), roll/pitch/yaw angles
    (ISO 8855) and angular velocity (body axes)."""
    type: Literal["body"]
    body: str


Sensor = Annotated[Union[MarkerSensor, RelativeSensor, ElementSensor, BodySensor],
                   Field(discriminator="type")]


class SimulationSettings(Strict):
    t_end: Q("time") = 1.0
    step: Q("time") = 5e-4
    output_rate: Q("frequency") = 1000.0
    method: Literal["bdf2", "bdf1", "radau", "bdf"] = "bdf2"
    # the fixed-step loop's Newton predictor: 1 the line through the last two states, 2 or 3 the
    # polynomial through 3 or 4, the poses solved from the velocities (docs/architecture.md, Integrator)
    predictor: Literal[1, 2, 3] = 2
    # Newton may stop at the first iterate on the last step's contraction rate (ibid.)
    accept_first_iterate: bool = True
    # fast internal states solved by their elements over each step (families that can; ibid.)
    local_integration: bool = False
    # fixed steps of ``step``, or error-controlled steps from ``step`` up to step_max (0: 8 x step)
    # with the local error below error_scale Newton scales plus error_rtol relative (ibid.)
    step_control: Literal["fixed", "error"] = "fixed"
    error_scale: Annotated[float, Field(gt=0)] = 100.0
    error_rtol: Annotated[float, Field(ge=0)] = 1e-4
    step_max: Q("time") = 0.0
    # the Newton matrix follows switching laws' slopes (a tooth contact) by a low-rank update
    # between Jacobians (docs/architecture.md, "Switching laws in the Newton matrix")
    switch_tangents: bool = True
    # a full Jacobian when the Newton iterations a step drift this far above their mean after the
    # last one (0: never; ibid., "Renewal on drift")
    renew_on_drift: Annotated[float, Field(ge=0)] = 0.5


def _element_union():
    from judder.elements.registry import families
    schemas = tuple(f.schema for f in families().values())
    return Annotated[Union[schemas], Field(discriminator="type")]  # type: ignore[valid-type]


ElementSpec = _element_union()


# --- roles -----------------------------------------------------------------------------------------
ROLE_KINDS = ("chassis", "corner", "steering")


class Role(Strict):
    """What a group of bodies, elements, inputs and sensors is in a vehicle: its ``kind`` and named
    parts, so that maneuvers and analyses ask for "the front-left corner's wheel" or "the steering
    wheel rim sensor" instead of guessing from names. A template declares its role under ``role:``
    (with its own local names); instantiating it fills in the full names, and ``axle``/``side`` come
    from the subsystem entry (a mirrored left template becomes a right one). A model without
    templates writes its roles under ``roles:``. What each kind offers: ``judder.vehicle.view``."""
    kind: Literal["chassis", "corner", "steering"]
    axle: Literal["front", "rear"] | None = None
    side: Literal["left", "right"] | None = None
    bodies: dict[str, str] = Field(default_factory=dict)
    elements: dict[str, str] = Field(default_factory=dict)
    inputs: dict[str, str] = Field(default_factory=dict)
    sensors: dict[str, str] = Field(default_factory=dict)
    members: list[str] = Field(default_factory=list)     # every body of the role (a template's: all its bodies)
    description: str = ""

    @model_validator(mode="after")
    def _corner_place(self):
        if self.kind == "corner" and (self.axle is None or self.side is None):
            raise ValueError("a corner needs its axle (front or rear) and side (left or right); give them "
                             "in the subsystem entry (axle: front) or the template's role (side: left)")
        return self


class Model(Strict):
    """A complete model description (SI units throughout)."""
    name: str = "model"
    description: str = ""
    gravity: V3("acceleration") = (0.0, 0.0, -9.80665)
    bodies: dict[str, Body]
    inputs: dict[str, Input] = Field(default_factory=dict)
    elements: dict[str, ElementSpec] = Field(default_factory=dict)
    sensors: dict[str, Sensor] = Field(default_factory=dict)
    parameters: dict[str, Any] = Field(default_factory=dict)
    roles: dict[str, Role] = Field(default_factory=dict)
    simulation: SimulationSettings = Field(default_factory=SimulationSettings)

    @model_validator(mode="after")
    def _references(self):
        names = set(self.bodies)
        if GROUND in names:
            raise ValueError(f"'{GROUND}' is reserved for the fixed frame; rename that body")
        known = names | {GROUND}
        for ename, e in self.elements.items():
            for attr in ("i", "j", "body"):
                b = getattr(e, attr, None)
                if isinstance(b, str) and b not in known:
                    raise ValueError(f"elements.{ename}.{attr}: unknown body {b!r}")
            for inp in getattr(e, "input_refs", lambda: [])():
                if inp not in self.inputs:
                    raise ValueError(f"elements.{ename}: unknown input {inp!r}")
        for sname, s in self.sensors.items():
            for attr in ("body", "i", "j"):
                b = getattr(s, attr, None)
                if isinstance(b, str) and b not in known:
                    raise ValueError(f"sensors.{sname}.{attr}: unknown body {b!r}")
            if isinstance(s, ElementSensor) and s.element not in self.elements:
                raise ValueError(f"sensors.{sname}.element: unknown element {s.element!r}")
        sections = {"bodies": known, "elements": self.elements, "inputs": self.inputs, "sensors": self.sensors}
        places: dict[tuple, str] = {}
        for rname, r in self.roles.items():
            for sec, have in sections.items():
                for part, ref in getattr(r, sec).items():
                    if ref not in have:
                        what = {"bodies": "body"}.get(sec, sec[:-1])
                        raise ValueError(f"roles.{rname}.{sec}.{part}: unknown {what} {ref!r}")
            for b in r.members:
                if b not in names:
                    raise ValueError(f"roles.{rname}.members: unknown body {b!r}")
            if r.kind == "corner":
                other = places.setdefault((r.axle, r.side), rname)
                if other != rname:
                    raise ValueError(f"roles.{rname}: {r.axle}-{r.side} corner is also {other!r}")
        return self
