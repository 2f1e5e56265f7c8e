"""The structured Newton solve (poses and internal states eliminated) against a dense solve."""

import numpy as np
import pytest

from judder.mbs.arrays import JacobianGroups, ModelArrays
from judder.mbs.codegen import compiled_module
from judder.mbs.compile import StateBlock
from judder.solve.simulate import newton_workspace


class _E:
    def __init__(self, start, stop, bodies):
        self.states = slice(start, stop)
        self.bodies = bodies


class _CM:
    """The few attributes newton_workspace reads."""
    def __init__(self, nb, elements, J, bp):
        self.nb = nb
        self.elements = elements
        self.pattern = J != 0.0
        self.M = ModelArrays(nb, bp, *([None] * 8))
        self.n = J.shape[0]
        # no groups
        self.JG = JacobianGroups(None, None, None, np.zeros(1, dtype=np.int64), None, None, None, None, None)
        self.state_blocks = [StateBlock(e.states, tuple(e.bodies)) for e in elements]
        self.local_states = self.always_local_states = np.zeros(0, dtype=np.int64)


def _masses(nb):
    """Masses and body-axis inertias over six decades (a pinion beside a car body)."""
    bp = np.zeros((nb, 19))
    bp[:, [0, 1, 5, 9]] = 10.0 ** np.linspace(-3, 3, 4 * nb).reshape(4, nb).T
    return bp, np.column_stack([bp[:, 0], bp[:, 0], bp[:, 0], bp[:, 1], bp[:, 5], bp[:, 9]]).ravel()


def _psd(rng, nb, coupled, scale):
    """Symmetric positive semi-definite 6nb x 6nb matrix with blocks on coupled body pairs only."""
    A = np.zeros((6 * nb, 6 * nb))
    for b in range(nb):
        for c in range(b, nb):
            if coupled(b, c):
                idx = np.r_[6 * b:6 * b + 6, 6 * c:6 * c + 6] if c != b else np.r_[6 * b:6 * b + 6]
                L = rng.normal(size=(len(idx), len(idx)))
                A[np.ix_(idx, idx)] += scale * L.T @ L
    return A


def _structured_jacobian(rng, nb, blocks, coupled, ms):
    """A mechanical Jacobian: pose rates from velocities, accelerations M^-1 (-K, -C) with K and C
    symmetric on the coupled bodies, 5 % unsymmetric terms (tyres, gyroscopics), internal states."""
    n = 13 * nb + sum(m for _, m, _ in blocks)
    J = np.zeros((n, n))
    K = _psd(rng, nb, coupled, 1e7)
    C = _psd(rng, nb, coupled, 1e2)
    for b in range(nb):
        o = 13 * b
        E = rng.normal(size=(7, 6))
        J[o:o + 7, o + 7:o + 13] = E
        J[o:o + 7, o:o + 7] = 0.1 * rng.normal(size=(7, 7))
        Ep = np.linalg.pinv(E)                    # so that J_VP E = -M^-1 K
        for c in range(nb):
            rows = slice(13 * c + 7, 13 * c + 13)
            blk = K[6 * c:6 * c + 6, 6 * b:6 * b + 6]
            if blk.any():
                noise = 0.05 * np.abs(blk).max() * rng.normal(size=(6, 6))
                J[rows, o:o + 7] = -((blk + noise) @ Ep) / ms[6 * c:6 * c + 6, None]
                J[rows, o + 7:o + 13] = -C[6 * c:6 * c + 6, 6 * b:6 * b + 6] / ms[6 * c:6 * c + 6, None]
    for z0, m, bodies in blocks:              # internal states: own block and their bodies
        for b in bodies:
            if b < nb:
                J[z0:z0 + m, 13 * b:13 * b + 13] = rng.normal(size=(m, 13))
                J[13 * b + 7:13 * b + 13, z0:z0 + m] = 30.0 * rng.normal(size=(6, m)) / ms[6 * b:6 * b + 6, None]
        J[z0:z0 + m, z0:z0 + m] = 30.0 * rng.normal(size=(m, m)) - 100.0 * np.eye(m)
    return J


def _hub_and_chains(b, c):
    """Body 0 a hub (the chassis) meeting every body; 1-2-3 and 4-5-6 chains (corners, steering)."""
    return b == 0 or c == 0 or abs(b - c) <= 1 and (b - 1) // 3 == (c - 1) // 3


@pytest.mark.parametrize("nb, coupled, wide", [(4, lambda b, c: True, False), (7, _hub_and_chains, False),
                                               (7, _hub_and_chains, True)])
def test_schur_solve_equals_dense_solve(nb, coupled, wide):
    """Fully coupled bodies, and a sparse body graph whose block LU fills in (the chains' ends
    meet through the hub) and pivots inside diagonal blocks; ``wide``: blocks of states spanning 3
    and 4 bodies (a hydraulic chamber between two cylinders), coupling bodies of different chains."""
    rng = np.random.default_rng(3)
    spec = [(3, (0, 1)), (6, (2, nb)), (1, (3, 1)), (2, (nb, 0))]   # (states, bodies); nb = ground
    if wide:
        spec += [(1, (nb, 3, 4, 6)), (2, (2, 5, 1))]
    blocks, elements, z0 = [], [], 13 * nb
    for m, bodies in spec:
        blocks.append((z0, m, bodies))
        elements.append(_E(z0, z0 + m, bodies))
        z0 += m
    bp, ms = _masses(nb)
    J = _structured_jacobian(rng, nb, blocks, coupled, ms)
    code = compiled_module()
    NW = newton_workspace(_CM(nb, elements, J, bp))
    beta = 1e-3
    assert code.schur_factor(J, beta, nb, NW)
    G = np.eye(J.shape[0]) - beta * J
    for _ in range(3):
        r = rng.normal(size=J.shape[0])
        x = r.copy()
        code.schur_solve(x, nb, NW)
        ref = np.linalg.solve(G, r)
        assert np.abs(x - ref).max() < 1e-10 * np.abs(ref).max()


def _spinning_wheel():
    """A wheel spinning at 100 rad/s on a stiff revolute joint in a hub that rides on a bushing."""
    from judder.model.schema import Model
    return Model.model_validate({"gravity": [0, 0, -9.81], "bodies": {
        "hub": {"mass": 15.0, "inertia": [0.2, 0.2, 0.2], "com": [0, 0, 0.3]},
        "wheel": {"mass": 12.0, "inertia": [0.6, 1.0, 0.6], "com": [0, 0.05, 0.3],
                  "angular_velocity": [0.0, 100.0, 0.0]}},
        "elements": {
            "mount": {"type": "bushing", "i": "ground", "j": "hub", "position": [0, 0, 0.3],
                      "stiffness": [2e5, 2e5, 2e5], "rot_stiffness": [2e4, 2e4, 2e4],
                      "damping": [500, 500, 500], "rot_damping": [20, 20, 20]},
            "bearing": {"type": "joint", "kind": "revolute", "i": "hub", "j": "wheel",
                        "position": [0, 0.05, 0.3], "orientation": {"z_axis": [0, 1, 0]}}}})


def test_newton_matrix_follows_a_spinning_wheel():
    """With the Jacobian kept for the whole run (16 revolutions), Newton still converges in about
    two iterations a step: the stale matrix is carried along the wheel's spin (``transport``).
    Without it the body-axis rows of G are turned by the spin angle and Newton needs 4-5."""
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import SolverOptions, simulate
    res = simulate(compile_model(_spinning_wheel()), t_end=1.0, step=5e-4, output_rate=100,
                   options=SolverOptions(jacobian_max_age=10 ** 6))
    st = res.metadata["stats"]
    assert st["jacobians"] <= 3 and st["newton_failures"] == 0
    assert st["newton_iterations"] / st["steps"] < 2.3, st


def test_schur_solve_with_pivots_after_fill_on_the_car():
    """The default car's Newton matrix at a large step (beta = 10 ms): diagonal blocks eliminated
    after others pivot. The block LU swaps whole rows (earlier blocks' multipliers too), so the solve
    must apply the swaps before the forward pass; applied column by column it was wrong by a factor
    of about 300 here (the fixed step's 0.33 ms pivots nowhere, so runs were unaffected)."""
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model
    from judder.vehicle.car import default_car_path
    cm = compile_model(load_model(default_car_path()))
    J = cm.jacobian(0.0, cm.y0.copy())
    NW = newton_workspace(cm)
    beta = 1e-2
    code = cm.code
    assert code.schur_factor(J, beta, cm.nb, NW)
    swapped = {int(c) // 6 for c in np.flatnonzero(NW.spiv != np.arange(len(NW.spiv)))}
    first = int(NW.order[0])
    assert swapped - {first}, "the case must pivot in a block eliminated after another"
    G = np.eye(cm.n) - beta * J
    r = np.random.default_rng(1).standard_normal(cm.n)
    x = r.copy()
    code.schur_solve(x, cm.nb, NW)
    ref = np.linalg.solve(G, r)
    assert np.abs(x - ref).max() < 1e-7 * np.abs(ref).max()


def test_pose_structure_of_a_car_is_used_and_solves_as_the_dense_path():
    """On a real model the pose blocks have the pose rates' structure (``pose_structured``), and
    the solve that skips their exact zeros gives the dense path's result bit for bit, which a dense
    LU of G = I - beta J confirms; a model whose T breaks the structure takes the dense path."""
    from judder.vehicle.car import compile_car
    cm = compile_car()
    y = cm.y0.copy()
    J = cm.jacobian(0.0, y)
    beta = 2 * 5e-4 / 3
    NW = newton_workspace(cm)
    code = cm.code
    assert code.schur_factor(J, beta, cm.nb, NW)
    assert NW.pose_sparse[0] == 1
    r0 = np.random.default_rng(3).standard_normal(cm.n)
    r_fast = r0.copy()
    code.schur_solve(r_fast, cm.nb, NW)
    NW.pose_sparse[0] = 0
    r_dense = r0.copy()
    code.schur_solve(r_dense, cm.nb, NW)
    assert np.array_equal(r_fast, r_dense)
    d = np.linalg.solve(np.eye(cm.n) - beta * J, r0)
    assert np.abs(r_fast - d).max() <= 1e-9 * np.abs(d).max()
    NW.T[0, 0, 4] = 1e-3                 # a position row reaching an angular velocity
    assert not code.pose_structured(NW.Ppi, NW.T, cm.nb)
