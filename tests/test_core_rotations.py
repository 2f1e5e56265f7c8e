"""Quaternions and rigid-body kinematics (property tests)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from judder.mbs.rotations import (
    frame_from_axes,
    matrix_rpy,
    matrix_to_quat,
    quat_matrix,
    quat_mul,
    rotvec_from_matrix,
    rpy_matrix,
)

floats = st.floats(-1.0, 1.0, allow_nan=False)
quats = st.tuples(floats, floats, floats, floats).filter(lambda q: np.linalg.norm(q) > 0.1)
vecs = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))


def _exp(phi):
    a = np.linalg.norm(phi)
    K = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    if a < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(a) / a * K + (1 - np.cos(a)) / a ** 2 * K @ K


@settings(max_examples=200, deadline=None)
@given(quats)
def test_rotation_matrix_is_orthonormal(q):
    R = quat_matrix(np.asarray(q))
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(R), 1.0, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_matrix_to_quat_round_trip(q):
    q = np.asarray(q) / np.linalg.norm(q)
    q2 = matrix_to_quat(quat_matrix(q))
    assert np.allclose(quat_matrix(q2), quat_matrix(q), atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(quats, vecs)
def test_quaternion_rate_matches_rotation_rate(q, w):
    """dq/dt = q (0, w)/2 with w in body axes must give dR/dt = R [w]x (finite differences)."""
    q = np.asarray(q) / np.linalg.norm(q)
    w = np.asarray(w)
    qd = 0.5 * quat_mul(q, np.array([0.0, *w]))
    h = 1e-6
    dR = (quat_matrix(q + h * qd) - quat_matrix(q - h * qd)) / (2 * h)
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    assert np.allclose(dR, quat_matrix(q) @ W, atol=1e-7)


@settings(max_examples=200, deadline=None)
@given(vecs)
def test_rotation_vector_inverts_exponential(phi):
    phi = np.asarray(phi)
    if np.linalg.norm(phi) >= np.pi - 1e-3:
        phi = phi / np.linalg.norm(phi) * (np.pi - 1e-3)
    out = np.empty(3)
    rotvec_from_matrix(_exp(phi), out)
    assert np.allclose(out, phi, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.floats(-3, 3), st.floats(-1.5, 1.5), st.floats(-3, 3))
def test_rpy_round_trip(r, p, y):
    R = rpy_matrix(r, p, y)
    assert np.allclose(rpy_matrix(*matrix_rpy(R)), R, atol=1e-9)


def test_frame_from_axes_is_right_handed():
    A = frame_from_axes([0, 1, 1], [1, 0, 0])
    assert np.allclose(A.T @ A, np.eye(3))
    assert np.isclose(np.linalg.det(A), 1.0)
    assert np.allclose(A[:, 2], np.array([0, 1, 1]) / np.sqrt(2))
