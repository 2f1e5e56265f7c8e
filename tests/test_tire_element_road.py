"""Road descriptions of the tyre element: heights, slopes, obstacles, friction (no model compile)."""

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from judder.tire.road import RoadSpec, evaluate_road

ROAD = TypeAdapter(RoadSpec)


def test_flat_road_with_grade_and_cross_slope():
    r = ROAD.validate_python({"type": "flat", "height": "10 mm", "grade": 0.05, "cross_slope": -0.02})
    h, hx, hy, mu = evaluate_road(r, [0.0, 2.0], y=1.0)
    assert h == pytest.approx([0.01 - 0.02, 0.01 + 0.1 - 0.02])
    assert np.all(hx == 0.05) and np.all(hy == -0.02) and np.all(mu == 1.0)


def test_profile_linear_and_cubic_interpolate_the_points_and_hold_the_ends():
    pts = {"x": [0.0, 1.0, 2.0, 3.0], "z": [0.0, 0.01, 0.0, 0.02]}
    lin = ROAD.validate_python({"type": "profile", "profile": pts})
    cub = ROAD.validate_python({"type": "profile", "profile": pts, "interpolation": "cubic"})
    for r in (lin, cub):
        h, _, _, _ = evaluate_road(r, [-1.0, 0.0, 1.0, 2.0, 3.0, 5.0])
        assert h == pytest.approx([0.0, 0.0, 0.01, 0.0, 0.02, 0.02], abs=1e-12)
    h, hx, _, _ = evaluate_road(lin, [0.5, 2.5])
    assert h == pytest.approx([0.005, 0.01]) and hx == pytest.approx([0.01, 0.02])
    # the cubic slope is continuous at a node and matches the height's derivative
    x = np.array([0.999999, 1.000001])
    _, hxc, _, _ = evaluate_road(cub, x)
    assert hxc[0] == pytest.approx(hxc[1], rel=1e-4)
    xs = np.linspace(0.2, 2.8, 7)
    hp, _, _, _ = evaluate_road(cub, xs + 1e-6)
    hm, _, _, _ = evaluate_road(cub, xs - 1e-6)
    assert evaluate_road(cub, xs)[1] == pytest.approx((hp - hm) / 2e-6, rel=1e-5)


def test_profile_from_a_csv_property_file(tmp_path):
    f = tmp_path / "track.csv"
    f.write_text("# left wheel track\ndistance [m],height [mm]\n0,0\n10,5\n20,0\n")
    r = ROAD.validate_python({"type": "profile", "profile": str(f)})
    h, hx, _, _ = evaluate_road(r, [5.0, 15.0])
    assert h == pytest.approx([0.0025, 0.0025]) and hx == pytest.approx([5e-4, -5e-4])


def test_ledge_and_cleat_shapes():
    r = ROAD.validate_python({"type": "obstacles", "obstacles": [
        {"kind": "ledge", "position": 1.0, "height": 0.01, "rounding": 0.02},
        {"kind": "cleat", "position": 3.0, "height": 0.015, "length": 0.1, "flank": 0.01}]})
    h, hx, _, _ = evaluate_road(r, [0.98, 0.99, 1.0, 1.01, 1.02, 2.9, 3.0, 3.05, 3.1, 3.2])
    assert h == pytest.approx([0, 0, 0.005, 0.01, 0.01, 0.01, 0.0175, 0.025, 0.0175, 0.01], abs=1e-12)
    assert hx[2] == pytest.approx(0.01 * 1.5 / 0.02)     # smoothstep: peak slope 1.5 H / length
    assert hx[0] == 0.0 and hx[4] == 0.0 and hx[7] == 0.0
    assert hx[6] > 0 > hx[8]


def test_friction_map_and_moving_surface():
    r = ROAD.validate_python({"type": "flat", "friction": {"x": [0.0, 10.0], "mu": [1.0, 0.3]},
                              "velocity": [-5.0, 0.0, 0.0]})
    _, _, _, mu = evaluate_road(r, [-1.0, 5.0, 20.0])
    assert mu == pytest.approx([1.0, 0.65, 0.3])
    _, _, _, mu_t = evaluate_road(r, [0.0], t=1.0)      # the surface moved 5 m back: s = x + 5
    assert mu_t == pytest.approx([0.65])


@pytest.mark.parametrize("bad", [
    {"type": "profile", "profile": {"x": [0.0, 0.0], "z": [0.0, 1.0]}},
    {"type": "profile", "profile": {"x": [0.0], "z": [0.0]}},
    {"type": "obstacles", "obstacles": [{"kind": "cleat", "position": 1, "height": 0.01}]},
    {"type": "obstacles", "obstacles": [{"kind": "ledge", "position": 1, "height": 0.01, "rounding": 0}]},
    {"type": "flat", "friction": {"x": [0, 1], "mu": [1.0, -0.1]}},
    {"type": "bumpy"},
])
def test_bad_roads_are_refused(bad):
    from judder.errors import ModelError
    with pytest.raises((ValidationError, ModelError)):
        evaluate_road(ROAD.validate_python(bad), [0.0])


def test_profile_errors_name_the_problem():
    r = ROAD.validate_python({"type": "profile", "profile": {"x": [0.0, 1.0, 0.5], "z": [0, 0, 0]}})
    from judder.errors import ModelError
    with pytest.raises(ModelError, match="increase strictly"):
        evaluate_road(r, [0.0])
