"""Identification: Bouc-Wen from a noisy rig loop, K(s) from a noisy Table 1 plan; CSV, report, plot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judder.elements.bushing_nonlinear import NonlinearBushingSpec
from judder.elements.identify import (
    K_first_order,
    fit_bouc_wen,
    fit_bouc_wen_csv,
    fit_dynamic_stiffness,
    fit_dynamic_stiffness_csv,
    plot_fit,
)
from judder.rigs.bushing import sine_test, table1_plan, write_plan_csv

TRUE_BW = dict(k=5e5, alpha=0.3, beta=6e5, gamma=2e5, n=2.0)          # z_u = 1.118 mm
TRUE_K = dict(a0=1e6, a1=3000.0, b0=1.0, b1=0.002)


def _spec(d):
    return NonlinearBushingSpec.model_validate({
        "type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0], "directions": d})


def _z_u(p):
    return (p.get("A", 1.0) / (p["beta"] + p["gamma"])) ** (1 / p["n"])


def test_bouc_wen_recovered_from_noisy_loop_csv(tmp_path):
    r = sine_test(_spec({"y": {"bouc_wen": TRUE_BW}}), "y", 3e-3, 1.0, samples=300)
    rng = np.random.default_rng(7)
    sigma = 0.01 * np.max(np.abs(r.force))            # 1 % of peak force, white
    f = r.force + sigma * rng.standard_normal(r.force.size)
    p = tmp_path / "loop.csv"
    rows = "".join(f"{a * 1e3:.9g},{b * 1e-3:.9g}\n" for a, b in zip(r.x, f, strict=True))
    p.write_text("displacement [mm],force [kN]\n" + rows)
    rep = fit_bouc_wen_csv(p)
    q = rep.params
    assert q["A"] == 1.0
    assert q["k"] == pytest.approx(TRUE_BW["k"], rel=0.02)
    assert q["alpha"] == pytest.approx(TRUE_BW["alpha"], rel=0.03)
    assert q["n"] == pytest.approx(TRUE_BW["n"], rel=0.06)
    # beta and gamma individually trade off against n; the yield deflection and their ratio do not
    assert _z_u(q) == pytest.approx(_z_u(TRUE_BW), rel=0.02)
    assert q["gamma"] / q["beta"] == pytest.approx(TRUE_BW["gamma"] / TRUE_BW["beta"], abs=0.05)
    assert rep.rms["force"] < 1.15 * sigma and rep.r2["force"] > 0.999
    out = tmp_path / "bw_fit.png"
    plot_fit(rep, out)
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert "R^2" in rep.text()


def test_bouc_wen_exact_data_exact_parameters():
    r = sine_test(_spec({"x": {"bouc_wen": dict(TRUE_BW, n=1.0, beta=700.0, gamma=-300.0)}}), "x", 4e-3,
                  1.0, samples=300)
    q = fit_bouc_wen(r.x, r.force).params
    for key, v in dict(TRUE_BW, n=1.0, beta=700.0, gamma=-300.0).items():
        assert q[key] == pytest.approx(v, rel=2e-3), key


def test_dynamic_stiffness_recovered_from_noisy_table1_plan(tmp_path):
    rows = table1_plan(_spec({"x": {"dynamic": TRUE_K}}), "x", amplitudes=(1e-3, 2e-3))
    rng = np.random.default_rng(3)
    for r in rows:   # 0.5 % stiffness noise, 0.1 deg loss-angle noise
        r["stiffness"] *= 1 + 0.005 * rng.standard_normal()
        r["loss_angle"] += math.radians(0.1) * rng.standard_normal()
    p = tmp_path / "dyn.csv"
    write_plan_csv(rows, p)
    rep = fit_dynamic_stiffness_csv(p, amplitude=1e-3)
    q = rep.params
    assert len(rep.data["frequency"]) == 6
    assert q["a0"] == pytest.approx(TRUE_K["a0"], rel=0.01)
    assert q["a1"] == pytest.approx(TRUE_K["a1"], rel=0.10)
    assert q["b1"] == pytest.approx(TRUE_K["b1"], rel=0.10)
    fr = np.linspace(1, 50, 50)
    Kt = K_first_order(fr, **TRUE_K)
    Kf = K_first_order(fr, **q)
    assert np.max(np.abs(Kf / Kt - 1)) < 0.01               # the curve over the band within 1 %
    assert rep.rms["loss_angle"] < math.radians(0.3)     # log|K| and phase weighted alike
    plot_fit(rep, tmp_path / "k_fit.png")
    assert (tmp_path / "k_fit.png").stat().st_size > 1000


def test_dynamic_stiffness_exact_data_exact_parameters():
    fr = np.array([1, 10, 20, 30, 40, 50.0])
    K = K_first_order(fr, **TRUE_K)
    q = fit_dynamic_stiffness(fr, np.abs(K), np.angle(K)).params
    for key, v in TRUE_K.items():
        assert q[key] == pytest.approx(v, rel=1e-6), key
