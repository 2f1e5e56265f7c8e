"""Static force-deflection curves: table points, monotonicity, extrapolation, CSV source; frame angle."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judder.elements.base import PackContext
from judder.elements.bushing_nonlinear import NonlinearBushingSpec, pack
from judder.elements.bushing_spline import spline_eval_many
from judder.model.schema import Model
from judder.rigs.bushing import quasi_static_force

# a typical progressive bush curve (stiffening towards the bump stop), not symmetric
X_MM = [-4.0, -3.0, -1.5, 0.0, 1.0, 2.5, 3.5, 4.0]
F_KN = [-6.0, -2.5, -0.9, 0.0, 0.55, 1.8, 4.0, 7.5]


def _spec(curve, d="x", **extra):
    return NonlinearBushingSpec.model_validate({
        "type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0],
        "directions": {d: {"curve": curve}}, **extra})


def _ctx():
    poses = {"b": (np.zeros(3), np.eye(3)), "ground": (np.zeros(3), np.eye(3))}
    return PackContext(None, {"b": 0, "ground": 1}, poses, {}, "bush")


def _eval(spec, xs):
    pk = pack(spec, _ctx())
    tab = np.asarray(pk.tab + [0.0])
    out = np.empty(len(xs))
    spline_eval_many(tab, pk.ip[0], np.asarray(xs, float), out)
    return out


INLINE = {"x": [f"{v} mm" for v in X_MM], "f": [f"{v} kN" for v in F_KN]}


def test_reproduces_table_points_through_the_kernel():
    s = _spec(INLINE)
    for xm, fk in zip(X_MM, F_KN, strict=True):
        assert quasi_static_force(s, "x", xm * 1e-3) == pytest.approx(fk * 1e3, rel=1e-12, abs=1e-9)


def test_monotone_and_linear_extrapolation_with_end_slopes():
    s = _spec(INLINE)
    x = np.linspace(-4e-3, 4e-3, 4001)
    f = _eval(s, x)
    assert np.all(np.diff(f) > 0)
    # no overshoot between points (a natural cubic spline of these data overshoots near 3.5-4 mm)
    for a, b, fa, fb in zip(X_MM[:-1], X_MM[1:], F_KN[:-1], F_KN[1:], strict=True):
        sel = (x >= a * 1e-3) & (x <= b * 1e-3)
        assert f[sel].min() >= fa * 1e3 - 1e-9 and f[sel].max() <= fb * 1e3 + 1e-9
    h = 1e-9
    right = (_eval(s, [4e-3])[0] - _eval(s, [4e-3 - h])[0]) / h
    left = (_eval(s, [-4e-3 + h])[0] - _eval(s, [-4e-3])[0]) / h
    xo = np.array([-6e-3, -5e-3, 5e-3, 7e-3])
    expect = np.where(xo < 0, -6e3 + left * (xo + 4e-3), 7.5e3 + right * (xo - 4e-3))
    np.testing.assert_allclose(_eval(s, xo), expect, rtol=1e-6)


def test_csv_property_file_equals_inline_table_and_torque_curves(tmp_path):
    p = tmp_path / "bush_x.csv"
    p.write_text("# measured static curve\ndeflection [mm],force [kN]\n"
                 + "".join(f"{a},{b}\n" for a, b in zip(X_MM, F_KN, strict=True)))
    x = np.linspace(-5e-3, 5e-3, 301)
    np.testing.assert_allclose(_eval(_spec(str(p)), x), _eval(_spec(INLINE), x), rtol=1e-13, atol=1e-9)
    tors = _spec({"x": ["-2 deg", "0 deg", "3 deg"], "f": ["-20 N*m", "0 N*m", "45 N*m"]}, d="rz")
    assert quasi_static_force(tors, "rz", math.radians(3)) == pytest.approx(45.0, rel=1e-9)
    with pytest.raises(ValueError, match="torque|rot|N"):
        _spec({"x": ["0 deg", "1 deg"], "f": ["0 N", "1 N"]}, d="rz")
    with pytest.raises(Exception, match="increasing"):
        pack(_spec({"x": [0.0, 0.0, 1e-3], "f": [0, 1, 2]}), _ctx())


def test_hardness_scales_curve_forces():
    from judder.materials import hardness_stiffness_factor
    x = np.linspace(-4e-3, 4e-3, 9)
    fac = hardness_stiffness_factor(80, 70)
    np.testing.assert_allclose(_eval(_spec(INLINE, hardness=80, reference_hardness=70), x),
                               fac * _eval(_spec(INLINE), x), rtol=1e-12)


def test_mounting_angle_rotates_the_bushing_frame_in_a_compiled_model():
    from judder.mbs.compile import compile_model
    # G-bush style: stiff radially along the frame x axis; turning the frame by 30 deg about z moves
    # the stiff axis, so a ground-x deflection loads both frame axes as cos/sin
    model = Model.model_validate({
        "name": "angle", "gravity": [0, 0, 0],
        "bodies": {"b": {"mass": 1.0, "inertia": [1, 1, 1], "com": [0, 0, 0]}},
        "elements": {"bush": {"type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0],
                              "stiffness": [1e6, 1e5, 1e5], "rot_stiffness": [1e3, 1e3, 1e3],
                              "angle": "30 deg", "angle_axis": "z",
                              "orientation": {"rpy": [0, 0, "10 deg"]}}}})
    cm = compile_model(model)
    y = cm.y0.copy()
    y[0] = 1e-3
    eo = cm.element_outputs(0.0, y)
    d = eo[cm.elements[0].outputs][6:9]
    a = math.radians(40.0)
    np.testing.assert_allclose(d, [1e-3 * math.cos(a), -1e-3 * math.sin(a), 0.0], atol=1e-12)
    ydot = cm.f(0.0, y)
    Fx = ydot[7] * 1.0    # body mass 1 kg: linear acceleration = force
    k_eff = 1e6 * math.cos(a) ** 2 + 1e5 * math.sin(a) ** 2
    assert -Fx == pytest.approx(k_eff * 1e-3, rel=1e-9)
