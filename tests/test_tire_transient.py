"""Transient slip: first-order relaxation with time constant sigma/V, regular at standstill."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from judder.tire import _layout as L
from judder.tire import data_dir, default_tire_path, load_tir
from judder.tire.mf import evaluate, relaxation_lengths
from judder.tire.transient import SIGMA_MIN, slip_derivatives, steady_state, transient_forces


@pytest.mark.parametrize("name", ["PacejkaBook_Defaults.tir", "MagicFormula52_Paramerters.tir"])
def test_lateral_step_time_constant(name):
    P = load_tir(data_dir() / name)
    fz, V, alpha0 = P["FNOMIN"], 15.0, 0.03
    vsy = math.tan(alpha0) * V
    sx, sy = relaxation_lengths(P.p, fz, 0.0, 0.0)
    assert 0.05 < sy < 1.0 and 0.05 < sx < 1.0
    tau = sy / V

    def rhs(t, y):
        return slip_derivatives(P.p, y[0], y[1], fz, V, 0.0, vsy, 0.0, 0.0)

    t = np.array([0.5, 1.0, 2.0, 5.0]) * tau
    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], t_eval=t, rtol=1e-10, atol=1e-12)
    v_ss = steady_state(V, 0.0, vsy)[1]
    np.testing.assert_allclose(sol.y[1], v_ss * (1 - np.exp(-t / tau)), rtol=1e-6)
    assert abs(sol.y[0]).max() < 1e-12


def test_longitudinal_relaxation_and_steady_consistency():
    P = load_tir(default_tire_path())
    fz, V, kappa = 4000.0, 20.0, 0.05
    sx, _ = relaxation_lengths(P.p, fz, 0.0, 0.0)
    assert sx == pytest.approx(16 * 4000 / 400000)  # MF 6.1: Kxk / LONGITUDINAL_STIFFNESS
    u, dt = 0.0, 1e-5  # small explicit Euler loop
    for _ in range(int(round(sx / V / dt))):
        du, _dv = slip_derivatives(P.p, u, 0.0, fz, V, -kappa * V, 0.0, 0.0, 0.0)
        u += dt * du
    assert u == pytest.approx(kappa * (1 - math.exp(-1)), rel=1e-3)
    # at equilibrium the transient forces are the steady ones
    out = np.empty(L.N_OUT)
    transient_forces(P.p, kappa, math.tan(0.02), fz, 0.0, V, 0.0, np.nan, out)
    r = evaluate(P, fz, kappa=kappa, alpha=0.02, vx=V)
    assert out[L.O_FX] == pytest.approx(float(r["Fx"]), rel=1e-12)
    assert out[L.O_FY] == pytest.approx(float(r["Fy"]), rel=1e-12)


def test_standstill_is_regular_and_holds_force():
    P = load_tir(default_tire_path())
    du, dv = slip_derivatives(P.p, 0.01, -0.02, 4000.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert du == 0.0 and dv == 0.0  # nothing relaxes without rolling
    _, sy = relaxation_lengths(P.p, 4000.0, 0.0, 0.0)
    du, dv = slip_derivatives(P.p, 0.0, 0.0, 4000.0, 0.0, 0.0, 0.01, 0.0, 0.0)
    assert dv == pytest.approx(0.01 / sy)  # the state integrates the slip speed (a deflection)
    out = np.empty(L.N_OUT)
    transient_forces(P.p, 0.0, 0.01, 4000.0, 0.0, 0.0, 0.0, np.nan, out)
    by = -48000 / (1.3 * 4000)  # book file: Kya = -48000 N/rad, C = 1.3, D = 4000 N, E = 0, no shifts
    assert np.all(np.isfinite(out))
    assert out[L.O_FY] == pytest.approx(4000 * math.sin(1.3 * math.atan(by * math.atan(0.01))), rel=1e-9)
    # lifted wheel: sigma floored, still finite
    assert np.isfinite(slip_derivatives(P.p, 0.1, 0.1, 0.0, 10.0, 1.0, 1.0, 0.0, 0.0)).all()
    assert relaxation_lengths(P.p, 0.0, 0.0, 0.0)[0] < SIGMA_MIN
