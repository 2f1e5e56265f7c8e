"""Rigid-ring tyre parameters from a ``.tir`` file (MF-Swift's ``[INERTIA]`` and ``[STRUCTURAL]`` entries).

The belt (paper S's "steel radial ply as a rigid body") is a body of mass ``m = BELT_MASS`` with
diametral inertia ``Ixx = BELT_IXX`` (about x and z) and polar inertia ``Iyy = BELT_IYY``, on the rim
through the sidewall: springs and dampers in the wheel-carrier frame (x forward, y the spin axis,
z up), each set from the undamped frequency of the belt on a fixed rim::

    in plane   k_x = k_z = (2 pi FREQ_LONG)^2 m       k_ry (windup) = (2 pi FREQ_WINDUP)^2 Iyy
    out of     k_y = (2 pi FREQ_LAT)^2 m               k_rx = k_rz (camber, yaw) = (2 pi FREQ_YAW)^2 Ixx
    plane
    damping    c = 2 zeta sqrt(k m)  (or sqrt(k I)), zeta = DAMP_LONG, DAMP_LAT, DAMP_WINDUP, DAMP_YAW

The contact between belt and road keeps the file's static stiffnesses (rim fixed, at rest, at
FNOMIN) with a residual spring in series, ``1/C_static = 1/k_ring + 1/k_residual``, where
``1/k_ring`` is the ring's compliance seen at the contact point: the belt's translation and, for the
tangential directions, its rotation under the force's moment about the belt centre::

    vertical      1/k_ring,z = 1/k_z                              C_static = VERTICAL_STIFFNESS
    longitudinal  1/k_ring,x = 1/k_x + Rl Re / k_ry   (windup)     C_static = LONGITUDINAL_STIFFNESS
    lateral       1/k_ring,y = 1/k_y + Rl^2 / (k_rx - FNOMIN Rl)   (camber)   C_static = LATERAL_STIFFNESS

with ``Re`` the file's effective rolling radius at FNOMIN (the contact's slip ``vsx = vx - omega Re``
moves the patch by ``Re`` per radian of belt rotation) and ``Rl = R0 Q_RE0 - FNOMIN / k_residual,z``
the belt centre's height over the road there (the moment arm of Fx and Fy). The contact point lies
below the belt centre in the belt's plane, so a cambered belt has the load a lever ``Rl gamma``
aside: it lowers the camber stiffness seen at the contact by ``FNOMIN Rl`` (3.5 % for the book
file). A ring softer than the file's total is refused (no positive residual).
See docs/tyres.md, "The rigid-ring tyre".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from judder.errors import ModelError

_NEEDED = ("BELT_MASS", "BELT_IXX", "BELT_IYY", "FREQ_LONG", "FREQ_LAT", "FREQ_YAW", "FREQ_WINDUP",
           "LONGITUDINAL_STIFFNESS", "LATERAL_STIFFNESS")


@dataclass(frozen=True)
class RingParameters:
    """SI values. ``stiffness``/``damping``: x, y, z (N/m, N s/m) in the wheel-carrier frame;
    ``rot_stiffness``/``rot_damping``: about x (camber), y (windup), z (yaw) (N m/rad, N m s/rad)."""
    mass: float
    inertia: tuple[float, float, float]          # Ixx, Iyy, Izz = BELT_IXX, BELT_IYY, BELT_IXX
    stiffness: tuple[float, float, float]
    rot_stiffness: tuple[float, float, float]
    damping: tuple[float, float, float]
    rot_damping: tuple[float, float, float]
    static: tuple[float, float, float]           # the file's C_x, C_y, C_z
    ring_at_contact: tuple[float, float, float]  # k_ring x, y, z seen at the contact (see above)
    residual: tuple[float, float, float]         # k_residual x, y, z (series with the ring)
    radii: tuple[float, float]                   # Rl, Re at FNOMIN used for the tangential terms
    fnomin: float

    def frequencies_hz(self) -> dict[str, float]:
        """Undamped frequencies of the belt on a fixed rim (road free): the file's FREQ_* back."""
        m, (ix, iy, iz) = self.mass, self.inertia
        f = lambda k, mm: math.sqrt(k / mm) / (2 * math.pi)   # noqa: E731
        return {"x": f(self.stiffness[0], m), "y": f(self.stiffness[1], m), "z": f(self.stiffness[2], m),
                "rx": f(self.rot_stiffness[0], ix), "ry": f(self.rot_stiffness[1], iy),
                "rz": f(self.rot_stiffness[2], iz)}


def ring_parameters(P) -> RingParameters:
    """The ring of ``P`` (``TireParameters``); ModelError naming the file and entry when one is
    missing, not positive, or leaves no positive residual stiffness."""
    v = P.values
    src = P.source
    for name in _NEEDED:
        if name in P.defaults_used or not v.get(name, 0.0) > 0:
            raise ModelError(f"a ring tyre needs a positive {name} (not in the file or not positive)",
                             file=src, field=name)
    m, ixx, iyy = v["BELT_MASS"], v["BELT_IXX"], v["BELT_IYY"]
    w = {k: 2.0 * math.pi * v[f"FREQ_{k}"] for k in ("LONG", "LAT", "YAW", "WINDUP")}
    z = {k: v.get(f"DAMP_{k}", 0.0) for k in ("LONG", "LAT", "YAW", "WINDUP")}
    for k, zeta in z.items():
        if zeta < 0:
            raise ModelError(f"DAMP_{k} must not be negative, got {zeta}", file=src, field=f"DAMP_{k}")
    kx = w["LONG"] ** 2 * m
    ky = w["LAT"] ** 2 * m
    krx = w["YAW"] ** 2 * ixx
    kry = w["WINDUP"] ** 2 * iyy
    c = lambda k, mm, zeta: 2.0 * zeta * math.sqrt(k * mm)    # noqa: E731
    static = (v["LONGITUDINAL_STIFFNESS"], v["LATERAL_STIFFNESS"], v["VERTICAL_STIFFNESS"])

    def residual(name, cs, kr):
        if not kr > cs:
            raise ModelError(f"the ring ({kr:.6g} N/m at the contact, from the FREQ_* entries and BELT_*) is "
                             f"not stiffer than {name} = {cs:.6g} N/m: no positive residual stiffness in series",
                             file=src, field=name)
        return 1.0 / (1.0 / cs - 1.0 / kr)
    kres_z = residual("VERTICAL_STIFFNESS", static[2], kx)
    fz0, r0 = v["FNOMIN"], v["UNLOADED_RADIUS"]
    rw = r0 * v.get("Q_RE0", 1.0)
    re = rw - (fz0 / static[2]) * (v.get("DREFF", 0.0) * math.atan(v.get("BREFF", 0.0)) + v.get("FREFF", 0.0))
    rl = rw - fz0 / kres_z
    ring_c = (1.0 / (1.0 / kx + rl * re / kry), 1.0 / (1.0 / ky + rl * rl / (krx - fz0 * rl)), kx)
    res = (residual("LONGITUDINAL_STIFFNESS", static[0], ring_c[0]),
           residual("LATERAL_STIFFNESS", static[1], ring_c[1]), kres_z)
    return RingParameters(
        mass=m, inertia=(ixx, iyy, ixx), stiffness=(kx, ky, kx), rot_stiffness=(krx, kry, krx),
        damping=(c(kx, m, z["LONG"]), c(ky, m, z["LAT"]), c(kx, m, z["LONG"])),
        rot_damping=(c(krx, ixx, z["YAW"]), c(kry, iyy, z["WINDUP"]), c(krx, ixx, z["YAW"])),
        static=static, ring_at_contact=ring_c, residual=res, radii=(rl, re), fnomin=fz0)


def ring_from_spec(tir, parameters: dict | None = None) -> RingParameters:
    """``ring_parameters`` of a ``.tir`` path (or ``{file: path}``) with overrides (SI); a
    ``type: brush_ring`` file gives its ring block (``ring_from_brush``)."""
    from judder.tire.params import load_tir
    path = tir.get("file") if isinstance(tir, dict) else tir
    from judder.tire.brush_file import is_brush_file
    if is_brush_file(path):
        if parameters:
            raise ModelError("parameters (overrides of .tir values) do not apply to a brush_ring file",
                             field="parameters")
        from judder.tire.brush_file import load_brush
        return ring_from_brush(load_brush(path))
    P = load_tir(path)
    if parameters:
        P = P.replace(**parameters)
    return ring_parameters(P)


def ring_from_brush(tire) -> RingParameters:
    """The ring block of a brush-ring file (``judder.tire.brush_file``) as ``RingParameters``: the
    sidewall's stiffness and damping as written (or derived there from a ``.tir``). The series
    residual of the MF contact does not apply (the brush contact keeps its own tread and vertical
    laws), so ``static``, ``ring_at_contact`` and ``residual`` hold the ring's own values."""
    r = tire.ring
    if r is None:
        raise ModelError("the brush file has ring: rigid: a ring tyre needs its ring block", file=tire.file,
                         field="ring")
    k, d = r["stiffness"], r["damping"]
    kk = (k["longitudinal"], k["lateral"], k["vertical"])
    return RingParameters(
        mass=r["mass"], inertia=tuple(r["inertia"]), stiffness=kk,
        rot_stiffness=(k["camber"], k["windup"], k["yaw"]),
        damping=(d["longitudinal"], d["lateral"], d["vertical"]),
        rot_damping=(d["camber"], d["windup"], d["yaw"]), static=kk, ring_at_contact=kk, residual=kk,
        radii=(tire.spec.unloaded_radius, tire.spec.unloaded_radius), fnomin=tire.spec.nominal_load)


# --- the belt's mass is the tyre's: taken off the rim before validation ----------------------------
def take_belts_from_rims(doc: dict, smap=None, file: str | None = None) -> None:
    """For every ``tire_ring`` element with ``belt_inertia: from_tir`` (the default), give its belt
    body (``j``) the file's mass and inertia and take them off its rim body (``i``), which declares
    the whole wheel: a corner's total mass stays what its file says. In place, on the raw dict after
    templates and overrides (``judder.model.load``), so the validated model holds plain numbers."""
    from judder.model.errors import at
    from judder.units import to_si
    elements = doc.get("elements")
    bodies = doc.get("bodies")
    if not isinstance(elements, dict) or not isinstance(bodies, dict):
        return
    for name, e in elements.items():
        if not isinstance(e, dict) or e.get("type") != "tire_ring" or e.get("belt_inertia", "from_tir") != "from_tir":
            continue
        field = ("elements", name)
        rim, belt = e.get("i"), e.get("j")
        for key, b in (("i", rim), ("j", belt)):
            if not isinstance(b, str) or not isinstance(bodies.get(b), dict):
                raise at(smap, field + (key,), f"unknown body {b!r}", file) if smap is not None else \
                    ModelError(f"unknown body {b!r}", file=file, field=f"elements.{name}.{key}")
        bb, rb = bodies[belt], bodies[rim]
        for k in ("mass", "inertia"):
            if k in bb:
                msg = (f"the belt's {k} comes from the .tir (BELT_MASS, BELT_IXX/IYY) with belt_inertia: "
                       f"from_tir; remove it or set elements.{name}.belt_inertia: as_declared")
                raise at(smap, ("bodies", belt, k), msg, file) if smap is not None else \
                    ModelError(msg, file=file, field=f"bodies.{belt}.{k}")
        if "tir" not in e:
            raise ModelError("missing tir (the tyre's .tir file)", file=file, field=f"elements.{name}.tir")
        tir = e["tir"].get("file") if isinstance(e["tir"], dict) else e["tir"]
        if not isinstance(tir, str):
            raise ModelError("tir must be a file name", file=file, field=f"elements.{name}.tir")
        from pathlib import Path

        from judder.model.properties import outside_reason
        why = outside_reason(Path(tir).resolve(), "file")     # as step 8 of the loader, before reading
        if why:
            raise ModelError(why, file=file, field=f"elements.{name}.tir")
        params = e.get("parameters") or {}
        r = ring_from_spec(tir, params if isinstance(params, dict) else None)
        where = f"bodies.{rim}"
        m_rim = to_si(rb.get("mass"), "mass", field=where + ".mass", file=file)
        I = rb.get("inertia")
        if not isinstance(I, (list, tuple)) or len(I) != 3:
            raise ModelError("a ring tyre's rim needs its inertia as three principal moments [Ixx, Iyy, Izz] "
                             "(the belt's are taken off them)", file=file, field=where + ".inertia")
        I_rim = [to_si(x, "inertia", field=f"{where}.inertia", file=file) for x in I]
        new_m = m_rim - r.mass
        new_I = [a - b for a, b in zip(I_rim, r.inertia)]
        if not new_m > 0 or min(new_I) <= 0:
            raise ModelError(f"the wheel ({m_rim} kg, inertia {I_rim}) is lighter than the belt taken off it "
                             f"({r.mass} kg, {list(r.inertia)} kg m^2, elements.{name}'s .tir)",
                             file=file, field=where)
        rb["mass"] = new_m
        rb["inertia"] = new_I
        bb["mass"] = r.mass
        bb["inertia"] = list(r.inertia)
