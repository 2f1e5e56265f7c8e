"""Direct optimisation with a noisy evaluator in the loop: a smooth function plus deterministic noise
of 1e-6 (what a simulator converged to ~1e-6 gives). Finite-difference gradients at SLSQP's default
step are noise; the derivative-free optimiser must still find the minimum, inside the bounds."""

import math

import numpy as np
import pytest

from judder.doe.factors import Factor
from judder.doe.optimize import optimize, optimize_evaluator

FACTORS = [Factor("A", ["a"], 60, 70), Factor("B", ["b"], 0.9, 1.1)]


def _noise(*key) -> float:
    """Deterministic like a simulator's error: the same point gives the same value."""
    return np.random.default_rng(abs(hash(key)) % 2**32).uniform(-1.0, 1.0)


def _noisy(p):
    c = np.array([(p["a"] - 65.0) / 5.0, (p["b"] - 1.0) / 0.1])
    return {"y": 3.0 + (c[0] + 0.4) ** 2 + 2.0 * (c[1] - 0.3) ** 2 + 1e-6 * _noise(p["a"], p["b"])}


def test_noisy_evaluator_converges_inside_the_box():
    o = optimize_evaluator(_noisy, FACTORS, "y", n_starts=3, seed=0)
    assert np.allclose(o.coded, [-0.4, 0.3], atol=1e-2)
    assert o.natural == pytest.approx([63.0, 1.03], abs=0.05)
    assert o.value == pytest.approx(3.0, abs=1e-4)
    assert all(abs(x) <= 1.0 for s in o.starts for x in s["x"])
    # every start reaches the minimum, not just the best of them
    assert all(np.allclose(s["x"], [-0.4, 0.3], atol=1e-2) for s in o.starts)
    assert o.n_evaluations < 3 * 60


def test_sphere_constraint_and_bound_optimum_with_noise():
    def f(x):
        return float(x[0] + x[1]) + 1e-6 * _noise(*map(float, x))

    o = optimize(f, 2, region="sphere", radius=math.sqrt(2), n_starts=2, method="COBYQA", xtol=1e-4)
    assert np.allclose(o.coded, [-1.0, -1.0], atol=1e-3) and o.coded @ o.coded <= 2 * (1 + 1e-6)
    o = optimize(lambda x: -f(x), 2, n_starts=2, method="COBYQA", xtol=1e-4)  # optimum on the bounds
    assert np.allclose(o.coded, [1.0, 1.0], atol=1e-6)


def test_finite_difference_slsqp_is_lost_in_the_noise():
    """Why the direct path is derivative-free: SLSQP with its default step does not move off the
    starts on the same noisy function (this is what optimize_evaluator did before)."""
    o = optimize(lambda x: _noisy({"a": 65 + 5 * x[0], "b": 1 + 0.1 * x[1]})["y"], 2, n_starts=3,
                 method="SLSQP")
    assert not np.allclose(o.coded, [-0.4, 0.3], atol=1e-2)


def test_unknown_method_refused():
    from judder.errors import ModelError

    with pytest.raises(ModelError, match="method"):
        optimize(lambda x: 0.0, 1, method="BFGS")
