"""Optimisation on fitted surfaces and with a callable in the loop."""

import math

import numpy as np
import pytest

from judder.doe.designs import central_composite
from judder.doe.factors import Factor
from judder.doe.optimize import optimize, optimize_evaluator, optimize_surface
from judder.doe.rsm import ResponseSurface


def _fit(f, k=2):
    d = central_composite(k, alpha="rotatable", center=1)
    return ResponseSurface("quadratic").fit(d.coded, [f(x) for x in d.coded])


def test_interior_minimum_and_bound_maximum():
    rs = _fit(lambda x: (x[0] - 0.3) ** 2 + 2 * (x[1] + 0.5) ** 2 + 1)
    o = optimize_surface(rs, "minimize", n_starts=5, seed=1)
    assert np.allclose(o.coded, [0.3, -0.5], atol=1e-5) and o.value == pytest.approx(1.0, abs=1e-8)
    o = optimize_surface(rs, "maximize", n_starts=5, seed=1)
    assert np.allclose(o.coded, [-1, 1]) and o.value == pytest.approx(1.69 + 4.5 + 1)


def test_sphere_region():
    rs = _fit(lambda x: x[0] + x[1])
    o = optimize_surface(rs, "minimize", region="sphere", radius=math.sqrt(2), n_starts=4)
    assert np.allclose(o.coded, [-1, -1], atol=1e-5)
    assert o.value == pytest.approx(-2.0, abs=1e-6)


def test_natural_units_and_direct_optimisation():
    fs = [Factor("A", ["a"], 60, 70), Factor("B", ["b"], 0.9, 1.1)]

    def evaluator(p):
        return {"y": (p["a"] - 63.0) ** 2 + 100 * (p["b"] - 1.05) ** 2}

    o = optimize_evaluator(evaluator, fs, "y", n_starts=2)
    assert o.natural == pytest.approx([63.0, 1.05], abs=1e-3)
    assert o.parameters["a"] == pytest.approx(63.0, abs=1e-3)
    # generic interface: the same optimiser on any coded function
    o2 = optimize(lambda x: float(np.sum((x - 0.2) ** 2)), 3, n_starts=3)
    assert np.allclose(o2.coded, 0.2, atol=1e-5)


def test_paper_j_eq16_optimum_in_the_box():
    from judder.doe.testfunctions import eq16

    d = central_composite(4, alpha="orthogonal", center=1)
    rs = ResponseSurface("quadratic").fit(d.coded, [eq16(*x) for x in d.coded])
    o = optimize_surface(rs, "minimize", n_starts=12, seed=0)
    # the box optimum of Eq. 16 lies below paper J's Table 7 point (DV3 +0.2, DV4 -1, others 0)
    assert o.value <= eq16(0, 0.2, -1, 0) + 1e-6
    assert rs.predict(o.coded[None, :])[0] == pytest.approx(o.value)
    assert np.all(np.abs(o.coded) <= 1 + 1e-9)
