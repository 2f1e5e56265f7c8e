"""Magic Formula steady state against closed forms and properties; shipped files plausible."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from test_tire_reader import MINI  # noqa: E402  (hand-made coefficient set)

from judder.tire import _layout as L
from judder.tire import data_dir, default_tire_path, load_tir
from judder.tire.mf import MODE_STEADY, evaluate, mf_steady
from judder.tire.params import build_parameters
from judder.tire.tir import parse_tir_text


def mf(b, c, d, e, x):
    return d * np.sin(c * np.arctan(b * x - e * (b * x - np.arctan(b * x))))


@pytest.fixture(scope="module")
def simple():
    """Symmetric hand-made set: no shifts, no camber terms, load-dependent peak and stiffness."""
    t = MINI.replace("PDX1 = 1.1", "PDX1 = 1.1\nPEX1 = 0.3\nPDX2 = -0.1\nPKX2 = 0.5")
    t = t.replace("PDY1 = 0.9", "PDY1 = 0.9\nPEY1 = -0.5\nPDY2 = -0.05")
    return build_parameters(parse_tir_text(t))


@pytest.mark.parametrize("fz", [2500.0, 4000.0, 6000.0])
def test_pure_slip_equals_closed_form(simple, fz):
    fz0 = 4000.0
    dfz = (fz - fz0) / fz0
    k = np.linspace(-0.8, 0.8, 41)
    a = np.linspace(-0.4, 0.4, 41)
    dx = (1.1 - 0.1 * dfz) * fz
    kxk = fz * (20 + 0.5 * dfz)
    rx = evaluate(simple, fz, kappa=k, vx=20.0)
    np.testing.assert_allclose(rx["Fx"], mf(kxk / (1.6 * dx), 1.6, dx, 0.3, k), rtol=1e-9, atol=1e-6)
    dy = (0.9 - 0.05 * dfz) * fz
    kya = -15 * fz0 * math.sin(2 * math.atan(fz / (2 * fz0)))
    ry = evaluate(simple, fz, alpha=a, vx=20.0)
    np.testing.assert_allclose(ry["Fy"], mf(kya / (1.3 * dy), 1.3, dy, -0.5, a), rtol=1e-9, atol=1e-6)
    assert rx["Kxk"][0] == pytest.approx(kxk) and ry["Kya"][0] == pytest.approx(kya)


def test_symmetry(simple):
    a = np.linspace(0.001, 0.5, 30)
    rp, rn = evaluate(simple, 4000.0, alpha=a, vx=15.0), evaluate(simple, 4000.0, alpha=-a, vx=15.0)
    np.testing.assert_allclose(rn["Fy"], -rp["Fy"], rtol=1e-12)
    np.testing.assert_allclose(rn["Mz"], -rp["Mz"], rtol=1e-9, atol=1e-9)
    assert np.all(rp["Fy"] < 0) and np.all(rp["Mz"][:10] > 0)  # PKY1 < 0: ISO signs


@pytest.mark.parametrize("name", ["MagicFormula61_Paramerters.tir", "MagicFormula52_Paramerters.tir"])
def test_combined_reduces_to_pure_at_zero_other_slip(name):
    P = load_tir(data_dir() / name)
    off = P.replace(RBX1=0, RBX2=0, RBX3=0, RCX1=0, REX1=0, REX2=0, RHX1=0, RBY1=0, RBY2=0, RBY3=0,
                    RBY4=0, RCY1=0, REY1=0, REY2=0, RHY1=0, RHY2=0, RVY1=0, RVY2=0, RVY3=0, RVY4=0,
                    RVY5=0, RVY6=0)
    k = np.linspace(-0.5, 0.5, 51)
    a = np.linspace(-0.3, 0.3, 51)
    fz = P["FNOMIN"]
    np.testing.assert_allclose(evaluate(P, fz, kappa=k)["Fx"], evaluate(off, fz, kappa=k)["Fx"], rtol=1e-12)
    np.testing.assert_allclose(evaluate(P, fz, alpha=a)["Fy"], evaluate(off, fz, alpha=a)["Fy"], rtol=1e-12)
    # and the weighting does act when both slips are present
    c = evaluate(P, fz, kappa=0.1, alpha=0.1)
    assert abs(c["Fx"]) < 0.9 * abs(evaluate(off, fz, kappa=0.1, alpha=0.1)["Fx"])
    assert abs(c["Fy"]) < 0.9 * abs(evaluate(P, fz, alpha=0.1)["Fy"])


def test_slip_stiffness_is_bcd(simple):
    for fz in (3000.0, 5000.0):
        h = 1e-6
        rx = evaluate(simple, fz, kappa=np.array([-h, h]), vx=20.0)
        ry = evaluate(simple, fz, alpha=np.array([-h, h]), vx=20.0)
        dfz = (fz - 4000) / 4000
        dx = (1.1 - 0.1 * dfz) * fz
        bx = fz * (20 + 0.5 * dfz) / (1.6 * dx)
        assert (rx["Fx"][1] - rx["Fx"][0]) / (2 * h) == pytest.approx(bx * 1.6 * dx, rel=1e-6)
        kya = -15 * 4000 * math.sin(2 * math.atan(fz / 8000))
        assert (ry["Fy"][1] - ry["Fy"][0]) / (2 * h) == pytest.approx(kya, rel=1e-6)


def test_book_file_reference_values():
    """Hand-computed from PacejkaBook_Defaults.tir (Pacejka 2012 parameter values) at Fz = Fz0."""
    P = load_tir(default_tire_path())
    r = evaluate(P, 4000.0, vx=16.7, omega=16.7 / 0.3)
    assert r["Kxk"] == pytest.approx(16 * 4000)                                   # PKX1 Fz
    assert r["Kya"] == pytest.approx(-15 * 4000 * math.sin(2 * math.atan(0.5)))     # 4.E25
    assert r["Re"] == pytest.approx(0.3135 - 0.02 * (0.24 * math.atan(8) + 0.01))  # A7, Q_V1 = 0
    assert r["Rl"] == pytest.approx(0.3135 - 4000 / 200000)                        # Q_FZ2 = 0: linear
    assert r["My"] == pytest.approx(-0.3135 * 4000 * (0.01 + 0.0004 + 4e-5))        # A48 at V = V0
    pk = evaluate(P, 4000.0, kappa=np.linspace(0, 0.5, 2001))["Fx"].max()
    assert pk == pytest.approx(4000.0, rel=1e-5)                                  # D = PDX1 Fz


def test_low_speed_finite_and_continuous():
    P = load_tir(data_dir() / "MagicFormula61_Paramerters.tir")
    vx = np.array([0.0, 1e-12, -1e-9, 1e-3, 0.5, -0.5, 0.999, 1.001, 5.0])
    r = evaluate(P, 6000.0, kappa=0.1, alpha=0.1, gamma=0.02, vx=vx)
    for k in ("Fx", "Fy", "Mx", "My", "Mz", "Re", "Rl"):
        assert np.all(np.isfinite(r[k])), k
    assert abs(r["Fx"][0]) < 1e-6 and abs(r["Fx"][1] - r["Fx"][0]) < 1e-6
    assert abs(r["Fx"][6] - r["Fx"][7]) < 0.01 * abs(r["Fx"][8])  # no jump at VXLOW
    r0 = evaluate(P, 0.0, kappa=0.2, alpha=0.2, vx=10.0)  # lifted wheel
    assert all(abs(r0[k]) < 1e-9 for k in ("Fx", "Fy", "Mz", "Mx"))


def test_limits_saturate_inputs():
    P = load_tir(data_dir() / "MagicFormula61_Paramerters.tir")
    a, b = evaluate(P, 5000.0, alpha=2.0), evaluate(P, 5000.0, alpha=P["ALPMAX"])
    assert a["Fy"] == b["Fy"]
    assert evaluate(P, 30000.0)["Fx"] == evaluate(P, P["FZMAX"])["Fx"]
    assert evaluate(P.with_limits(False), 5000.0, alpha=2.0)["Fy"] != a["Fy"]
    hi = evaluate(P, 5000.0, kappa=0.1, pressure=P["PRESMAX"])["Fx"]
    assert evaluate(P, 5000.0, kappa=0.1, pressure=1e7)["Fx"] == hi


def test_pressure_terms_only_for_mf6():
    p61 = load_tir(data_dir() / "MagicFormula61_Paramerters.tir")
    p52 = load_tir(data_dir() / "MagicFormula52_Paramerters.tir")
    f = lambda P, pr: evaluate(P, 5000.0, kappa=0.08, alpha=0.05, pressure=pr)  # noqa: E731
    assert abs(f(p61, 220000)["Fx"] - f(p61, 300000)["Fx"]) > 50
    assert f(p52, 220000)["Fx"] == f(p52, 300000)["Fx"]


def test_mf62_loaded_radius():
    p61 = load_tir(data_dir() / "MagicFormula61_Paramerters.tir")
    p62 = load_tir(data_dir() / "MagicFormula62_Paramerters.tir")
    r61, r62 = evaluate(p61, 6000.0, vx=20.0), evaluate(p62, 6000.0, vx=20.0)
    assert r62["Rl"] == pytest.approx(r61["Rl"], abs=1e-5)  # same coefficients, no camber/Fy
    assert r62["Rl"] < p62["UNLOADED_RADIUS"] - 0.01
    assert evaluate(p62, 6000.0, gamma=0.08, vx=20.0)["Rl"] != pytest.approx(r62["Rl"], abs=1e-5)


@pytest.mark.parametrize("name", ["MagicFormula52_Paramerters.tir", "MagicFormula61_Paramerters.tir",
                                  "MagicFormula62_Paramerters.tir", "PacejkaBook_Defaults.tir"])
def test_shipped_files_plausible(name):
    P = load_tir(data_dir() / name)
    fz = P["FNOMIN"]
    k = np.linspace(0, 0.6, 601)
    a = np.linspace(0, 0.5, 501)
    fx = evaluate(P, fz, kappa=k, vx=P["LONGVL"])["Fx"]
    fy = evaluate(P, fz, alpha=a, vx=P["LONGVL"])["Fy"]
    assert 0.8 < fx.max() / fz < 1.35 and 0.04 < k[np.argmax(fx)] < 0.25
    assert 0.8 < np.abs(fy).max() / fz < 1.35 and 0.03 < a[np.argmax(np.abs(fy))] < 0.4


@njit(cache=True)
def _from_compiled_code(p):
    out = np.empty(L.N_OUT)
    mf_steady(p, 4000.0, 0.05, 0.02, 0.0, 20.0, 0.0, np.nan, MODE_STEADY, out)
    return out[L.O_FX], out[L.O_FY]


def test_kernel_callable_from_njit():
    P = load_tir(default_tire_path())
    fx, fy = _from_compiled_code(P.p)
    r = evaluate(P, 4000.0, kappa=0.05, alpha=0.02, vx=20.0)
    assert fx == r["Fx"] and fy == r["Fy"]
    bad = P.p.copy()
    bad[L._LAYOUT_HASH] += 1
    with pytest.raises(ValueError, match="layout"):
        _from_compiled_code(bad)
