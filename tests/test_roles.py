"""Roles: templates and models declare what their parts are, and maneuvers find them by role, so a
renamed subsystem still runs and a missing role is an error that names it."""

import math
import shutil
from pathlib import Path

import pytest

from judder.errors import ModelError
from judder.maneuvers.judder_braking import judder_braking
from judder.model.load import load_model
from judder.vehicle.car import default_car_path, load_car
from judder.vehicle.view import VehicleView

CAR_DIR = default_car_path().parent


def test_default_car_roles():
    v = VehicleView(load_car())
    places = [(c.name, c.axle, c.side) for c in v.corners()]
    assert places == [("front_left", "front", "left"), ("front_right", "front", "right"),
                      ("rear_left", "rear", "left"), ("rear_right", "rear", "right")]
    fr = v.corner("front", "right")          # the mirrored template's side is flipped
    assert fr.body("wheel") == "front_right.wheel" and fr.element("brake") == "front_right.brake"
    assert "front_right.strut_rod" in fr.members          # every body of the subsystem, declared or not
    assert v.chassis_body == "body"
    assert v.channel("steering.wheel_rim.acc_lat") == "steering.steering_wheel_rim.acc_lat"
    assert v.channel("front-left.tie_rod.acc_lat") == "front_left.tie_rod_outer.acc_lat"
    assert [b for _, b in v.brakes()] == [f"{c}.brake" for c in ("front_left", "front_right", "rear_left",
                                                                    "rear_right")]
    assert v.tyres() == [f"{c}.tyre" for c in ("front_left", "front_right", "rear_left", "rear_right")]


def _copy_car(tmp_path: Path) -> Path:
    """A copy of the default car's folder, with the tyre files where its templates look for them
    (../../tires: outside the car's folder, so loading it needs allow_outside=True)."""
    d = tmp_path / "data" / "vehicles" / "car"
    shutil.copytree(CAR_DIR, d)
    shutil.copytree(CAR_DIR.parent.parent / "tires", tmp_path / "data" / "tires")
    return d


def _renamed_car(tmp_path: Path) -> Path:
    """The default car with its subsystems under other names."""
    d = _copy_car(tmp_path)
    p = d / "compact_car.yaml"
    text = p.read_text()
    for old, new in (("front_left", "vl"), ("front_right", "vr"), ("rear_left", "hl"), ("rear_right", "hr"),
                     ("steering", "lenkung")):
        text = text.replace(f"  {old}:\n    template:", f"  {new}:\n    template:")
    text = text.replace("steering.rack", "lenkung.rack").replace("rear_left.arm", "hl.arm")
    text = text.replace("rear_right.arm", "hr.arm")
    p.write_text(text)
    return p


def test_a_renamed_car_gets_its_brake_torque_variation_by_role(tmp_path):
    """Before roles the judder maneuver found the front brakes by 'front' in their names and the side
    by 'left'/'_fl': with other names it found no front brake at all."""
    model = load_model(_renamed_car(tmp_path), allow_outside=True)
    view = VehicleView(model)
    m = judder_braking()
    prepared = m.prepare(model, view)
    amp = m.settings.btv.ratio * (sum(b.mass for b in model.bodies.values()) * m.settings.deceleration * 0.3
                                  * m.settings.front_share / 2)
    fl, fr, rl = (prepared.elements[n] for n in ("vl.brake", "vr.brake", "hl.brake"))
    assert fl.scale == pytest.approx(0.4) and rl.scale == pytest.approx(0.1)
    assert [t.phase for t in fl.btv] == [0.0] and [t.phase for t in fr.btv] == [pytest.approx(math.pi)]
    assert fl.btv[0].amplitude == pytest.approx(amp) and rl.btv == []
    assert prepared.elements["lenkung.hands"].mode == "held"
    assert view.channel("front-left.tie_rod.acc_lat") == "vl.tie_rod_outer.acc_lat"


def _quarter_with_brake(roles: dict | None = None):
    from judder.model.load import model_from_dict
    d = {"bodies": {"k": {"mass": 10, "inertia": [0.1, 0.1, 0.1], "com": [0, 0, 0.3]},
                    "w": {"mass": 10, "inertia": [0.5, 0.8, 0.5], "com": [0, 0.1, 0.3]}},
         "elements": {"b": {"type": "disc_brake", "i": "k", "j": "w", "position": [0, 0.1, 0.3],
                            "orientation": {"z_axis": [0, 1, 0]}}}}
    if roles is not None:
        d["roles"] = roles
    return model_from_dict(d)


def test_missing_roles_are_errors_that_name_them():
    m = judder_braking()
    with pytest.raises(ModelError, match="brake 'b' belongs to no corner role"):
        m.prepare(_quarter_with_brake(), VehicleView(_quarter_with_brake()))
    model = _quarter_with_brake({"c": {"kind": "corner", "axle": "front", "side": "left",
                                       "bodies": {"wheel": "w"}, "elements": {"brake": "b"}}})
    with pytest.raises(ModelError, match="no chassis role"):
        m.prepare(model, VehicleView(model))
    with pytest.raises(ModelError, match="declares no sensor 'tie_rod'.*it has: none"):
        VehicleView(model).channel("front-left.tie_rod.acc_lat")
    with pytest.raises(ModelError, match="no rear-left corner"):
        VehicleView(model).corner("rear", "left")


def test_role_references_are_checked_at_load():
    with pytest.raises(ModelError, match="roles.c.elements.brake: unknown element 'brk'"):
        _quarter_with_brake({"c": {"kind": "corner", "axle": "front", "side": "left", "elements": {"brake": "brk"}}})
    with pytest.raises(ModelError, match="needs its axle"):
        _quarter_with_brake({"c": {"kind": "corner", "side": "left"}})
    with pytest.raises(ModelError, match="front-left corner is also"):
        _quarter_with_brake({"c": {"kind": "corner", "axle": "front", "side": "left"},
                             "d": {"kind": "corner", "axle": "front", "side": "left"}})


def test_template_role_errors_name_the_template(tmp_path):
    d = _copy_car(tmp_path)
    t = d / "mcpherson.yaml"
    t.write_text(t.read_text().replace("steering_link: tie_rod,", "steering_link: tie_rood,"))
    with pytest.raises(ModelError) as exc:
        load_model(d / "compact_car.yaml", allow_outside=True)
    assert exc.value.file.endswith("mcpherson.yaml") and "tie_rood" in str(exc.value)
    c = d / "compact_car.yaml"
    t.write_text((CAR_DIR / "mcpherson.yaml").read_text())
    c.write_text(c.read_text().replace("    axle: front\n", "    axle: middle\n", 1))
    with pytest.raises(ModelError, match="axle"):
        load_model(c, allow_outside=True)
