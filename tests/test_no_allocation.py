"""The hot loop allocates nothing (docs/architecture.md, "Reference counts and allocations").

A kernel's ``np.empty(3)`` is a heap allocation per call with its own counted memory record; on the
car the kernels' allocations and the reference counts they and the arguments carried were a third of
the right-hand side's time. Kernels take their work vectors from ``judder.mbs.borrow.scratch`` (the
stack) and the Newton solve from its workspace. Numba's allocation counters (on only when
NUMBA_NRT_STATS is set before Numba starts, hence a subprocess) must not grow with the number of
calls: for every element family's bench sample, for the car's right-hand side and for the Newton solve.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from judder.jit import LazyBuilt, activate

_PROBE = r"""
import json, numpy as np
from numba.core.runtime import rtsys
from judder.bench import element_partners, element_sample, _sample_group
from judder.elements.registry import families
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import newton_workspace
from judder.vehicle.car import compile_car

def allocs(call, n):
    call(1)
    a0 = rtsys.get_allocation_stats().alloc
    call(n)
    return rtsys.get_allocation_stats().alloc - a0

def rhs_allocs(cm, n):
    W, y, ydot = cm.work(), cm.y0.copy(), np.empty(cm.n)
    y[13 + 2] += 1e-3 if cm.nb > 1 else 0.0
    return allocs(lambda k: cm.code.repeat_rhs(0.0, y, cm.M, W, ydot, k), n)

bodies = {"a": {"mass": 2.0, "inertia": [0.1, 0.1, 0.1], "com": [0, 0, 0.0], "velocity": [1.0, 0, 0]},
          "b": {"mass": 1.0, "inertia": [0.05, 0.06, 0.07], "com": [0, 0, 0.0], "velocity": [1.0, 0.01, 0],
                "angular_velocity": [0.1, 3.0, 0.2]}}
out = {}
for name in families():
    spec = element_sample(name)
    if spec is None:
        continue
    elements = _sample_group(spec, element_partners(name), 0)
    cm = compile_model(Model.model_validate({"bodies": bodies, "elements": elements}))
    out[name] = [rhs_allocs(cm, 10), rhs_allocs(cm, 1000)]
car = compile_car()
out["car"] = [rhs_allocs(car, 10), rhs_allocs(car, 1000)]
W, y = car.work(), car.y0.copy()
NW = newton_workspace(car)
car.code.schur_factor(car.jacobian(0.0, y, W=W), 3e-4, car.nb, NW)
r = np.ones(car.n)
out["car newton solve"] = [allocs(lambda k: car.code.repeat_solve(r, car.nb, NW, k), n) for n in (10, 1000)]
print("ALLOCS " + json.dumps(out))
"""


def test_kernels_and_newton_solve_allocate_nothing_per_call():
    env = dict(os.environ, NUMBA_NRT_STATS="1")
    p = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    counts = json.loads(p.stdout.split("ALLOCS ", 1)[1])
    assert len(counts) > 20, counts          # every family with a sample, the car and its solve
    growing = {k: v for k, v in counts.items() if v[1] > v[0]}
    assert not growing, f"allocations per call (10 calls, 1000 calls): {growing}"


def test_borrowed_views_write_through_and_scratch_is_a_private_vector():
    """``borrowed`` hands the same memory on (writes reach the caller's array, nested tuples too)
    without touching its reference count; ``scratch(n)`` is n floats, separate for each call site."""
    activate()
    from numba import njit

    import judder.mbs.borrow as B
    borrowed_, scratch_ = B.borrowed, B.scratch
    assert not isinstance(borrowed_, LazyBuilt) and not isinstance(scratch_, LazyBuilt)   # built at activation

    @njit
    def fill(x, t):
        x, t = borrowed_((x, t))
        a = scratch_(3)
        b = scratch_(5)
        for i in range(3):
            a[i] = i + 1.0
        for i in range(5):
            b[i] = 10.0 * (i + 1)
        x[0] = a.sum()
        t[1][2] = b.sum()
        return a.shape[0] * 10 + b.shape[0]

    x, t = np.zeros(2), (np.zeros(1), np.zeros(4))
    before = sys.getrefcount(x), sys.getrefcount(t[1])
    assert fill(x, t) == 35
    assert x[0] == 6.0 and t[1][2] == 150.0
    for _ in range(1000):
        fill(x, t)
    assert (sys.getrefcount(x), sys.getrefcount(t[1])) == before
