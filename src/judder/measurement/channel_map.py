"""Channel maps: which measured channel stands for which judder channel, in a small YAML file.

::

    description: test car, run 12             # free text
    rate: 1000 Hz                             # optional: resample every channel to this rate
    method: poly                              # anti-alias + resample: poly (resample_poly) or decimate
    time: t                                   # optional: the time channel of a CSV or .mat file
    speed: body.vel_x                         # judder names used to align and bin (defaults shown)
    wheel_angle: front_left.brake.theta
    align: {method: speed}                    # speed | trigger | xcorr | none (and their settings)
    channels:                                 # measured name -> judder channel
      VehSpd: {judder: body.vel_x, unit: km/h}
      TieRodY: {judder: front_left.tie_rod_outer.acc_lat, unit: g, sign: -1}
    triaxial:                                 # a triaxial sensor: three measured channels
      rim:
        channels: [SwX, SwY, SwZ]             # along the sensor's x, y, z axes
        unit: g
        angles: {z: 4 deg}                    # or matrix: [[...], [...], [...]]
        judder: [null, steering.steering_wheel_rim.acc_lat, null]

Orientation: ``judder_vector = R @ sensor_vector``; ``matrix`` gives R (rows: the judder directions
of the sensor's ``judder`` list in sensor axes), ``angles`` a rotation of the sensor's axes relative
to the judder directions (intrinsic z, then y, then x, scipy's ``"ZYX"``): a sensor mounted turned
by 4 deg about z has ``angles: {z: 4 deg}``. Units are the measured channel's (they override the
file's own); every value is converted to SI (``judder.units``).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field, PrivateAttr, ValidationError, field_validator, model_validator

from judder.errors import ModelError
from judder.model.quantity import Q
from judder.model.schema import Strict


class MappedChannel(Strict):
    judder: str = Field(min_length=1)
    sign: Literal[1, -1] = 1
    unit: str | None = None


class Triaxial(Strict):
    channels: tuple[str, str, str]
    judder: tuple[str | None, str | None, str | None]
    unit: str | None = None
    matrix: list[list[float]] | None = None
    angles: dict[Literal["x", "y", "z"], Q("angle")] | None = None

    @model_validator(mode="after")
    def _rotation(self):
        if self.matrix is not None and self.angles is not None:
            raise ValueError("give the orientation either as matrix or as angles, not both")
        if self.matrix is not None:
            m = np.asarray(self.matrix, dtype=float)
            if m.shape != (3, 3):
                raise ValueError(f"matrix must be 3x3, got shape {m.shape}")
            err = float(np.max(np.abs(m @ m.T - np.eye(3))))
            if err > 1e-3:
                raise ValueError(f"matrix is not a rotation (|R R^T - I| = {err:.3g})")
        if all(j is None for j in self.judder):
            raise ValueError("judder names no channel (all three are null)")
        return self

    def rotation(self) -> np.ndarray:
        """R with ``judder = R @ sensor``."""
        if self.matrix is not None:
            return np.asarray(self.matrix, dtype=float)
        if self.angles:
            from scipy.spatial.transform import Rotation
            a = self.angles
            # the sensor's axes turned by these angles in judder axes: sensor -> judder is that rotation
            return Rotation.from_euler("ZYX", [a.get("z", 0.0), a.get("y", 0.0), a.get("x", 0.0)]).as_matrix()
        return np.eye(3)


class Trigger(Strict):
    channel: str                          # judder name in the measured run
    threshold: float
    edge: Literal["rising", "falling"] = "rising"
    sim_channel: str | None = None        # the same event in the simulation (default: its start)


class AlignSettings(Strict):
    method: Literal["speed", "trigger", "xcorr", "none"] = "none"
    channel: str | None = None            # xcorr: the judder channel to correlate
    max_shift: Q("time") | None = Field(None, gt=0)
    trigger: Trigger | None = None


class ChannelMap(Strict):
    description: str = ""
    rate: Q("frequency") | None = Field(None, gt=0)
    method: Literal["poly", "decimate"] = "poly"
    time: str | None = None
    speed: str = "body.vel_x"
    wheel_angle: str = "front_left.brake.theta"
    align: AlignSettings = Field(default_factory=AlignSettings)
    channels: dict[str, MappedChannel] = Field(default_factory=dict)
    triaxial: dict[str, Triaxial] = Field(default_factory=dict)

    # where it came from (not part of the file)
    _file: str | None = PrivateAttr(None)
    _sha256: str | None = PrivateAttr(None)
    _smap: object = PrivateAttr(None)

    @property
    def file(self) -> str | None:
        return self._file

    @property
    def sha256(self) -> str | None:
        return self._sha256

    @field_validator("channels", mode="before")
    @classmethod
    def _short(cls, v):
        # `Name: judder.channel` as a shorthand for `{judder: judder.channel}`
        if isinstance(v, dict):
            return {k: ({"judder": x} if isinstance(x, str) else x) for k, x in v.items()}
        return v

    @model_validator(mode="after")
    def _unique(self):
        seen: dict[str, str] = {}
        for name, c in self.channels.items():
            if c.judder in seen:
                raise ValueError(f"channels.{name}: judder channel {c.judder!r} is already mapped from "
                                 f"{seen[c.judder]!r}")
            seen[c.judder] = name
        for sname, tri in self.triaxial.items():
            for meas, j in zip(tri.channels, tri.judder, strict=True):
                if meas in self.channels:
                    raise ValueError(f"triaxial.{sname}: channel {meas!r} is also in channels")
                if j is not None:
                    if j in seen:
                        raise ValueError(f"triaxial.{sname}: judder channel {j!r} is already mapped from {seen[j]!r}")
                    seen[j] = f"{sname} (triaxial)"
        return self

    def judder_names(self) -> list[str]:
        out = [c.judder for c in self.channels.values()]
        for tri in self.triaxial.values():
            out += [j for j in tri.judder if j is not None]
        return out

    def measured_name(self, judder: str) -> str | None:
        for name, c in self.channels.items():
            if c.judder == judder:
                return name
        return None

    def line_of(self, *path) -> int | None:
        return self._smap.locate(tuple(path))[1] if self._smap is not None else None

    def error(self, reason: str, *path) -> ModelError:
        """A ModelError at ``path`` in the map file (its line when the file gave one)."""
        from judder.model.yamlio import dotted
        return ModelError(reason, file=self.file, line=self.line_of(*path), field=dotted(path) or None)

    def describe(self) -> dict:
        return {"file": self.file, "sha256": self.sha256, **self.model_dump(mode="json")}


def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_channel_map(path: str | Path) -> ChannelMap:
    """Read and validate a channel map; errors name the file, line and field."""
    from judder.model.errors import from_validation_error
    from judder.model.yamlio import load_yaml
    p = Path(path)
    doc, smap = load_yaml(p)
    if doc is None:
        doc = {}
    if not isinstance(doc, dict):
        raise ModelError("a channel map must be a mapping (channels: ...)", file=str(p))
    try:
        cm = ChannelMap.model_validate(doc)
    except ValidationError as exc:
        err = from_validation_error(exc, doc, smap, str(p))
        raise _prefixed(err, smap, str(p)) from None
    cm._file, cm._sha256, cm._smap = str(p), _file_sha256(p), smap
    return cm


def _prefixed(err: ModelError, smap, file: str) -> ModelError:
    """A validator's ``section.name: reason`` message -> the error at that field."""
    import re
    m = re.match(r"^((?:channels|triaxial)\.[^\s:]+): (.*)$", err.reason, re.S)
    if not m or err.field:
        return err
    path = tuple(m.group(1).split("."))
    src, line = smap.locate(path)
    return ModelError(m.group(2), file=src or file, line=line, field=m.group(1))


def map_from_pairs(pairs: dict[str, str], base: ChannelMap | None = None) -> ChannelMap:
    """``base`` (or an empty map) with ``measured -> judder`` entries added (``--channel SIM=MEAS``)."""
    cm = base.model_copy() if base is not None else ChannelMap()   # keeps the file, hash, lines
    chans = dict(cm.channels)
    for meas, jud in pairs.items():
        chans[meas] = MappedChannel(judder=jud)
    cm.channels = chans
    return cm
