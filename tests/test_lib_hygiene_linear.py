"""Linearisation through the compiled grouped differences and FRFs by sparse LU, against the reduced
central differences they replace (kept here as the oracle) and against closed forms."""

import numpy as np
import pytest
from core_models import chain

from judder.analysis.linear import apply_resolvent, modes
from judder.mbs.bodies import NBS
from judder.mbs.compile import compile_model
from judder.solve.linearize import _jr_inv, fd_steps, linearize, state_map

CAR = "src/judder/data/vehicles/compact_car/compact_car.yaml"


def _reference_A(cm, y_ref, t=0.0):
    """The former linearize: 2n central differences of the reduced rates in Python."""
    nb, n = cm.nb, 12 * cm.nb + cm.n - NBS * cm.nb
    full = state_map(cm, y_ref)

    def F(x):
        y = full(x)
        yd = cm.f(t, y)
        r = np.empty(n)
        for b in range(nb):
            o = NBS * b
            r[6 * b:6 * b + 3] = y[o + 7:o + 10]
            r[6 * b + 3:6 * b + 6] = _jr_inv(x[6 * b + 3:6 * b + 6], y[o + 10:o + 13])
            r[6 * nb + 6 * b:6 * nb + 6 * b + 6] = yd[o + 7:o + 13]
        r[12 * nb:] = yd[NBS * nb:]
        return r

    h = fd_steps(cm)
    A = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h[j]
        A[:, j] = (F(e) - F(-e)) / (2 * h[j])
    return A


def test_spinning_chain_matches_reduced_central_differences():
    # spinning bodies: the rotation-vector rate's -[w]x / 2 block and the gyroscopic terms matter
    cm = compile_model(chain(n=4, c=30.0, cr=3.0, w0=(0.0, 40.0, 5.0)))
    y = cm.y0.copy()
    A = linearize(cm, y, inputs=[], outputs=[]).A
    ref = _reference_A(cm, y)
    assert np.abs(ref).max() > 0
    assert np.abs(A - ref).max() <= 1e-7 * np.abs(ref).max()


def test_double_integrator_resolvent_closed_form_on_the_sparse_path():
    # a defective A (rigid-body pair) sends apply_resolvent to the per-frequency sparse LU
    A = np.zeros((4, 4))
    A[0, 1] = 1.0                                      # x' = v, v' = 0
    A[2, 3], A[3, 2], A[3, 3] = 1.0, -(2 * np.pi * 7.0) ** 2, -3.0   # a damped oscillator
    R = np.eye(4)[:, [1, 3]]
    s = 2j * np.pi * np.array([0.3, 7.0, 40.0])
    X = apply_resolvent(A, R, s)
    assert np.allclose(X[:, 0, 0], 1 / s**2, rtol=1e-13) and np.allclose(X[:, 1, 0], 1 / s, rtol=1e-13)
    dense = np.stack([np.linalg.solve(sk * np.eye(4) - A, R) for sk in s])
    assert np.allclose(X, dense, rtol=1e-13, atol=0)
    w2 = (2 * np.pi * 7.0) ** 2
    assert np.allclose(X[:, 2, 1], 1 / (s**2 + 3.0 * s + w2), rtol=1e-12)


@pytest.fixture(scope="module")
def car():
    from judder.solve.cli import _compiled, _start_state

    cm = _compiled(CAR, None)
    y0, _ = _start_state(cm, True, False)
    return cm, y0


def test_car_A_and_steer_mode_as_before(car):
    """At rest the tyres and brakes sit on kinks of their laws: forward differences alone change the
    wheels' spin damping twofold and lose the 13.4 Hz steer mode; the central version keeps them."""
    cm, y0 = car
    lin = linearize(cm, y0, inputs=[], outputs=[])
    ref = _reference_A(cm, y0)
    assert np.abs(lin.A - ref).max() <= 1e-6 * np.abs(ref).max()

    class Ref:
        A, nb, masses, inertias, body_names = ref, lin.nb, lin.masses, lin.inertias, lin.body_names

    new, old = modes(lin, f_max=200.0, f_min=0.05), modes(Ref, f_max=200.0, f_min=0.05)
    assert len(new) == len(old)
    steer = [(a, b) for a, b in zip(new, old, strict=True) if 12 < b.frequency_hz < 15 and b.direction == "rz"]
    assert steer
    for a, b in steer:
        assert a.frequency_hz == pytest.approx(b.frequency_hz, rel=1e-4)
        assert a.damping_ratio == pytest.approx(b.damping_ratio, rel=1e-4)
