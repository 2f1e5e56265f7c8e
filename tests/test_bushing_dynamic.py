"""Frequency-dependent bushing (paper J Eq. 7) on the rig at the Table 1 plan; combined laws; hardness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judder.elements.bushing_nonlinear import NonlinearBushingSpec
from judder.materials import hardness_stiffness_factor
from judder.rigs.bushing import TABLE1_AMPLITUDES, TABLE1_FREQUENCIES, sine_test, table1_plan

DYN = {"a0": "800 N/mm", "a1": "2.4 N*s/mm", "b0": 1.0, "b1": "1.5 ms"}   # 0.8 -> 1.6 kN/mm


def _spec(directions, **extra):
    return NonlinearBushingSpec.model_validate({
        "type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0],
        "directions": directions, **extra})


def _K(f, a0=8e5, a1=2400.0, b0=1.0, b1=1.5e-3):
    s = 2j * math.pi * f
    return (a0 + a1 * s) / (b0 + b1 * s)


@pytest.mark.parametrize("f", TABLE1_FREQUENCIES)
def test_steady_state_force_amplitude_and_phase_equal_K_of_jw(f):
    r = sine_test(_spec({"z": {"dynamic": DYN}}), "z", 1e-3, f)
    K = _K(f)
    assert abs(r.K) == pytest.approx(abs(K), rel=1e-3)
    assert r.loss_angle == pytest.approx(np.angle(K), abs=1e-3)
    # the whole steady-state history is the harmonic response, not just its fundamental
    w = 2 * math.pi * f
    expect = (K * 1e-3 * np.exp(1j * w * r.t)).imag
    assert np.max(np.abs(r.force - expect)) < 1e-3 * abs(K) * 1e-3


def test_table1_plan_is_amplitude_independent_for_linear_K_and_rotations_work():
    rows = table1_plan(_spec({"rx": {"dynamic": {"a0": 300.0, "a1": 1.2, "b0": 2.0, "b1": 0.004}}}),
                       "rx", amplitudes=(0.01, 0.02))
    assert len(rows) == 2 * len(TABLE1_FREQUENCIES)
    for r in rows:
        K = _K(r["frequency"], 300.0, 1.2, 2.0, 0.004)
        assert r["stiffness"] == pytest.approx(abs(K), rel=1e-3)
        assert r["loss_angle"] == pytest.approx(np.angle(K), abs=1e-3)
        # energy per cycle of a linear viscoelastic element: pi X^2 Im K
        assert r["energy"] == pytest.approx(math.pi * r["amplitude"] ** 2 * K.imag, rel=1e-3)
    assert TABLE1_AMPLITUDES == (1e-4, 1e-3, 2e-3)


def test_combined_laws_superpose_in_one_direction():
    curve = {"x": ["-2 mm", "0 mm", "1 mm", "2 mm"], "f": ["-1.5 kN", "0 kN", "0.6 kN", "1.6 kN"]}
    bw = dict(k=3e5, alpha=0.4, beta=6e5, gamma=2e5, n=2.0)
    parts = [{"curve": curve}, {"bouc_wen": bw}, {"dynamic": DYN}]
    both = _spec({"y": {"curve": curve, "bouc_wen": bw, "dynamic": DYN}}, damping=[0, 50.0, 0])
    r = sine_test(both, "y", 1.5e-3, 20.0, offset=0.2e-3, settle=8)
    total = np.zeros_like(r.force)
    for p in parts:
        total += sine_test(_spec({"y": p}), "y", 1.5e-3, 20.0, offset=0.2e-3, settle=8).force
    w = 2 * math.pi * 20.0
    total += 50.0 * 1.5e-3 * w * np.cos(w * r.t)
    np.testing.assert_allclose(r.force, total, rtol=0, atol=1e-6 * np.max(np.abs(total)))


def test_hardness_multiplies_stiffness_and_damping():
    d = {"x": {"dynamic": DYN, "curve": {"x": [-1e-3, 0, 1e-3], "f": [-500, 0, 700]}}}
    base = sine_test(_spec(d, damping=[30.0, 0, 0]), "x", 0.5e-3, 30.0)
    hard = sine_test(_spec(d, damping=[30.0, 0, 0], hardness=70, reference_hardness=60), "x", 0.5e-3, 30.0)
    fac = hardness_stiffness_factor(70, 60)
    assert fac > 1.2
    np.testing.assert_allclose(hard.force, fac * base.force, rtol=1e-7, atol=1e-9)
    with pytest.raises(ValueError, match="together"):
        _spec(d, hardness=70)


def test_preload_finds_mean_deflection():
    s = _spec({"x": {"dynamic": DYN}})
    r = sine_test(s, "x", 0.1e-3, 10.0, preload=400.0)
    assert r.offset == pytest.approx(400.0 / 8e5, rel=1e-6)      # static stiffness a0/b0
    assert r.mean_force == pytest.approx(400.0, rel=1e-4)
