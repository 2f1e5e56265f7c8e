"""The default car on rigid-ring tyres (``parameters.tire_model: ring``): the belt bodies, their
mass taken off the wheels, mirrored right corners, statics, the rolling start and a short judder run;
and the MF car (the default) unchanged by the template choice."""

import numpy as np
import pytest

from judder.errors import ModelError
from judder.mbs.compile import compile_model
from judder.solve.statics import equilibrium
from judder.tire import default_tire_path
from judder.tire.ring import ring_from_spec
from judder.vehicle.car import load_car
from judder.vehicle.view import VehicleView

RING = {"parameters.tire_model": "ring"}
R = ring_from_spec(str(default_tire_path()))
CORNERS = ("front_left", "front_right", "rear_left", "rear_right")


@pytest.fixture(scope="module")
def cars():
    return load_car(), load_car(RING)


def _corner_mass(model, corner):
    return sum(model.bodies[b].mass for b in VehicleView(model).role(corner).members)


def test_ring_car_keeps_every_corners_mass_and_names(cars):
    mf, ring = cars
    assert VehicleView(ring).total_mass() == VehicleView(mf).total_mass()
    for c in CORNERS:
        belt = f"{c}.belt"
        assert belt in VehicleView(ring).role(c).members            # the belt is part of its corner
        assert ring.bodies[belt].mass == R.mass
        assert ring.bodies[f"{c}.wheel"].mass == mf.bodies[f"{c}.wheel"].mass - R.mass
        assert np.allclose(np.diag(ring.bodies[f"{c}.wheel"].inertia) + R.inertia,
                           np.diag(mf.bodies[f"{c}.wheel"].inertia))
        assert _corner_mass(ring, c) == pytest.approx(_corner_mass(mf, c), abs=1e-12)
        assert ring.bodies[belt].com == mf.bodies[f"{c}.wheel"].com
        side = ring.elements[f"{c}.sidewall"]
        assert (side.i, side.j) == (f"{c}.wheel", belt)
        assert ring.elements[f"{c}.tyre"].wheel == belt and ring.elements[f"{c}.tyre"].ring_residual
        # the tyre keeps its name and role on both cars, the MF car has no ring parts
        assert VehicleView(ring).role(c).element("tyre") == VehicleView(mf).role(c).element("tyre") == f"{c}.tyre"
        assert f"{c}.belt" not in mf.bodies and f"{c}.sidewall" not in mf.elements
        assert mf.elements[f"{c}.tyre"].wheel == f"{c}.wheel" and not mf.elements[f"{c}.tyre"].ring_residual


def test_right_corners_are_mirrored(cars):
    _, ring = cars
    for axle in ("front", "rear"):
        left, right = ring.elements[f"{axle}_left.sidewall"], ring.elements[f"{axle}_right.sidewall"]
        assert right.spin_axis == tuple(-x for x in left.spin_axis) and right.forward == left.forward
        bl, br = ring.bodies[f"{axle}_left.belt"].com, ring.bodies[f"{axle}_right.belt"].com
        assert br == (bl[0], -bl[1], bl[2])


@pytest.fixture(scope="module")
def ring_statics(cars):
    cm = compile_model(cars[1])
    st = equilibrium(cm)
    return cm, st


def test_ring_car_statics(cars, ring_statics):
    cm, st = ring_statics
    assert st.success
    view = VehicleView(cars[1], cm)
    loads = view.tyre_loads(st.y)
    weight = view.total_mass() * 9.80665
    assert sum(loads.values()) == pytest.approx(weight, rel=1e-6)
    out = view.element_outputs(st.y)
    for c in CORNERS:
        side, tyre = out[f"{c}.sidewall"], out[f"{c}.tyre"]
        # the sidewall carries the load less the belt's weight, deflected by it over k_z
        assert -side["fz"] == pytest.approx(tyre["Fz"] - R.mass * 9.80665, rel=1e-3)
        assert side["dz"] == pytest.approx(-side["fz"] / R.stiffness[2], rel=1e-3)
        assert tyre["deflection"] > 0


def test_rolling_start_spins_belt_and_rim_together(cars, ring_statics):
    from judder.mbs.rotations import quat_matrix
    cm, st = ring_statics
    view = VehicleView(cars[1], cm)
    y = view.rolling_start(st.y, 30.0)
    for c in CORNERS:
        assert view.tyre_bodies(f"{c}.tyre") == [f"{c}.belt", f"{c}.wheel"]
        spins = []
        for b in (f"{c}.belt", f"{c}.wheel"):
            k = 13 * cm.body_names.index(b)
            spins.append(quat_matrix(y[k + 3:k + 7]) @ y[k + 10:k + 13])
        re = view.rolling_radii(st.y)[f"{c}.tyre"]
        assert np.allclose(spins[0], spins[1]) and abs(spins[0][1]) == pytest.approx(30.0 / re)
    # the linearisation's spin (VehicleView.spin): belt and rim about the axle at that rate; standing, none
    spin, rest = view.spin(y), view.spin(st.y)
    assert set(spin) == set(rest) == {f"{c}.{b}" for c in CORNERS for b in ("belt", "wheel")}
    for b, s in spin.items():
        re = view.rolling_radii(st.y)[f"{b.split('.')[0]}.tyre"]
        assert abs(s[1]) == pytest.approx(30.0 / re, rel=1e-3) and abs(s[0]) == abs(s[2]) == 0.0
        assert not np.any(rest[b])


def test_ring_car_runs_the_judder_maneuver():
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    run = run_maneuver(judder_braking(speed_end="177 km/h"), overrides=RING, progress=False)
    r = run.result
    assert r.t[-1] > 0.4 and all(np.isfinite(v) and v > 0 for v in run.responses.values())
    wind = r.channels["front_left.tyre.Fx"]              # the channels by role, as on the MF car
    assert np.isfinite(wind).all() and wind.mean() < -500.0   # braking
    omega = r.channels["front_left.tyre.omega"]
    assert np.allclose(omega * r.channels["front_left.tyre.Re"], r.channels["front_left.tyre.vx"], rtol=0.05)


def test_unknown_tire_model_is_a_one_line_error():
    with pytest.raises(ModelError, match="tyre_swift") as e:
        load_car({"parameters.tire_model": "swift"})
    assert "\n" not in str(e.value)


def test_inline_subsystems_keep_their_names(tmp_path):
    from judder.model.load import load_model
    (tmp_path / "part.yaml").write_text("bodies:\n  b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}\n")
    (tmp_path / "outer.yaml").write_text("subsystems:\n  p: {template: part, inline: true}\n")
    model = tmp_path / "m.yaml"
    model.write_text("subsystems:\n  c: {template: outer}\n")
    assert list(load_model(model).bodies) == ["c.b"]          # not c.p.b
    (tmp_path / "outer.yaml").write_text("subsystems:\n  p: {template: part, inline: 3}\n")
    with pytest.raises(ModelError, match="inline must be true or false") as e:
        load_model(model)
    assert e.value.field and e.value.field.endswith("inline")
    (tmp_path / "outer.yaml").write_text("bodies:\n  b: {mass: 1, inertia: [1, 1, 1], com: [0, 0, 0]}\n"
                                         "subsystems:\n  p: {template: part, inline: true}\n")
    with pytest.raises(ModelError, match="defined by subsystem"):
        load_model(model)
