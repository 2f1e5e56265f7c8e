"""Bouc-Wen bushing (paper J Eq. 2-3): energy, linear limit, robustness, SDOF oscillator vs Radau."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from judder.elements.bushing_nonlinear import NonlinearBushingSpec
from judder.model.schema import Model
from judder.rigs.bushing import sine_test

BW = dict(k=4e5, alpha=0.25, beta=6e5, gamma=2e5, n=2.0)     # z_u = (1/8e5)^(1/2) = 1.12 mm


def _spec(bw, d="x", **extra):
    return NonlinearBushingSpec.model_validate({
        "type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0],
        "directions": {d: {"bouc_wen": bw}}, **extra})


@pytest.mark.parametrize("n,gamma", [(1.0, 2e2), (2.0, -3e5), (3.0, 1e8)])
def test_loop_area_equals_dissipation_from_z_equation(n, gamma):
    beta = {1.0: 1e3, 2.0: 6e5, 3.0: 5e8}[n]
    bw = dict(k=4e5, alpha=0.25, A=1.0, beta=beta, gamma=gamma, n=n)
    r = sine_test(_spec(bw), "x", 2e-3, 5.0, samples=4000)
    # independent: P = (1-a) k z x' = d/dt[(1-a) k z^2 / (2A)]
    #                                + (1-a) k/A (beta |x'| |z|^(n+1) + gamma x' z |z|^n)
    z = r.states[0]
    w = 2 * math.pi * r.frequency
    xd = r.amplitude * w * np.cos(w * r.t)
    az = np.abs(z)
    c_h = (1 - bw["alpha"]) * bw["k"] / bw["A"]
    diss = c_h * (beta * np.abs(xd) * az ** (n + 1) + gamma * xd * z * az ** n)
    e_z = float(np.sum(diss) * (r.t[1] - r.t[0]))
    # loop area by the shoelace formula on the (x, force) polygon
    x, f = r.x, r.force
    area = 0.5 * abs(float(np.sum(x * np.roll(f, -1) - np.roll(x, -1) * f)))
    assert r.energy > 0
    assert area == pytest.approx(e_z, rel=2e-3)
    assert r.energy == pytest.approx(e_z, rel=2e-3)


def test_alpha_one_is_a_linear_spring():
    r = sine_test(_spec(dict(BW, alpha=1.0)), "x", 1e-3, 10.0, offset=0.5e-3)
    np.testing.assert_allclose(r.force, BW["k"] * r.x, rtol=1e-12, atol=1e-9)
    assert abs(r.K) == pytest.approx(BW["k"], rel=1e-9)
    assert abs(r.energy) < 1e-9


@pytest.mark.parametrize("n", [0.5, 1.0, 3.0])
def test_z_stays_bounded_through_velocity_reversals(n):
    bw = dict(k=4e5, alpha=0.1, beta=1e3 ** n * 0.6, gamma=1e3 ** n * 0.4, n=n)   # z_u = 1 mm
    r = sine_test(_spec(bw, "ry"), "ry", 5e-3, 2.0, cycles=2, samples=500)
    z = r.states[0]
    assert np.all(np.isfinite(z)) and np.all(np.isfinite(r.force))
    assert np.max(np.abs(z)) <= 1e-3 * (1 + 1e-6)
    assert np.max(np.abs(z)) > 0.9e-3          # saturates at 5 z_u amplitude


def test_invalid_parameters_rejected():
    with pytest.raises(ValueError, match="gamma"):
        _spec(dict(BW, gamma=2 * BW["beta"]))
    with pytest.raises(ValueError, match="alpha"):
        _spec(dict(BW, alpha=1.5))


def test_sdof_oscillator_matches_radau_reference():
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import simulate
    m, c, v0 = 2.0, 20.0, 0.4
    bw = dict(k=2e4, alpha=0.3, A=1.0, beta=3e5, gamma=1e5, n=2.0)    # z_u = 1.6 mm, amplitude ~ 4 mm
    model = Model.model_validate({
        "name": "bw_sdof", "gravity": [0, 0, 0],
        "bodies": {"mass": {"mass": m, "inertia": [0.01, 0.01, 0.01], "com": [0.1, 0, 0],
                            "velocity": [v0, 0, 0]}},
        "elements": {"bush": {
            "type": "nonlinear_bushing", "i": "ground", "j": "mass", "position": [0.1, 0, 0],
            "stiffness": [0, 1e5, 1e5], "rot_stiffness": [1e3, 1e3, 1e3], "damping": [c, 0, 0],
            "directions": {"x": {"bouc_wen": bw}}}},
        "sensors": {"bush": {"type": "element", "element": "bush"}},
    })
    cm = compile_model(model)
    res = simulate(cm, t_end=0.6, step=2e-5, output_rate=500, method="bdf2", store_states=True)
    ix = cm.state_names.index("bush.z_x")

    def rhs(t, s):   # m x'' + c x' + Phi(x, z) = 0 (paper J Eq. 1-3), written independently
        x, v, z = s
        phi = bw["alpha"] * bw["k"] * x + (1 - bw["alpha"]) * bw["k"] * z
        n = bw["n"]
        zd = bw["A"] * v - bw["beta"] * abs(v) * abs(z) ** (n - 1) * z - bw["gamma"] * v * abs(z) ** n
        return [v, (-c * v - phi) / m, zd]
    ref = solve_ivp(rhs, (0, 0.6), [0.0, v0, 0.0], method="Radau", t_eval=res.t, rtol=1e-11, atol=1e-14)
    x_j = res["bush.dx"]
    z_j = res[f"state.{cm.state_names[ix]}"]
    scale = np.max(np.abs(ref.y[0]))
    assert scale > 2e-3
    assert np.max(np.abs(x_j - ref.y[0])) < 2e-3 * scale
    assert np.max(np.abs(z_j - ref.y[2])) < 2e-3 * scale
    # hysteresis has taken energy out: the amplitude decays faster than the viscous damper alone
    assert np.max(np.abs(ref.y[0][res.t > 0.4])) < 0.5 * scale
