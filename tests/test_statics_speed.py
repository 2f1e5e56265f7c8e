"""The Gauss-Newton stage of statics (compiled Jacobian, minimum-norm steps by QR) against the
straightforward one it replaced (finite differences in reduced coordinates, ``lstsq``), on the car."""

import numpy as np
import pytest

from judder.mbs.bodies import NBS
from judder.solve import statics
from judder.vehicle.car import compile_car


def _reference_gauss_newton(cm, y_ref, tol, max_iter=30):
    """The previous stage 2: central differences per reduced coordinate, body by body, and lstsq."""
    nb, nz = cm.nb, cm.n - NBS * cm.nb
    mass, J = cm.M.bodies[:nb, 0], cm.M.bodies[:nb, 1:10].reshape(nb, 3, 3)
    fscale = max(1.0, float(np.max(mass)) * 9.81)
    W = cm.work()

    def unpack(x):
        y = y_ref.copy()
        for b in range(nb):
            o, dr, phi = NBS * b, x[6 * b:6 * b + 3], x[6 * b + 3:6 * b + 6]
            a = np.linalg.norm(phi)
            e = np.r_[1.0, 0.5 * phi] if a < 1e-12 else np.r_[np.cos(a / 2), np.sin(a / 2) / a * phi]
            w0, v0 = y_ref[o + 3], y_ref[o + 4:o + 7]
            q = np.r_[w0 * e[0] - v0 @ e[1:], w0 * e[1:] + e[0] * v0 + np.cross(v0, e[1:])]
            y[o:o + 3] += dr
            y[o + 3:o + 7] = q / np.linalg.norm(q)
        y[NBS * nb:] = y_ref[NBS * nb:] + x[6 * nb:]
        return y

    def residual(x):
        yd = cm.f(0.0, unpack(x), W=W)
        r = [np.r_[mass[b] * yd[NBS * b + 7:NBS * b + 10], J[b] @ yd[NBS * b + 10:NBS * b + 13]] / fscale
             for b in range(nb)]
        return np.concatenate(r + [yd[NBS * nb:]])

    n = 6 * nb + nz
    x, r = np.zeros(n), residual(np.zeros(n))
    for _ in range(max_iter):
        if np.abs(r[:6 * nb]).max() * fscale <= tol and np.abs(r[6 * nb:]).max() < 1e-9:
            break
        E = 1e-7 * np.eye(n)
        Jac = np.column_stack([(residual(x + E[k]) - residual(x - E[k])) / 2e-7 for k in range(n)])
        dx = np.linalg.lstsq(Jac, -r, rcond=1e-12)[0]
        step = 1.0
        while step > 1e-4 and (rn := residual(x + step * dx)) @ rn >= r @ r:
            step *= 0.5
        if rn @ rn >= r @ r:
            break
        x, r = x + step * dx, rn
    return unpack(x)


@pytest.fixture(scope="module")
def car_statics():
    cm = compile_car()
    W = cm.work()
    tol = 1e-9 * float(np.max(cm.M.bodies[:cm.nb, 0])) * 9.81     # the tolerance equilibrium(cm) uses
    y_relaxed, _ = statics._relax(cm, statics._at_rest(cm, cm.y0), 0.0, tol, W)
    return cm, tol, y_relaxed, statics.equilibrium(cm), _reference_gauss_newton(cm, y_relaxed, tol)


def test_car_equilibrium_equals_the_straightforward_one(car_statics):
    cm, tol, y_relaxed, st, y_ref = car_statics
    assert st.success
    rf, rt = statics.body_residual(cm, 0.0, st.y)
    assert rf <= tol and rf == pytest.approx(st.residual_force)
    assert statics.body_residual(cm, 0.0, y_ref)[0] <= tol
    nb = cm.nb
    pose = np.concatenate([np.arange(NBS * b, NBS * b + 7) for b in range(nb)])
    # the same point up to the soft directions: the wheels' spin and the car's lateral position are
    # held at rest only by the tyres' slip states and brake stick states, a near-singular part of
    # the Jacobian where both minimum-norm paths land 1e-6 to 1e-4 apart with the round-off (threaded
    # LAPACK in the reference included); both are equilibria to the force tolerance (above)
    assert np.abs(st.y[pose] - y_ref[pose]).max() < 5e-4
    assert np.abs(st.y[NBS * nb:] - y_ref[NBS * nb:]).max() < 5e-4
    # element outputs (spring, tyre, bushing forces up to 4 kN) the same to 0.1 N: the soft
    # directions trade ~10 mN between a tyre's slip state and its brake's stick state
    f_new, f_ref = cm.element_outputs(0.0, st.y), cm.element_outputs(0.0, y_ref)
    assert np.abs(f_new - f_ref).max() < 0.1


def test_free_states_keep_the_values_relaxation_left(car_statics):
    cm, tol, y_relaxed, st, y_ref = car_statics
    theta = [cm.state_index(n) for n in cm.state_names if n.endswith("brake.theta")]
    assert len(theta) == 4
    # disc angles: no force depends on them, so a minimum-norm step never moves them
    assert np.array_equal(st.y[theta], y_relaxed[theta])
    # wheel spin (a wheel's quaternion about its axle) and the car's x position: only the soft
    # coupling through the tyres moves them, by the same amount as in the reference
    for c in ("front_left", "front_right", "rear_left", "rear_right"):
        s = cm.body_slice(f"{c}.wheel")
        q, q_ref, q_rel = st.y[s][3:7], y_ref[s][3:7], y_relaxed[s][3:7]
        assert np.abs(q - q_ref).max() < 5e-4
        assert np.abs(q - q_rel).max() < 5e-4
    x = cm.state_index("body.r_x")
    assert abs(st.y[x] - y_ref[x]) < 2e-4
    assert abs(st.y[x] - y_relaxed[x]) < 2e-4


def test_min_norm_step_equals_lstsq():
    rng = np.random.default_rng(3)
    n = 30
    A = rng.normal(size=(24, n)) * np.logspace(0, -6, n)     # full row rank, graded columns
    r = rng.normal(size=24)
    dx = statics._min_norm_step(A, r)
    ref = np.linalg.lstsq(A, -r, rcond=1e-12)[0]
    assert np.abs(dx - ref).max() < 1e-8 * np.abs(ref).max()
    N = np.linalg.svd(A)[2][24:]                               # null space: no component
    assert np.abs(N @ dx).max() < 1e-12 * np.abs(dx).max()
    # dependent rows: near singular, left to lstsq
    assert statics._min_norm_step(np.vstack([A, A[0] + A[3]]), np.r_[r, 1.0]) is None


def test_perturb_pose_matches_quaternion_product():
    from judder.mbs.rotations import quat_mul
    cm = compile_car()
    rng = np.random.default_rng(0)
    y_ref = cm.y0.copy()
    x = rng.normal(size=6 * cm.nb) * 0.1
    x[3:6] = [1e-9, -2e-9, 0.5e-9]                              # small-angle series
    y = statics.perturb_pose(cm, y_ref, x)
    for b in range(cm.nb):
        o, phi = NBS * b, x[6 * b + 3:6 * b + 6]
        a = np.linalg.norm(phi)
        e = np.r_[np.cos(a / 2), np.sin(a / 2) / a * phi]
        q = quat_mul(y_ref[o + 3:o + 7], e)
        assert np.abs(y[o + 3:o + 7] - q / np.linalg.norm(q)).max() < 1e-15
        assert np.abs(y[o:o + 3] - y_ref[o:o + 3] - x[6 * b:6 * b + 3]).max() < 1e-15
