"""Issue 21 item 6: the Python-side rotation helpers agree with scipy's Rotation to 1e-12.

They stay own code (see docs/architecture.md, "Which library does which job"): ``mbs/rotations.py`` is
part of the compiled kernels' source hash and its Python helpers share conventions (w-first, w >= 0)
with the kernels; ``solve.statics._expq`` also returns d exp / d phi, which Rotation does not have.
Rotation is the oracle here."""

import numpy as np
from scipy.spatial.transform import Rotation

from judder.mbs.rotations import axis_matrix, matrix_rpy, matrix_to_quat, quat_matrix, rpy_matrix
from judder.solve.statics import _expq

RNG = np.random.default_rng(21)
ROTS = Rotation.random(200, random_state=21)


def _wxyz(r: Rotation) -> np.ndarray:
    q = r.as_quat()                       # scipy: scalar last
    q = np.concatenate([q[..., 3:], q[..., :3]], axis=-1)
    return np.where(q[..., :1] < 0, -q, q)


def test_matrix_to_quat_and_back_match_rotation():
    for r in ROTS:
        R = r.as_matrix()
        assert np.allclose(matrix_to_quat(R), _wxyz(r), rtol=0, atol=1e-12)
        assert np.allclose(quat_matrix(_wxyz(r)), R, rtol=0, atol=1e-12)


def test_axis_and_rpy_matrices_match_rotation():
    for ang in RNG.uniform(-np.pi, np.pi, 50):
        for k, ax in enumerate("xyz"):
            assert np.allclose(axis_matrix(k, ang), Rotation.from_rotvec(ang * np.eye(3)[k]).as_matrix(), atol=1e-12)
            assert np.allclose(axis_matrix(ax, ang), Rotation.from_euler(ax, ang).as_matrix(), atol=1e-12)
    for roll, pitch, yaw in zip(RNG.uniform(-3, 3, 100), RNG.uniform(-1.5, 1.5, 100), RNG.uniform(-3, 3, 100)):
        R = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()   # intrinsic z-y'-x'' = ISO 8855
        assert np.allclose(rpy_matrix(roll, pitch, yaw), R, rtol=0, atol=1e-12)
        assert np.allclose(matrix_rpy(R), [roll, pitch, yaw], rtol=0, atol=1e-12)


def test_statics_exp_map_and_its_derivative_match_rotation():
    phi = np.vstack([RNG.normal(size=(50, 3)), 1e-8 * RNG.normal(size=(10, 3)), np.zeros((1, 3))])
    e, D = _expq(phi)
    want = Rotation.from_rotvec(phi).as_quat()
    want = np.concatenate([want[:, 3:], want[:, :3]], axis=1)   # both give w = cos(|phi|/2), negative past pi
    assert np.allclose(e, want, rtol=0, atol=1e-12)
    h = 1e-6                                                     # central difference of Rotation
    for k in range(3):
        dp = np.zeros(3)
        dp[k] = h
        fd = (Rotation.from_rotvec(phi + dp).as_quat() - Rotation.from_rotvec(phi - dp).as_quat()) / (2 * h)
        fd = np.concatenate([fd[:, 3:], fd[:, :3]], axis=1)
        assert np.allclose(D[:, :, k], fd, rtol=0, atol=1e-8)
