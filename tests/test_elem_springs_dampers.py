"""Coil spring with stops and the table damper (plain and on an elastic top mount)."""

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import simulate


def _slider(elements, inputs=None, n=1, sensors=None):
    """n unit-mass bodies at z = 0.5 sliding along z (translational joints), gravity off."""
    bodies, els = {}, {}
    for k in range(n):
        x = float(k)
        bodies[f"b{k}"] = {"mass": 1.0, "inertia": [0.01, 0.01, 0.01], "com": [x, 0, 0.5]}
        els[f"g{k}"] = {"type": "joint", "kind": "translational", "i": "ground", "j": f"b{k}",
                        "position": [x, 0, 0.5]}
    els.update(elements)
    return compile_model(Model.model_validate({"gravity": [0, 0, 0], "bodies": bodies, "inputs": inputs or {},
                                               "elements": els, "sensors": sensors or {}}))


def _outputs(cm, name, y, t=0.0):
    e = next(e for e in cm.elements if e.name == name)
    return dict(zip(e.output_names, cm.element_outputs(t, y)[e.outputs]))


def test_coil_spring_preload_and_progressive_stops():
    cm = _slider({"s": {"type": "coil_spring", "i": "ground", "j": "b0", "point_i": [0, 0, 0.8],
                        "point_j": [0, 0, 0.5], "stiffness": 25000.0, "preload": 3000.0,
                        "bump_gap": "30 mm", "rebound_gap": "40 mm"}})
    zi = cm.state_index("b0.r_z")
    for dz in (0.0, 0.02, 0.035, 0.06, -0.03, -0.045, -0.07):     # body up = spring shorter
        y = cm.y0.copy()
        y[zi] += dz
        o = _outputs(cm, "s", y)
        assert o["length"] == pytest.approx(0.3 - dz, abs=1e-12)
        assert o["spring_force"] == pytest.approx(3000.0 + 25000.0 * dz, rel=1e-9)
        pb, pr = max(dz - 0.03, 0.0), max(-dz - 0.04, 0.0)
        assert o["bump_force"] == pytest.approx(1e7 * pb ** 2 + 5e8 * pb ** 3, abs=1e-9)
        assert o["rebound_force"] == pytest.approx(5e7 * pr ** 2 + 1e9 * pr ** 3, abs=1e-9)
        assert o["force"] == pytest.approx(o["spring_force"] + o["bump_force"] - o["rebound_force"])
        # compression pushes the body down (spring above it)
        fz = cm.f(0.0, y)[cm.state_index("b0.v_z")]
        assert fz == pytest.approx(-o["force"], rel=1e-6, abs=1e-6)


EXT = {"velocity": [0.0, 0.05, 0.13, 0.26, 0.52, 1.0], "force": [0.0, 140.0, 330.0, 560.0, 900.0, 1400.0]}
COMP = {"velocity": [0.05, 0.13, 0.26, 0.52, 1.0], "force": [60.0, 150.0, 260.0, 420.0, 650.0]}


def test_damper_table_both_branches_with_scale_factors():
    cm = _slider({"d": {"type": "damper", "i": "ground", "j": "b0", "point_i": [0, 0, 1.0],
                        "point_j": [0, 0, 0.5], "extension": EXT, "compression": COMP,
                        "extension_scale": 1.1, "compression_scale": 0.9}})
    v = np.concatenate([-np.asarray(COMP["velocity"])[::-1], EXT["velocity"]])
    f = np.concatenate([-np.asarray(COMP["force"])[::-1], EXT["force"]])
    ref = PchipInterpolator(v, f)
    vz = cm.state_index("b0.v_z")
    for vel in (0.03, 0.1, 0.4, 0.9, 1.3, -0.02, -0.2, -0.7, -1.2):   # damper velocity (extension +)
        y = cm.y0.copy()
        y[vz] = -vel                     # body moving down lengthens the damper above it
        o = _outputs(cm, "d", y)
        assert o["velocity"] == pytest.approx(vel, abs=1e-12)
        if abs(vel) <= 1.0:
            expect = ref(vel)
        else:                           # linear extrapolation with the end slope
            end = 1.0 if vel > 0 else -1.0
            expect = ref(end) + ref.derivative()(end) * (vel - end)
        expect *= 1.1 if vel > 0 else 0.9
        assert o["force"] == pytest.approx(expect, rel=1e-9), vel
    # the branches are what they say: 1400 N * 1.1 at +1 m/s, 650 N * 0.9 at -1 m/s
    y = cm.y0.copy()
    y[vz] = -1.0
    assert _outputs(cm, "d", y)["force"] == pytest.approx(1540.0)
    y[vz] = 1.0
    assert _outputs(cm, "d", y)["force"] == pytest.approx(-585.0)


def _fit(t, x, w):
    A = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(A, x, rcond=None)[0]
    return complex(b, -a)     # x = Re(X exp(i w t))  ->  X = b - i a


def test_elastically_mounted_damper_matches_series_transfer_function():
    """Linear damper c in series with mount k: F/x = k c jw / (k + c jw), amplitude and phase."""
    c, k = 1650.0, 2.0e5               # corner at k/c = 121 rad/s (19 Hz)
    freqs = [5.0, 19.0, 60.0]
    els, inputs = {}, {}
    for n, fr in enumerate(freqs):
        x = float(n)
        els[f"d{n}"] = {"type": "damper", "i": "ground", "j": f"b{n}", "point_i": [x, 0, 1.0],
                        "point_j": [x, 0, 0.5], "coefficients": [c, c], "mount_stiffness": k}
        # a stiff road spring makes the body follow the prescribed height
        els[f"drive{n}"] = {"type": "road_spring", "body": f"b{n}", "point": [x, 0, 0.5], "stiffness": 1e8,
                            "damping": 2e3, "free_length": 0.5, "lift_off": False, "input": f"u{n}"}
        inputs[f"u{n}"] = {"dimension": "length", "signal": {"type": "sine", "amplitude": 1e-3,
                                                              "frequency": fr}}
    cm = _slider(els, inputs, n=3, sensors={f"d{n}": {"type": "element", "element": f"d{n}"} for n in range(3)})
    res = simulate(cm, t_end=0.6, step=1e-4, output_rate=5000, method="bdf2")
    assert res.metadata["stats"]["newton_failures"] == 0
    t = res.t
    for n, fr in enumerate(freqs):
        o = {q: np.asarray(res[f"d{n}.{q}"]) for q in ("force", "length")}
        sel = t > 0.2
        w = 2 * np.pi * fr
        H = _fit(t[sel], o["force"][sel], w) / _fit(t[sel], o["length"][sel] - 0.5, w)
        H0 = k * c * 1j * w / (k + c * 1j * w)
        assert abs(H) == pytest.approx(abs(H0), rel=2e-3), fr
        assert np.degrees(np.angle(H / H0)) == pytest.approx(0.0, abs=0.1), fr
