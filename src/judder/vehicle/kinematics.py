"""Suspension kinematics rig for the default car: wheel travel and steering sweep, quasi-static.

The rig is the car itself with three changes made in Python (the model file is not touched): the body
is fixed to the ground (a stiff ``fixed`` joint), the front tyres become stiff vertical rods
(``road_spring`` of 1e8 N/m without lift-off) so the road-height input of a corner prescribes its wheel
centre height, and the hands hold the steering wheel at a prescribed angle (input ``rig_steer``). Each
rig position is a static equilibrium (``judder.vehicle.car.equilibrium``) with the inputs offset, so
the bushings' compliance under the spring, damper and weight forces is in the result, as on a
kinematics-and-compliance rig with the body clamped.

Measured on the front left corner (ISO 8855, left wheel):
- camber: wheel spin axis (outward) tilt, positive top outward; toe: positive toe-in;
- kingpin inclination and caster: the steering axis through the top mount centre (on the strut rod)
  and the lower ball joint (on the knuckle), KPI positive top inward, caster positive top rearward;
- scrub radius: wheel centre y minus the steering axis' ground intersection y (positive: the axis
  meets the ground inboard of the wheel centre plane); caster trail: intersection x minus wheel x;
- motion ratio: spring compression per wheel bump, d(-L_spring)/dz_wheel;
- steering ratio: steering-wheel angle over the mean road-wheel steer angle.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from judder.vehicle.car import default_car_path, equilibrium

TOP_MOUNT = "front_left.top_mount"
CORNER = "front_left"


def rig_model(overrides=None, path=None):
    """The car on the rig (module docstring), compiled."""
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model
    from judder.elements.joint import JointSpec
    from judder.model.schema import Input
    p = path or default_car_path()
    m = load_model(p, overrides)
    els = dict(m.elements)
    els["rig_clamp"] = JointSpec(type="joint", kind="fixed", i="ground", j="body",
                                 position=tuple(m.bodies["body"].com), stiffness=1e10, rot_stiffness=1e10,
                                 damping=1e4, rot_damping=1e4)
    for c in ("front_left", "front_right"):
        t = els[f"{c}.tyre"]
        if t.type != "road_spring":
            raise NotImplementedError("the rig prescribes the wheel centre through a road_spring tyre")
        wc = m.bodies[f"{c}.wheel"].com
        els[f"{c}.tyre"] = t.model_copy(update=dict(stiffness=1e8, damping=1e3, lift_off=False,
                                                    free_length=float(wc[2]), road_height=0.0))
    els["steering.hands"] = els["steering.hands"].model_copy(
        update=dict(mode="prescribed", input="rig_steer", stiffness=1e4, damping=50.0))
    inputs = dict(m.inputs)
    inputs["rig_steer"] = Input(dimension="angle")
    rig = m.model_copy(update=dict(elements=els, inputs=inputs, sensors={}))
    return compile_model(rig, file=str(p))


@dataclass
class RigPoint:
    wheel_dz_mm: float
    steer_deg: float
    camber_deg: float
    toe_deg: float
    road_wheel_steer_deg: float   # mean of left and right, positive to the left
    kpi_deg: float
    caster_deg: float
    scrub_mm: float
    trail_mm: float
    spring_length_mm: float


def _point(cm, y, name):
    """Ground position of a body point given as a model marker or coordinates."""
    b, _, mk = name.rpartition(".")
    p0 = np.asarray(cm.model.bodies[b].markers[mk].position, float)
    return _moved(cm, y, b, p0)


def _moved(cm, y, body, p0):
    from judder.mbs.rotations import quat_matrix
    k = cm.body_names.index(body)
    o = 13 * k
    c0 = np.asarray(cm.model.bodies[body].com, float)
    R0 = cm.model.bodies[body].orientation.matrix() if cm.model.bodies[body].orientation else np.eye(3)
    R = quat_matrix(y[o + 3:o + 7])
    return y[o:o + 3] + R @ R0.T @ (p0 - c0)


def _axis(cm, y, body, side):
    from judder.mbs.rotations import quat_matrix
    o = 13 * cm.body_names.index(body)
    return side * quat_matrix(y[o + 3:o + 7])[:, 1]   # wheel body y = spin axis, made to point outward


def measure(cm, y, steer_deg=0.0, dz_mm=0.0) -> RigPoint:
    c = CORNER
    ax = _axis(cm, y, f"{c}.wheel", 1.0)
    camber = np.degrees(np.arcsin(-ax[2]))
    toe = np.degrees(np.arctan2(ax[0], ax[1]))
    axr = _axis(cm, y, "front_right.wheel", -1.0)
    # steer to the left: the left wheel's outward axis turns to -x, the right wheel's (outward -y) to +x
    steer = 0.5 * (np.degrees(np.arctan2(-ax[0], ax[1])) + np.degrees(np.arctan2(axr[0], -axr[1])))
    tm = _moved(cm, y, f"{c}.strut_rod", np.asarray(cm.model.elements[TOP_MOUNT].position, float))
    bj = _point(cm, y, f"{c}.knuckle.ball_joint")
    wc = _point(cm, y, f"{c}.wheel.centre")
    u = tm - bj
    kpi = np.degrees(np.arctan2(-u[1], u[2]))
    caster = np.degrees(np.arctan2(-u[0], u[2]))
    ground_z = wc[2] - cm.model.bodies[f"{c}.wheel"].com[2]   # road under the wheel follows the travel
    g = bj + (ground_z - bj[2]) / u[2] * u
    eo = cm.element_outputs(0.0, y)
    e = next(e for e in cm.elements if e.name == f"{c}.spring")
    L = float(eo[e.outputs][0])
    return RigPoint(wheel_dz_mm=dz_mm, steer_deg=steer_deg, camber_deg=float(camber), toe_deg=float(toe),
                    road_wheel_steer_deg=float(steer), kpi_deg=float(kpi), caster_deg=float(caster),
                    scrub_mm=float((wc[1] - g[1]) * 1000), trail_mm=float((g[0] - wc[0]) * 1000),
                    spring_length_mm=L * 1000)


def _du(cm, dz_left=0.0, dz_right=0.0, steer=0.0):
    du = np.zeros(len(cm.input_names))
    du[cm.input_names.index("front_left.road")] = dz_left
    du[cm.input_names.index("front_right.road")] = dz_right
    du[cm.input_names.index("rig_steer")] = steer
    return du


def wheel_travel(cm=None, travel_mm=80.0, n=17, overrides=None) -> list[RigPoint]:
    """Parallel wheel travel of both front wheels over +-travel_mm (positive = bump)."""
    cm = cm or rig_model(overrides)
    out = []
    y = None
    st0 = equilibrium(cm)
    for dz in np.linspace(-travel_mm, travel_mm, n):
        st = equilibrium(cm, y0=st0.y if y is None else y, du=_du(cm, dz / 1000, dz / 1000))
        y = st.y
        out.append(measure(cm, st.y, 0.0, float(dz)))
    return sorted(out, key=lambda p: p.wheel_dz_mm)


def steering_sweep(cm=None, angle_deg=180.0, n=13, overrides=None) -> list[RigPoint]:
    """Steering-wheel sweep over +-angle_deg at the design ride height."""
    cm = cm or rig_model(overrides)
    out = []
    st0 = equilibrium(cm)
    y = st0.y
    for a in np.concatenate([np.linspace(0, angle_deg, n // 2 + 1), np.linspace(0, -angle_deg, n // 2 + 1)[1:]]):
        if a == 0:
            y = st0.y
        st = equilibrium(cm, y0=y, du=_du(cm, steer=np.radians(a)))
        y = st.y
        out.append(measure(cm, st.y, float(a), 0.0))
    return sorted(out, key=lambda p: p.steer_deg)


def summary(travel: list[RigPoint], sweep: list[RigPoint]) -> dict:
    """Design-pose values and gradients (per metre of bump, per degree of steering-wheel angle)."""
    z = np.array([p.wheel_dz_mm for p in travel]) / 1000
    d = {k: np.array([getattr(p, k) for p in travel]) for k in ("camber_deg", "toe_deg", "spring_length_mm")}
    k0 = int(np.argmin(np.abs(z)))
    p0 = travel[k0]
    sw = np.array([p.steer_deg for p in sweep])
    rw = np.array([p.road_wheel_steer_deg for p in sweep])
    small = np.abs(sw) <= 90.0 + 1e-9
    ratio = float(np.polyfit(rw[small], sw[small], 1)[0])
    grad = lambda v: float(np.polyfit(z, v, 1)[0])
    return {
        "camber_deg": p0.camber_deg, "toe_deg": p0.toe_deg, "kpi_deg": p0.kpi_deg, "caster_deg": p0.caster_deg,
        "scrub_radius_mm": p0.scrub_mm, "caster_trail_mm": p0.trail_mm,
        "camber_change_deg": [float(d["camber_deg"].min() - p0.camber_deg), float(d["camber_deg"].max() - p0.camber_deg)],
        "toe_change_deg": [float(d["toe_deg"].min() - p0.toe_deg), float(d["toe_deg"].max() - p0.toe_deg)],
        "camber_gradient_deg_per_m": grad(d["camber_deg"]), "bump_steer_deg_per_m": grad(d["toe_deg"]),
        "motion_ratio": -grad(d["spring_length_mm"] / 1000),
        "steering_ratio": ratio,
        "road_wheel_steer_at_max_deg": [float(rw.min()), float(rw.max())],
        "travel_mm": [float(z.min() * 1000), float(z.max() * 1000)],
    }


def figure(travel: list[RigPoint], sweep: list[RigPoint], path: str | Path) -> Path:
    """Camber and toe vs wheel travel, road-wheel angle vs steering-wheel angle (PNG, atomic)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from judder.io import atomic_write
    fig, ax = plt.subplots(1, 3, figsize=(12, 4))
    z = [p.wheel_dz_mm for p in travel]
    ax[0].plot([p.camber_deg for p in travel], z, "o-")
    ax[0].set(xlabel="camber [deg]", ylabel="wheel travel [mm] (+ bump)", title="camber")
    ax[1].plot([p.toe_deg for p in travel], z, "o-")
    ax[1].set(xlabel="toe-in [deg]", title="bump steer")
    ax[2].plot([p.steer_deg for p in sweep], [p.road_wheel_steer_deg for p in sweep], "o-")
    ax[2].set(xlabel="steering-wheel angle [deg]", ylabel="mean road-wheel angle [deg]", title="steering")
    for a in ax:
        a.grid(True, lw=0.3)
    fig.suptitle("compact_car front left: kinematics rig (body clamped, forces of the design pose)")
    fig.tight_layout()
    path = Path(path)
    with atomic_write(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)
    return path


def run(travel_mm=80.0, steer_deg=180.0, figure_path=None, overrides=None) -> dict:
    cm = rig_model(overrides)
    tr = wheel_travel(cm, travel_mm)
    sw = steering_sweep(cm, steer_deg)
    out = {"summary": summary(tr, sw), "travel": [p.__dict__ for p in tr], "sweep": [p.__dict__ for p in sw]}
    if figure_path:
        out["figure"] = str(figure(tr, sw, figure_path))
    return out
