"""Zero-mass links (docs/architecture.md, "Zero-mass links"): the same motion as a light link in the
limit, series bushings' closed-form eigenfrequency, statics, a free spin about the link's own axis,
Newton's iterations, and the schema."""

from __future__ import annotations

import numpy as np
import pytest

from judder.analysis.linear import modes
from judder.errors import ModelError
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.linearize import linearize
from judder.solve.simulate import simulate
from judder.solve.statics import equilibrium

TAU = 1e-4          # s: every bushing's damping is TAU times its stiffness (series stays Kelvin-Voigt)
K1 = [4e5, 5e5, 2e5]
K2 = [6e5, 7e5, 3e5]
R1 = [3e3, 4e3, 2e3]
R2 = [5e3, 6e3, 2.5e3]
M = 10.0


def _bush(i, j, z, k, kr):
    return {"type": "bushing", "i": i, "j": j, "position": [0, 0, z], "stiffness": k, "rot_stiffness": kr,
            "damping": [TAU * x for x in k], "rot_damping": [TAU * x for x in kr]}


def series(link_mass=None, gravity=(0.0, 0.0, 0.0), v0=(0.02, -0.03, 0.1), w0=(0.3, -0.2, 0.5)) -> Model:
    """ground - bushing 1 - link - bushing 2 - mass, along z; the link massless (None) or light."""
    link = ({"massless": True} if link_mass is None else
            {"mass": link_mass, "inertia": [link_mass * 2.5e-3, link_mass * 2e-3, link_mass * 1.5e-3]})
    return Model.model_validate({
        "name": "series", "gravity": list(gravity),
        "bodies": {"link": {**link, "com": [0, 0, 0.5]},
                   "mass": {"mass": M, "inertia": [0.2, 0.25, 0.3], "com": [0, 0, 0.7],
                            "velocity": list(v0), "angular_velocity": list(w0)}},
        "elements": {"b1": _bush("ground", "link", 0.45, K1, R1), "b2": _bush("link", "mass", 0.55, K2, R2)},
        "sensors": {"m": {"type": "marker", "body": "mass", "point": [0.05, 0.02, 0.7],
                          "quantities": ["pos", "acc"]},
                    "l": {"type": "marker", "body": "link", "point": [0.03, 0.0, 0.5], "quantities": ["pos", "acc"]}},
    })


def _run(model, t_end=0.15):
    return simulate(compile_model(model), t_end=t_end, step=5e-4, output_rate=2000)


CH = [f"m.{q}_{d}" for q in ("pos", "acc") for d in "xyz"] + [f"l.pos_{d}" for d in "xyz"]
CH_ACC = [f"l.acc_{d}" for d in "xyz"]


def _diff(a, b, ch=CH):
    # from 5 ms on: the light link's initial layer (at rest beside the moving mass, its damping
    # force accelerates it over m / c, 1 ms at 0.1 kg) is what a massless link's balance skips
    return max(float(np.abs(a[c][10:] - b[c][10:]).max() / np.abs(b[c][10:]).max()) for c in ch)


def test_massless_link_is_the_limit_of_a_light_link():
    ref = _run(series())
    runs = [_run(series(m)) for m in (1e-1, 1e-2, 1e-3)]
    d = [_diff(r, ref) for r in runs]
    # the mass's motion and the link's pose: the difference falls in proportion to the link's mass
    assert 8 < d[0] / d[1] < 12.5 and 8 < d[1] / d[2] < 12.5, d
    assert d[2] < 1e-3, d
    # the link's acceleration (from the integration formula): converges once past its own dynamics
    da = [_diff(r, ref, CH_ACC) for r in runs[1:]]
    assert 5 < da[0] / da[1] < 40 and da[1] < 2e-3, da


def test_series_bushings_eigenfrequency_and_no_link_modes():
    cm = compile_model(series())
    lin = linearize(cm, equilibrium(cm).y, outputs=["m.pos_z", "l.acc_z"])
    md = modes(lin)
    assert len(md) == 6                    # the mass's six; none of the link
    assert all(m.body == "mass" for m in md)
    z = [m for m in md if m.direction == "z"]
    assert len(z) == 1
    ks = K1[2] * K2[2] / (K1[2] + K2[2])
    assert abs(z[0].frequency_hz / (np.sqrt(ks / M) / (2 * np.pi)) - 1) < 1e-6
    # a link with mass adds its own six modes
    cm_l = compile_model(series(0.5))
    assert len(modes(linearize(cm_l, equilibrium(cm_l).y, outputs=[]))) == 12


def test_statics_series_deflection():
    g = 9.80665
    cm = compile_model(series(gravity=(0, 0, -g), v0=(0, 0, 0), w0=(0, 0, 0)))
    st = equilibrium(cm)
    assert st.success
    zl = -M * g / K1[2]                     # the link carries the mass's weight, none of its own
    zm = zl - M * g / K2[2]
    assert abs(st.y[2] - 0.5 - zl) < 1e-9
    assert abs(st.y[13 + 2] - 0.7 - zm) < 1e-9


def rod(rod_mass=None, supports=2) -> Model:
    """A mass on a bushing to ground and a rod with ball joints at both ends (ground to mass) along y:
    nothing holds the rod's spin about its own axis."""
    link = ({"mass": 0} if rod_mass is None else
            {"mass": rod_mass, "inertia": [rod_mass * 0.02, rod_mass * 1e-4, rod_mass * 0.02]})
    el = {"mount": {"type": "bushing", "i": "ground", "j": "mass", "position": [0, 0.6, 0.5],
                    "stiffness": [2e5, 3e5, 2.5e5], "rot_stiffness": [2e3, 3e3, 4e3],
                    "damping": [200, 300, 250], "rot_damping": [2, 3, 4]},
          "ball_a": {"type": "joint", "kind": "spherical", "i": "ground", "j": "rod", "position": [0, 0, 0.5],
                     "stiffness": 1e7, "damping": 1e3},
          "ball_b": {"type": "joint", "kind": "spherical", "i": "rod", "j": "mass", "position": [0, 0.5, 0.5],
                     "stiffness": 1e7, "damping": 1e3}}
    if supports == 1:
        del el["ball_b"]
    return Model.model_validate({
        "name": "rod", "gravity": [0, 0, 0],
        "bodies": {"rod": {**link, "com": [0, 0.25, 0.5]},
                   "mass": {"mass": 8.0, "inertia": [0.1, 0.12, 0.14], "com": [0, 0.6, 0.5],
                            "velocity": [0.05, 0.1, -0.04], "angular_velocity": [0.4, 0.2, -0.3]}},
        "elements": el,
        "sensors": {"m": {"type": "marker", "body": "mass", "point": [0.02, 0.6, 0.5], "quantities": ["pos"]}},
    })


def test_free_spin_of_a_rod_is_regularised_and_matches_a_light_rod():
    cm = compile_model(rod())
    axis, c = cm.extra["massless_spin"]["rod"]
    assert abs(abs(axis[1]) - 1.0) < 1e-6 and c > 0         # found: the rod's own axis (y)
    r0 = simulate(cm, t_end=0.1, step=5e-4, output_rate=2000)
    st = r0.metadata["stats"]
    assert st["newton_failures"] == 0 and st["newton_iterations"] <= 2.5 * st["steps"]
    d = []
    for m in (1e-2, 1e-3):         # (lighter rods than 1e-3 kg: their own Newton is the worse solve)
        r1 = _run(rod(m), t_end=0.1)
        d.append(max(float(np.abs(r0[f"m.pos_{x}"] - r1[f"m.pos_{x}"]).max() / np.ptp(r1[f"m.pos_{x}"]))
                     for x in "xyz"))
    assert 8 < d[0] / d[1] < 12.5 and d[1] < 3e-4, d
    # the modes of the mass alone, the rod's spin not among them
    assert len(modes(linearize(cm, outputs=[]))) == 6


def test_unsupported_massless_body_is_an_error_naming_it():
    with pytest.raises(ModelError, match="massless body 'rod' is free in 3 direction"):
        compile_model(rod(supports=1))


def test_newton_iterations_per_step():
    r = _run(series(), t_end=0.3)
    st = r.metadata["stats"]
    per_step = st["newton_iterations"] / st["steps"]
    assert 1.0 <= per_step <= 3.0, per_step
    assert st["newton_failures"] == 0


def test_schema_forms():
    base = {"com": [0, 0, 0]}
    assert Model.model_validate({"bodies": {"a": {**base, "massless": True}}}).bodies["a"].is_massless
    b = Model.model_validate({"bodies": {"a": {**base, "mass": "0 kg", "inertia": [1, 1, 1]}}}).bodies["a"]
    assert b.is_massless and not b.inertia_matrix().any()
    for bad, msg in (({"mass": -1.0, "inertia": [1, 1, 1]}, "mass must be positive, or 0"),
                     ({"mass": 2.0, "massless": True}, "massless: true with mass 2"),
                     ({"mass": 2.0}, "inertia is required")):
        with pytest.raises(Exception, match=msg):
            Model.model_validate({"bodies": {"a": {**base, **bad}}})


def test_linear_outputs_of_a_link_are_consistent():
    """Condensed outputs: the link's velocity is j w times its position (through L and, for a force
    on the link itself, L_u), and with the force on the mass its acceleration j w times its
    velocity (through v_a' = L x_r'). (A light link's linearised acceleration is no reference: its
    net force is a small difference of large bushing forces.)"""
    from judder.analysis.linear import frf
    f = np.array([17.0, 60.0])
    jw = 2j * np.pi * f
    for on, z in (("link", 0.5), ("mass", 0.7)):
        d = series().model_dump(mode="json", exclude_none=True)
        d["bodies"]["link"] = {"massless": True, "com": [0, 0, 0.5]}
        d["sensors"]["l"]["quantities"] = ["pos", "vel", "acc"]
        d["inputs"] = {"f": {"dimension": "force"}}
        d["elements"]["push"] = {"type": "force", "body": on, "point": [0.01, 0, z], "direction": [0.3, 0.2, 1.0],
                                 "input": "f"}
        cm = compile_model(Model.model_validate(d))
        lin = linearize(cm, inputs=["f"], outputs=["l.pos_z", "l.vel_z", "l.acc_z", "l.pos_x", "l.vel_x", "l.acc_x"])
        H = frf(lin, f)[:, :, 0]
        for p, v, a in ((0, 1, 2), (3, 4, 5)):
            assert np.abs(H[:, v] / (jw * H[:, p]) - 1).max() < 1e-6
            if on == "mass":   # (the mass's own acceleration: 5.9e-4 at 17 Hz, the sensors' differences)
                assert np.abs(H[:, a] / (jw * H[:, v]) - 1).max() < 2e-3


def test_transfer_path_at_a_zero_mass_link_is_refused_naming_it():
    """A path's force on a zero-mass link accelerates nothing (the link passes it on, its velocity
    condensed out of the linear model): the analysis refuses a path on either side of the link by
    name, where it divided by the link's zero mass or reported a leak."""
    from judder.analysis.paths import transfer_paths
    d = series().model_dump(mode="json", exclude_none=True)
    d["inputs"] = {"f": {"dimension": "force"}}
    d["elements"]["push"] = {"type": "force", "body": "mass", "point": [0, 0, 0.7], "direction": [0, 0, 1],
                             "input": "f"}
    cm = compile_model(Model.model_validate(d))
    y = equilibrium(cm).y
    for path, out in (("b1", "l.pos_z"), ("b2", "m.acc_z")):
        with pytest.raises(ModelError, match=f"path '{path}' acts on the zero-mass link 'link'") as err:
            transfer_paths(cm, y, "f", out, [path], [20.0])
        assert err.value.field == "paths"
