"""Hydraulic chamber and cylinder: an element spanning several bodies and states shared between
elements. The compiled Jacobian (pattern, grouped and coloured differences) against a dense one, the
structured Newton solve against a dense solve, and closed forms: the hydraulic-stiffness frequency,
the leakage and orifice time constants, and the energy of a sealed chamber."""

from __future__ import annotations

import hydraulic_models as hm
import numpy as np
import pytest

from judder.errors import ModelError
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.linearize import linearize
from judder.solve.simulate import newton_workspace, simulate


def dense_jacobian(cm, y, t=0.0):
    """Central differences of cm.f, column by column (step 1e-6 of the state's typical size)."""
    J = np.empty((cm.n, cm.n))
    for j in range(cm.n):
        h = 1e-6 * max(abs(y[j]), cm.typ[j])
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        J[:, j] = (cm.f(t, yp) - cm.f(t, ym)) / (2 * h)
    return J


def _hydraulic_index(cm):
    return [k for k, s in enumerate(cm.state_names) if s.endswith(".pressure")]


@pytest.mark.parametrize("at", ["loaded", "near_zero_pressure"])
@pytest.mark.parametrize("mode", ["auto", "grouped", "coloured"])
def test_jacobian_of_shared_chamber_equals_dense_one(mode, at):
    """Fails with the pattern or the grouped differences of i/j only (the chamber's row then misses
    the bodies of its cylinders, the cylinders' rows the pressure), and near zero pressure with the
    finite-difference step of a length (1.5e-8 Pa: pressure columns wrong by ~80 %)."""
    cm = compile_model(hm.shared_chamber(), jacobian=mode)
    ch = next(e for e in cm.elements if e.name == "ch")
    assert sorted(b for b in ch.bodies if b < cm.nb) == [0, 1, 2]     # a, b, c through both cylinders
    assert (len(cm.JG[3]) > 1) == (mode != "coloured")
    y = cm.y0.copy()
    if at == "near_zero_pressure":
        y[_hydraulic_index(cm)] = [1e-3, -2e-3]
    J = cm.jacobian(0.0, y)
    Jd = dense_jacobian(cm, y)
    Js, Jds = J * cm.typ, Jd * cm.typ                 # columns in their typical magnitudes
    rowmax = np.abs(Jds).max(axis=1, keepdims=True)
    nz = np.abs(Jds) > 1e-10 * rowmax
    assert not np.any(nz & ~cm.pattern), "the pattern misses non-zeros of the dense Jacobian"
    # relative 1e-5; entries below 1e-3 of their row's largest judged against that (the forward
    # difference's round-off, as for any element)
    err = np.abs(Js - Jds) / np.maximum(np.abs(Jds), 1e-3 * rowmax)
    assert err[nz].max() < 1e-5
    # the hydraulic couplings themselves: pressure rows and pressure columns, each entry relative
    hp = _hydraulic_index(cm)
    sel = np.zeros_like(nz)
    sel[hp, :] = True
    sel[:, hp] = True
    sel &= np.abs(Jds) > 1e-6 * rowmax
    assert sel.sum() > 40
    assert (np.abs(J - Jd)[sel] / np.abs(Jd[sel])).max() < 1e-5


def test_structured_newton_solve_equals_dense_solve():
    """The Schur solve with a chamber spanning four bodies and two chambers reading each other's
    pressure (one block of two states) gives the dense solution of (I - beta J) d = r."""
    cm = compile_model(hm.shared_chamber())
    assert [(b.states.stop - b.states.start, sorted(b.bodies)) for b in cm.state_blocks] == [(2, [0, 1, 2, 3])]
    J = cm.jacobian(0.0, cm.y0)
    NW = newton_workspace(cm)
    rng = np.random.default_rng(3)
    for beta in (1e-4, 3e-3):
        assert cm.code.schur_factor(J, beta, cm.nb, NW)
        G = np.eye(cm.n) - beta * J
        r = rng.standard_normal(cm.n) * cm.typ
        d = r.copy()
        cm.code.schur_solve(d, cm.nb, NW)
        ref = np.linalg.solve(G, r)
        assert np.allclose(d, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def test_state_declarations():
    cm = compile_model(hm.shared_chamber())
    k = cm.state_index("ch.pressure")
    assert cm.state_units[k] == "Pa" and cm.typ[k] == 1e6 and cm.sc[k] == pytest.approx(1e-2)
    assert cm.y0[k] == 3e6 and cm.y0[cm.state_index("ch2.pressure")] == 1.5e6
    cyl2 = next(e for e in cm.elements if e.name == "cyl2")
    assert cyl2.reads == (k, cm.state_index("ch2.pressure"))


def _hydraulic_frequency(m):
    return np.sqrt(hm.A ** 2 * hm.B / (hm.V * m)) / (2 * np.pi)


def test_sealed_chamber_frequency_from_linearisation():
    from judder.analysis.linear import modes
    m = 50.0
    cm = compile_model(hm.mass_on_cylinder(m, v0=0.0))
    ms = modes(linearize(cm))
    assert len(ms) == 1
    assert ms[0].frequency_hz == pytest.approx(_hydraulic_frequency(m), rel=1e-6)
    assert ms[0].direction == "z" and abs(ms[0].damping_ratio) < 1e-6


def test_sealed_chamber_frequency_from_simulation():
    m = 50.0
    f0 = _hydraulic_frequency(m)                      # 46.5 Hz
    r = simulate(hm.mass_on_cylinder(m), t_end=0.2, step=2e-5, output_rate=50000)
    x = r.channels["cyl.length"] - 0.5
    # period from the upward zero crossings (interpolated)
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    tc = r.t[up] - x[up] * (r.t[up + 1] - r.t[up]) / (x[up + 1] - x[up])
    f_sim = (len(tc) - 1) / (tc[-1] - tc[0])
    assert f_sim == pytest.approx(f0, rel=1e-3)
    # amplitude v0 / omega, pressure k x / A
    w = 2 * np.pi * f0
    assert np.max(x) == pytest.approx(0.1 / w, rel=2e-3)
    assert np.max(r.channels["ch.pressure"]) == pytest.approx(hm.A * hm.B / hm.V * 0.1 / w, rel=3e-3)


def test_leakage_time_constant():
    G, p0, pt = 1e-12, 5e6, 1e5
    tau = hm.V / (hm.B * G)                            # 0.15 s
    model = hm.leaking_chamber(G, p0)
    r = simulate(model, t_end=0.3, step=2e-4, output_rate=500)
    p = r.channels["ch.pressure"]
    assert np.allclose(p, pt + (p0 - pt) * np.exp(-r.t / tau), rtol=2e-4)
    lam = np.linalg.eigvals(linearize(compile_model(model)).A)
    assert np.min(lam.real) == pytest.approx(-1.0 / tau, rel=1e-6)


def test_orifice_between_chambers_conserves_oil():
    """Two chambers joined by an orifice: the pressure difference decays at G (B1/V1 + B2/V2) and
    V1 p1 / B1 + V2 p2 / B2 (the oil compressed) stays."""
    B1, V1, B2, V2, G = 1.2e9, 1.8e-4, 0.8e9, 0.6e-4, 3e-12
    model = Model.model_validate({
        "gravity": [0, 0, 0], "bodies": {"m": hm.body(1.0, (0, 0, 0))},
        "elements": {"c1": {"type": "hydraulic_chamber", "volume": V1, "bulk_modulus": B1, "pressure": "4 MPa",
                            "orifices": {"c2": G}},
                     "c2": {"type": "hydraulic_chamber", "volume": V2, "bulk_modulus": B2, "pressure": "1 MPa"}},
        "sensors": {"c1": {"type": "element", "element": "c1"}, "c2": {"type": "element", "element": "c2"}}})
    r = simulate(model, t_end=0.05, step=5e-5, output_rate=1000)
    p1, p2 = r.channels["c1.pressure"], r.channels["c2.pressure"]
    rate = G * (B1 / V1 + B2 / V2)
    assert np.allclose(p1 - p2, 3e6 * np.exp(-rate * r.t), rtol=1e-3, atol=1e-4 * 3e6)
    oil = V1 * p1 / B1 + V2 * p2 / B2
    assert np.allclose(oil, oil[0], rtol=1e-10)


def _energy(r, m):
    v = r.channels["m.vel_z"]
    p = r.channels["ch.pressure"]
    Vol = r.channels["ch.volume"]
    x = p / hm.B
    return 0.5 * m * v ** 2 + hm.B * Vol * np.expm1(x) - hm.B * Vol * x


def test_sealed_chamber_energy_drift_shrinks_with_step():
    m = 50.0
    drift = []
    for h in (1e-4, 5e-5, 2.5e-5):
        r = simulate(hm.mass_on_cylinder(m, v0=0.3), t_end=0.1, step=h, output_rate=1000)
        E = _energy(r, m)
        drift.append(abs(E[-1] - E[0]) / E[0])
    assert drift[0] < 1e-2
    # BDF2 dissipates about (omega h)^3 per period: halving the step divides the drift by ~8
    assert drift[1] < drift[0] / 4 and drift[2] < drift[1] / 4


def test_bad_references_are_model_errors():
    bad = hm.shared_chamber().model_dump()
    bad["elements"]["cyl1"]["chamber"] = "nope"
    with pytest.raises(ModelError, match="cyl1.*|unknown element 'nope'") as exc:
        compile_model(Model.model_validate(bad))
    assert exc.value.field == "elements.cyl1"
    bad = hm.shared_chamber().model_dump()
    bad["elements"]["cyl1"]["chamber"] = "spring"
    with pytest.raises(ModelError, match="has the states"):
        compile_model(Model.model_validate(bad))
    bad = hm.shared_chamber().model_dump()
    bad["elements"]["ch2"]["orifices"] = {"ch": 1e-12}
    with pytest.raises(ModelError, match="given on both chambers"):
        compile_model(Model.model_validate(bad))
    with pytest.raises(Exception, match="expected a quantity in m\\^3"):
        Model.model_validate({"bodies": {}, "elements": {"c": {"type": "hydraulic_chamber", "volume": "3 kg",
                                                                "bulk_modulus": 1e9}}})
