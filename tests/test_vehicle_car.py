"""The default car: file validates and compiles, static loads, modes, kinematics, symmetry, DV parameters."""

from __future__ import annotations

import numpy as np
import pytest

from judder.vehicle.car import compile_car, default_car_path, equilibrium, load_car, static_check


@pytest.fixture(scope="module")
def car():
    return compile_car()


@pytest.fixture(scope="module")
def statics(car):
    return static_check(car)


def test_file_validates_and_compiles(car):
    assert default_car_path().is_file()
    m = car.model
    assert m.name == "compact_car"
    for b in ("body", "driver", "front_left.knuckle", "front_right.lower_arm", "rear_left.arm",
              "steering.rack_housing", "steering.rack", "steering.steering_wheel"):
        assert b in m.bodies
    assert 1300 < sum(b.mass for b in m.bodies.values()) < 1450       # curb ~1300 kg + 75 kg driver
    assert m.elements["front_left.g_bush"].type == "nonlinear_bushing"
    assert m.elements["steering.mesh"].type == "rack_pinion"
    # the G-bushes carry Bouc-Wen and K(s) states on their soft axis; the curve bushes carry none
    gb = [s for s in car.state_names if ".g_bush." in s]
    assert sorted(gb) == [f"front_{s}.g_bush.{v}_x" for s in ("left", "right") for v in ("v", "z")]
    assert not any(".a_bush." in s or ".mount_" in s for s in car.state_names)


def test_loads_sum_to_weight_and_split(statics):
    s = statics
    assert s.success
    assert abs(s.load_sum_error) < 1e-3                                 # 0.1 %
    assert 0.57 < s.front_share < 0.65                                  # FWD: about 60/40
    assert all(v > 0 for v in s.wheel_loads_N.values())
    # trimmed: equilibrium ~ design pose; the left-hand driver rolls the body about 0.3 deg, which
    # compresses the left corners and extends the right ones by about 3.5 mm
    assert all(abs(v) < 5.0 for v in s.ride_height_change_mm.values())
    assert s.ride_height_change_mm["front_left"] < 0 < s.ride_height_change_mm["front_right"]
    assert "wheel loads sum" in s.text()


def test_mirrored_loads_with_driver_on_centre_line():
    s = static_check(overrides={"parameters.driver_y": 0.0})
    fl, fr = s.wheel_loads_N["front_left"], s.wheel_loads_N["front_right"]
    rl, rr = s.wheel_loads_N["rear_left"], s.wheel_loads_N["rear_right"]
    # only the steering column (about 10 kg, 0.3 m left of centre: ~30 N m of roll moment, about
    # 40 N of left-right difference over the two axles, most on the roll-stiff twist beam) breaks
    # the symmetry now; the driver at 0.37 m would add ~270 N m
    assert 0 < fl - fr < 0.01 * fl and 0 < rl - rr < 0.015 * rl
    assert abs(s.body_roll_deg) < 0.05
    # and the driver on the left loads the left wheels more (the check can fail)
    d = static_check(overrides={"parameters.driver_y": 0.37})
    assert d.wheel_loads_N["front_left"] - d.wheel_loads_N["front_right"] > fl - fr + 50


def _named(modes, body, direction, lo, hi):
    return [m for m in modes if m.body == body and m.direction == direction and lo <= m.frequency_hz <= hi]


def test_modes_of_standing_car(car):
    from judder.analysis.linear import modes
    from judder.solve.linearize import linearize
    st = equilibrium(car)
    md = [m for m in modes(linearize(car, st.y, inputs=[], outputs=[]), f_max=60.0) if m.frequency_hz > 0.3]
    assert _named(md, "body", "z", 0.8, 2.5), "body bounce"
    # standing on the tyres' contact stiffness, pitch is above paper J's band: 2.48 Hz with linear
    # bushes, 2.51 Hz with the identified ones (rolling at 100 km/h: 1.41 Hz)
    assert _named(md, "body", "ry", 0.8, 3.0), "body pitch"
    # standing on Magic Formula tyres, the tyres' contact stiffness (their relaxation states at rest)
    # holds the contact patches laterally: roll about the low McPherson roll axis then couples with
    # it and rises to about 4 Hz (on free-floating plates it is about 2 Hz); docs/vehicle.md
    assert _named(md, "body", "rx", 0.8, 5.0), "body roll"
    hop = [m for m in md if m.body.endswith(".wheel") and m.direction == "z"]
    # rear hop ~19 Hz standing: the held contact patch stiffens the trailing arm's arc (16 Hz on a
    # point-follower tyre)
    assert hop and all(8.0 <= m.frequency_hz <= 20.0 for m in hop), [(m.label, m.frequency_hz) for m in hop]
    assert len(hop) >= 4


def test_dv_parameters_reach_the_elements():
    m0 = load_car()
    m1 = load_car({"parameters.dv5_front_spring_rate": "2.75 kgf/mm", "parameters.dv1_gbush_hardness": 70,
                   "parameters.dv2_gbush_angle": "40 deg", "parameters.dv6_damper_scale": 1.1})
    for side in ("front_left", "front_right"):
        assert m0.elements[f"{side}.spring"].stiffness == pytest.approx(2.5 * 9.80665e3)
        assert m1.elements[f"{side}.spring"].stiffness == pytest.approx(2.75 * 9.80665e3)
        assert m1.elements[f"{side}.g_bush"].hardness == 70
        assert m1.elements[f"{side}.g_bush"].hardness_factor() > 1.05
        assert m1.elements[f"{side}.damper"].extension_scale == pytest.approx(1.1)
    a0 = m0.elements["front_left.g_bush"].frame()
    a1 = m1.elements["front_left.g_bush"].orientation.matrix()
    assert np.degrees(np.arctan2(a0[1, 0], a0[0, 0])) == pytest.approx(30.0)
    assert np.degrees(np.arctan2(a1[1, 0], a1[0, 0])) == pytest.approx(40.0)
    ar = m1.elements["front_right.g_bush"].orientation.matrix()      # mirrored angle on the right
    assert np.degrees(np.arctan2(ar[1, 0], ar[0, 0])) == pytest.approx(-40.0)
    assert m1.elements["rear_left.damper"].extension_scale == pytest.approx(1.1)
    m3 = load_car({"parameters.dv3_rack_mount_hardness": 90, "parameters.dv4_abush_hardness": 65})
    assert m3.elements["steering.mount_left"].hardness_factor() > 1.2
    assert m3.elements["front_left.a_bush"].hardness_factor() < 0.95


def _spring_force_change(cm, dz=0.01):
    """Change of the front-left spring force when its knuckle is lifted by dz (compiled model)."""
    k = cm.body_names.index("front_left.knuckle")
    y = cm.y0.copy()
    f0 = _spring_force(cm, y)
    y[13 * k + 2] += dz
    return _spring_force(cm, y) - f0


def _spring_force(cm, y):
    e = next(e for e in cm.elements if e.name == "front_left.spring")
    return float(cm.element_outputs(0.0, y)[e.outputs][e.output_names.index("spring_force")])


def test_dv5_changes_the_spring_rate_in_the_compiled_car(car):
    soft = compile_car({"parameters.dv5_front_spring_rate": "2.25 kgf/mm"})
    d0, d1 = _spring_force_change(car), _spring_force_change(soft)
    assert d0 > 0 and d1 / d0 == pytest.approx(2.25 / 2.5, rel=1e-6)
    # the preload (static force at the design length) is the trim, not the rate: unchanged
    assert _spring_force(soft, soft.y0) == pytest.approx(_spring_force(car, car.y0))


def test_modes_rolling_at_100_kmh():
    """Rolling, the tyres act through their slips (not as springs at the contact): body modes come
    back to the 1-2 Hz band and the wheel hop stays at 10-17 Hz."""
    from judder.vehicle.car import car_modes
    md = car_modes(100.0, f_max=60.0)
    assert _named(md, "body", "z", 0.8, 2.5), "body bounce"
    assert _named(md, "body", "ry", 0.8, 2.5), "body pitch"
    assert _named(md, "body", "rx", 0.8, 2.5), "body roll"
    hop = [m for m in md if m.body.endswith(".wheel") and m.direction == "z"]
    assert len(hop) >= 4 and all(10.0 <= m.frequency_hz <= 17.0 for m in hop), [(m.label, m.frequency_hz) for m in hop]
    # the front camber/steer mode, linearised about the wheels' steady spin (VehicleView.spin): 15.58 Hz,
    # zeta 0.045 (the snapshot of the turning wheel axes gave 16.51 Hz, 0.058)
    cs = [m for m in md if m.body.startswith("front_") and m.body.endswith(".wheel") and m.direction == "rx"
          and 14.0 <= m.frequency_hz <= 17.0]
    assert len(cs) == 1 and 15.3 < cs[0].frequency_hz < 15.85 and 0.040 < cs[0].damping_ratio < 0.050, cs


def test_grouped_jacobian_equals_coloured_one(car):
    """The sub-model Jacobian (each body's columns with only its own elements) equals the coloured
    full-model one on the car, rolling, to round-off."""
    from judder.vehicle.view import rolling_start
    assert len(car.JG[3]) > 1, "the car should use the grouped Jacobian"
    y = rolling_start(car, equilibrium(car).y, 30.0)
    W = car.work()
    du, f0 = np.zeros(0), np.empty(car.n)
    car.code.f_eval(0.0, y, car.M, W, du, f0)
    J1, J2 = np.zeros((car.n, car.n)), np.zeros((car.n, car.n))     # the pattern is written, the rest stays 0
    car.code.fd_jacobian(0.0, y, car.M, W, du, f0, car.typ, car.cptr, car.cidx, car.rptr, car.ridx, J1)
    car.code.fd_jacobian_grouped(0.0, y, car.M, W, du, car.typ, car.JG, car.rptr, car.ridx, J2,
                                 np.zeros(0, dtype=np.int64))
    scale = np.abs(J1).max(axis=1, keepdims=True) + 1e-300
    assert (np.abs(J1 - J2) / scale).max() < 1e-9
    assert np.abs(J1).max() > 0


def test_structured_newton_solve_on_the_car(car):
    """The block-sparse Newton solve equals a dense solve with the car's own Jacobian, rolling
    (bodies from 0.3 kg to 1300 kg, stiff joints, condition number ~1e13). Without the mass row
    scaling the block LU, pivoting inside diagonal blocks, loses five digits here."""
    from judder.solve.simulate import newton_workspace
    from judder.vehicle.view import rolling_start
    y = rolling_start(car, equilibrium(car).y, 30.0)
    J = car.jacobian(0.0, y)
    NW = newton_workspace(car)
    beta = 2.0 / 3.0 * 5e-4
    assert car.code.schur_factor(J, beta, car.nb, NW)
    r = np.random.default_rng(0).normal(size=car.n)
    x = r.copy()
    car.code.schur_solve(x, car.nb, NW)
    ref = np.linalg.solve(np.eye(car.n) - beta * J, r)
    assert np.abs(x - ref).max() < 1e-9 * np.abs(ref).max()


def test_partial_jacobian_renewal_around_the_pinion(car):
    """Newton stalling on the pinion (backlash contact switches) renews only the columns around
    it: those columns equal the full Jacobian's, and they include the rack's and the mesh state's
    (both sides of the contact) but not a rear wheel's."""
    from judder.solve.simulate import newton_workspace
    from judder.vehicle.view import rolling_start
    y = rolling_start(car, equilibrium(car).y, 30.0)
    NW = newton_workspace(car)
    gptr, gidx = NW[19], NW[20]
    i = car.state_names.index("steering.pinion.w_z")
    gsel = gidx[gptr[i]:gptr[i + 1]]
    cols = np.concatenate([car.JG[4][car.JG[3][g]:car.JG[3][g + 1]] for g in gsel])
    names = {car.state_names[c] for c in cols}
    assert {"steering.rack.v_x", "steering.mesh.theta", "steering.pinion.q_w"} <= names
    assert "rear_left.wheel.w_y" not in names
    W = car.work()
    J = car.jacobian(0.0, y, W=W)
    Jp = np.full_like(J, np.nan)
    Jp[:, cols] = 0.0
    car.code.fd_jacobian_grouped(0.0, y, car.M, W, np.zeros(0), car.typ, car.JG, car.rptr, car.ridx, Jp, gsel)
    assert np.array_equal(Jp[:, cols], J[:, cols])
