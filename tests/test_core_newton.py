"""The structured Newton solve (poses and internal states eliminated) against a dense solve."""

import numpy as np

from judder.mbs.codegen import compiled_module
from judder.solve.simulate import newton_workspace


class _E:
    def __init__(self, start, stop, bodies):
        self.states = slice(start, stop)
        self.bodies = bodies


class _CM:
    """The few attributes newton_workspace reads."""
    def __init__(self, nb, elements):
        self.nb = nb
        self.elements = elements


def _structured_jacobian(rng, nb, blocks):
    n = 13 * nb + sum(m for _, m, _ in blocks)
    J = np.zeros((n, n))
    for b in range(nb):                       # pose rows: own pose and velocity only
        o = 13 * b
        J[o:o + 7, o:o + 13] = rng.normal(size=(7, 13))
    for b in range(nb):                       # velocity rows: anything
        o = 13 * b
        J[o + 7:o + 13, :] = rng.normal(size=(6, n))
    for z0, m, bodies in blocks:              # internal states: own block and their bodies
        for b in bodies:
            if b < nb:
                J[z0:z0 + m, 13 * b:13 * b + 13] = rng.normal(size=(m, 13))
        J[z0:z0 + m, z0:z0 + m] = rng.normal(size=(m, m))
    return J * 30.0


def test_schur_solve_equals_dense_solve():
    rng = np.random.default_rng(3)
    nb = 4
    spec = [(3, (0, 1)), (6, (2, nb)), (1, (3, 1)), (2, (nb, 0))]   # (states, bodies); nb = ground
    blocks, elements, z0 = [], [], 13 * nb
    for m, bodies in spec:
        blocks.append((z0, m, bodies))
        elements.append(_E(z0, z0 + m, bodies))
        z0 += m
    J = _structured_jacobian(rng, nb, blocks)
    # V rows of bodies not connected to an element's states must not see them (the pattern the
    # compiler builds); zero those couplings
    for z, m, bodies in blocks:
        for b in range(nb):
            if b not in bodies:
                J[13 * b + 7:13 * b + 13, z:z + m] = 0.0
    code = compiled_module()
    NW = newton_workspace(_CM(nb, elements))
    beta = 1e-3
    assert code.schur_factor(J, beta, nb, NW)
    G = np.eye(J.shape[0]) - beta * J
    for _ in range(3):
        r = rng.normal(size=J.shape[0])
        x = r.copy()
        code.schur_solve(x, nb, NW)
        ref = np.linalg.solve(G, r)
        assert np.abs(x - ref).max() < 1e-10 * np.abs(ref).max()
