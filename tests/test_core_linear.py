"""Statics, linearisation, modes and FRFs against closed forms."""

import numpy as np
import pytest
from core_models import quarter_car
from scipy.linalg import eig

from judder.analysis.linear import frf, modes
from judder.errors import SimulationError
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.linearize import linearize
from judder.solve.simulate import simulate
from judder.solve.statics import equilibrium

G = 9.80665


def _mass_on_spring(m=12.5, k=3.7e4):
    return Model.model_validate({
        "bodies": {"m": {"mass": m, "inertia": [0.5, 0.6, 0.7], "com": [0, 0, 0]}},
        "elements": {"s": {"type": "spring_damper", "i": "ground", "j": "m", "point_i": [0, 0, 0.5],
                           "point_j": [0, 0, 0], "stiffness": k},
                     "guide": {"type": "joint", "kind": "translational", "i": "ground", "j": "m",
                               "position": [0, 0, 0], "stiffness": 1e9, "rot_stiffness": 1e8}}})


def test_mass_on_spring_eigenfrequency():
    m, k = 12.5, 3.7e4
    cm = compile_model(_mass_on_spring(m, k))
    st = equilibrium(cm)
    md = modes(linearize(cm, st.y), f_max=200)
    f = [x.frequency_hz for x in md if x.direction == "z"]
    assert len(f) == 1
    assert abs(f[0] / (np.sqrt(k / m) / (2 * np.pi)) - 1) < 1e-6
    assert md[0].body == "m"


def test_statics_against_hand_computed_deflections():
    ms, mu, ks, kt = 300.0, 40.0, 25000.0, 200000.0
    cm = compile_model(quarter_car(ms, mu, ks, 1500.0, kt))
    y = cm.y0.copy()
    y[2] += 0.05          # poor start: body 5 cm too high, wheel 3 cm too low
    y[13 + 2] -= 0.03
    st = equilibrium(cm, y)
    assert st.success
    zw = -(ms + mu) * G / kt
    zb = zw - ms * G / ks
    assert abs((st.y[2] - 0.6) - zb) < 1e-9
    assert abs((st.y[13 + 2] - 0.3) - zw) < 1e-9
    # simulating from the equilibrium stays there
    res = simulate(cm, t_end=0.2, step=1e-3, output_rate=100, y0=st.y)
    assert np.abs(res["b.pos_z"] - st.y[2]).max() < 1e-9


def test_quarter_car_eigenvalues_and_road_frf():
    ms, mu, ks, cs, kt, ct = 300.0, 40.0, 25000.0, 1500.0, 200000.0, 80.0
    cm = compile_model(quarter_car(ms, mu, ks, cs, kt, ct))
    st = equilibrium(cm)
    lin = linearize(cm, st.y, inputs=["road"], outputs=["b.pos_z", "b.acc_z", "w.pos_z"])
    M = np.diag([ms, mu])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    C = np.array([[cs, -cs], [-cs, cs + ct]])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = eig(A)[0]
    lam = np.sort_complex(lam[lam.imag > 0])
    md = [x for x in modes(lin, f_max=30)]
    got = np.sort_complex(np.array([x.eigenvalue for x in md]))
    assert len(got) == 2
    assert np.abs(got / lam - 1).max() < 1e-6
    assert [x.label for x in md] == ["body z", "wheel z"]
    f = np.linspace(0.2, 40, 300)
    H = frf(lin, f)
    for k, fk in enumerate(f):
        s = 2j * np.pi * fk
        x = np.linalg.solve(M * s ** 2 + C * s + K, np.array([0.0, kt]))   # road displacement input
        # (the road_spring has no road-velocity term, so only kt carries the input)
        assert abs(H[k, 0, 0] / x[0] - 1) < 1e-6
        assert abs(H[k, 1, 0] / (s ** 2 * x[0]) - 1) < 1e-6
        assert abs(H[k, 2, 0] / x[1] - 1) < 1e-6


def test_divergence_names_time_and_element():
    """A load that jumps to 1e300 N at t = 0.3 s makes the state non-finite: the run stops with a
    SimulationError giving the time and the element."""
    model = Model.model_validate({
        "gravity": [0, 0, 0],
        "bodies": {"m": {"mass": 1.0, "inertia": [1, 1, 1], "com": [0, 0, 0]}},
        "inputs": {"kick": {"dimension": "force", "signal": {"type": "step", "time": 0.3, "after": 1e300}}},
        "elements": {"spring": {"type": "spring_damper", "i": "ground", "j": "m", "point_i": [0, 0, 1.0],
                                "point_j": [0, 0, 0], "stiffness": 1e3},
                     "push": {"type": "force", "body": "m", "point": [0, 0, 0], "direction": [0, 0, 1],
                              "input": "kick"}}})
    cm = compile_model(model)
    with pytest.raises(SimulationError) as ei:
        simulate(cm, t_end=1.0, step=1e-2, output_rate=100)
    assert 0.29 <= ei.value.time <= 0.31
    assert ei.value.element == "push"


def test_statics_holds_the_inputs_at_their_start_values():
    """The relaxation integrates in time; a road step later in the input's signal (here the shipped
    quarter car's 10 mm step moved to 2 ms) must not reach the equilibrium at t = 0: the tyre free
    length puts the wheel centre at 0.30 m loaded on a road at height 0. Checked on the relaxation
    alone (no Gauss-Newton polish, which works at t = 0 and would hide it)."""
    from judder.model.examples import example_path
    from judder.model.load import load_model

    cm = compile_model(load_model(example_path("quarter_car"), {"inputs.road.signal.time": "2 ms"}))
    st = equilibrium(cm, max_iter=0)
    wheel = cm.body_names.index("wheel")
    assert abs(st.y[13 * wheel + 2] - 0.30) < 1e-4
    # with the step leaking in, the relaxation only moves away and keeps its start (1e-4 N left)
    assert st.residual_force < 1e-5                              # 3.2e-6 N measured
    assert equilibrium(cm).success
    # the input's own signal is left as it was: the step still comes
    u = np.empty(1)
    cm.code.eval_inputs(1.0, cm.M.sig_kind, cm.M.sig_par, cm.M.sig_tab, u)
    assert u[0] == pytest.approx(0.01)
