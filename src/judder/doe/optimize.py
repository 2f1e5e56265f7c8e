"""Optimisation of a fitted response surface or of any callable, with seeded multi-start.

The region is the coded box [-1, 1]^k (the factor ranges) or, optionally, the sphere of radius
alpha that a CCD explores. Both objectives share one interface: a function of the coded vector.

A fitted surface is smooth and has an exact gradient: SLSQP. The simulator in the loop is not: a run
converged to about 1e-6 changes by that much between neighbouring points, so a finite-difference
gradient with SLSQP's default step (~1.5e-8) is solver noise (the optimiser stops where it started).
Direct optimisation therefore uses COBYQA (scipy's derivative-free trust-region method, bounds and
the sphere as a constraint), stopping at a trust radius ``xtol`` in coded units that is well above
the noise's reach (noise 1e-6 on a curvature of order 1 blurs the optimum by about 1e-3).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from judder.errors import ModelError


@dataclass
class Optimum:
    coded: np.ndarray
    value: float
    goal: str
    region: str
    natural: np.ndarray | None = None
    parameters: dict | None = None
    factor_names: list[str] | None = None
    n_starts: int = 0
    n_evaluations: int = 0
    success: bool = True
    message: str = ""
    starts: list = field(default_factory=list, repr=False)

    def to_dict(self) -> dict:
        names = self.factor_names or [f"x{i + 1}" for i in range(len(self.coded))]
        return {
            "goal": self.goal,
            "region": self.region,
            "value": float(self.value),
            "coded": dict(zip(names, map(float, self.coded), strict=True)),
            "natural": None
            if self.natural is None
            else dict(zip(names, map(float, self.natural), strict=True)),
            "parameters": self.parameters,
            "n_starts": self.n_starts,
            "n_evaluations": self.n_evaluations,
            "success": self.success,
            "message": self.message,
        }


def _starts(k: int, n: int, seed: int, lo: np.ndarray, hi: np.ndarray, radius: float | None) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = [np.zeros(k)]
    while len(pts) < n:
        p = rng.uniform(lo, hi)
        if radius is not None and np.linalg.norm(p) > radius:
            p *= radius / np.linalg.norm(p) * rng.uniform(0.2, 1.0)
        pts.append(p)
    return np.array(pts[:n])


def optimize(
    objective: Callable[[np.ndarray], float],
    k: int,
    goal: str = "minimize",
    region: str = "cube",
    bounds: Sequence[tuple[float, float]] | None = None,
    radius: float | None = None,
    n_starts: int = 10,
    seed: int = 0,
    gradient: Callable | None = None,
    factors=None,
    factor_names=None,
    method: str = "SLSQP",
    xtol: float = 1e-4,
    max_evaluations: int | None = None,
) -> Optimum:
    """Minimise or maximise ``objective(x_coded)`` over the coded box (``bounds``, default +-1) or the
    sphere ``|x| <= radius``. Returns the best of ``n_starts`` runs (first start at the centre) of
    ``method``: "SLSQP" (gradient-based: ``gradient`` or finite differences, for smooth objectives)
    or "COBYQA" (derivative-free, for noisy ones; stops at trust radius ``xtol``, coded units, or after
    ``max_evaluations`` calls per start)."""
    if method not in ("SLSQP", "COBYQA"):
        raise ModelError(f"method must be 'SLSQP' or 'COBYQA', not {method!r}")
    goal = {"min": "minimize", "minimise": "minimize", "max": "maximize", "maximise": "maximize"}.get(
        goal, goal
    )
    if goal not in ("minimize", "maximize"):
        raise ModelError(f"goal must be 'minimize' or 'maximize', not {goal!r}")
    sign = 1.0 if goal == "minimize" else -1.0
    if region == "cube":
        b = np.array(bounds if bounds is not None else [(-1.0, 1.0)] * k, dtype=float)
        cons, rad = (), None
    elif region == "sphere":
        if radius is None or radius <= 0:
            raise ModelError("a spherical region needs a positive radius (the design's alpha)")
        b = np.array([(-radius, radius)] * k)
        cons = ({"type": "ineq", "fun": lambda x: radius**2 - x @ x, "jac": lambda x: -2 * x},)
        rad = radius
    else:
        raise ModelError(f"region must be 'cube' or 'sphere', not {region!r}")
    count = [0]

    def f(x):
        count[0] += 1
        return sign * float(objective(x))

    jac = (lambda x: sign * np.asarray(gradient(x), dtype=float)) if gradient is not None else None
    best, runs = None, []
    if method == "SLSQP":
        options = {"maxiter": 200, "ftol": 1e-10}
    else:
        jac = None
        span = float(np.min(b[:, 1] - b[:, 0]))
        options = {"initial_tr_radius": 0.25 * span, "final_tr_radius": xtol,
                   "maxfev": max_evaluations or 60 * (k + 1)}
    for x0 in _starts(k, max(1, n_starts), seed, b[:, 0], b[:, 1], rad):
        r = minimize(f, x0, jac=jac, method=method, bounds=b, constraints=cons, options=options)
        x = np.clip(r.x, b[:, 0], b[:, 1])
        feasible = rad is None or x @ x <= rad**2 * (1 + 1e-6)
        runs.append(
            {"x0": x0.tolist(), "x": x.tolist(), "value": sign * float(r.fun), "success": bool(r.success)}
        )
        if feasible and (best is None or r.fun < best[1].fun):
            best = (x, r)
    if best is None:
        raise ModelError("no start converged to a feasible point")
    x, r = best
    names = list(factor_names) if factor_names else ([fa.name for fa in factors] if factors else None)
    opt = Optimum(
        coded=x,
        value=sign * float(r.fun),
        goal=goal,
        region=region,
        factor_names=names,
        n_starts=len(runs),
        n_evaluations=count[0],
        success=bool(r.success),
        message=str(r.message),
        starts=runs,
    )
    if factors is not None:
        from judder.doe.factors import parameters, to_natural

        opt.natural = to_natural(x, factors)[0]
        opt.parameters = parameters(opt.natural, factors)
    return opt


def optimize_surface(
    rs,
    goal: str = "minimize",
    region: str = "cube",
    radius: float | None = None,
    n_starts: int = 10,
    seed: int = 0,
    factors=None,
    bounds=None,
) -> Optimum:
    """Optimum of a fitted ResponseSurface (analytic gradient)."""
    k = len(rs.factor_names)
    return optimize(
        lambda x: float(rs.predict(x[None, :])[0]),
        k,
        goal=goal,
        region=region,
        bounds=bounds,
        radius=radius,
        n_starts=n_starts,
        seed=seed,
        gradient=rs.gradient,
        factors=factors if factors is not None else rs.factors,
        factor_names=rs.factor_names,
    )


def optimize_evaluator(
    evaluator,
    factors,
    response: str,
    goal: str = "minimize",
    region: str = "cube",
    radius: float | None = None,
    n_starts: int = 3,
    seed: int = 0,
    xtol: float = 1e-3,
    max_evaluations: int | None = None,
) -> Optimum:
    """Direct optimisation with the evaluator (e.g. the simulator) in the loop: each objective call is
    one run ``evaluator(params)[response]``. Derivative-free (COBYQA): the runs' convergence noise
    would swamp finite-difference gradients. ``xtol``: final trust radius in coded units."""
    from judder.doe.factors import parameters, to_natural

    def obj(x):
        out = evaluator(parameters(to_natural(x, factors)[0], factors))
        if response not in out:
            raise ModelError(f"evaluator returned {sorted(out)}, not the response {response!r}")
        return out[response]

    return optimize(
        obj,
        len(factors),
        goal=goal,
        region=region,
        radius=radius,
        n_starts=n_starts,
        seed=seed,
        factors=factors,
        method="COBYQA",
        xtol=xtol,
        max_evaluations=max_evaluations,
    )
