"""Rotations: unit quaternions (w, x, y, z), rotation vectors and their tangent maps.

Conventions: a body's quaternion q maps body to ground coordinates, ``v_ground = R(q) v_body``;
the angular velocity ``w`` is in the body frame, so ``dq/dt = 0.5 * q * (0, w)``.
All kernels are Numba-compiled without caching (they are linked into the cached model code).
"""

from __future__ import annotations

import math

import numpy as np

from judder.jit import njit


@njit(inline="always")
def quat_to_matrix(q0, q1, q2, q3, R):
    """Rotation matrix of a quaternion (normalised on the fly: FD Jacobians perturb |q|)."""
    n = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    w, x, y, z = q0 / n, q1 / n, q2 / n, q3 / n
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)


@njit(cache=False)
def quat_mul(a, b):
    return np.array([
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]])


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z), w >= 0, of a rotation matrix (Shepperd's method for stability)."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + R[i, i] - R[j, j] - R[k, k], 1e-300))
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def quat_matrix(q) -> np.ndarray:
    """R(q) for Python callers: the kernel's own Python function, the same IEEE operations in the
    same order as its compiled code (no fast-math), so a run's set-up does not load Numba for it."""
    R = np.empty((3, 3))
    quat_to_matrix.py_func(float(q[0]), float(q[1]), float(q[2]), float(q[3]), R)
    return R


def axis_matrix(axis: int | str, angle: float) -> np.ndarray:
    """Rotation by ``angle`` (right-hand rule) about coordinate axis ``axis`` (0/1/2 or "x"/"y"/"z"):
    ``exp(angle [e_axis]x)``, the rotation of rotation vector ``angle * e_axis``.

    Every axis rotation in the package is built here: the off-diagonal signs follow the cyclic pair
    (p, q) = (a+1, a+2) mod 3 (e_p x e_q = e_a); taking the pair in sorted order instead turns y the
    wrong way (issue 22)."""
    a = "xyz".index(axis) if isinstance(axis, str) else int(axis)
    p, q = (a + 1) % 3, (a + 2) % 3
    c, s = math.cos(angle), math.sin(angle)
    R = np.eye(3)
    R[p, p] = R[q, q] = c
    R[q, p], R[p, q] = s, -s
    return R


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """ISO 8855 Tait-Bryan angles: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return axis_matrix(2, yaw) @ axis_matrix(1, pitch) @ axis_matrix(0, roll)


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of ``rpy_matrix`` (pitch in [-pi/2, pi/2])."""
    pitch = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def frame_from_axes(z_axis, x_axis=None) -> np.ndarray:
    """Frame (columns x, y, z) with the given z axis; x is ``x_axis`` made orthogonal to z, or the
    ground axis least aligned with z."""
    if z_axis is None:
        z = np.array([0.0, 0.0, 1.0])
    else:
        z = np.asarray(z_axis, float) / np.linalg.norm(z_axis)
    if x_axis is None:
        trial = np.eye(3)[int(np.argmin(np.abs(z)))]
    else:
        trial = np.asarray(x_axis, float)
    x = trial - z * (trial @ z)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("x_axis is parallel to z_axis")
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


@njit(inline="always")
def rotvec_from_matrix(R, out):
    """Rotation vector (axis * angle, |angle| <= pi) of a rotation matrix."""
    out[0], out[1], out[2] = rotvec3(R[0, 0], R[1, 1], R[2, 2], R[2, 1] - R[1, 2], R[0, 2] - R[2, 0],
                                     R[1, 0] - R[0, 1])


@njit(inline="always")
def relative_rotvec(Mi, Mj, out):
    """Rotation vector of Mi^T Mj (both 3x3 row-major flat), without forming the product."""
    def e(r, c):
        return Mi[r] * Mj[c] + Mi[3 + r] * Mj[3 + c] + Mi[6 + r] * Mj[6 + c]
    out[0], out[1], out[2] = rotvec3(e(0, 0), e(1, 1), e(2, 2), e(2, 1) - e(1, 2), e(0, 2) - e(2, 0),
                                     e(1, 0) - e(0, 1))


# The scalar forms below (tuples in, tuples out) are what hot kernels call: in Numba an inlined
# helper that takes or slices arrays keeps reference-count updates of them (atomic, some ns each).
@njit(inline="always")
def rotvec3(r00, r11, r22, vx, vy, vz):
    """Rotation vector of the rotation with diagonal r00, r11, r22 and skew part (vx, vy, vz) =
    (r21 - r12, r02 - r20, r10 - r01)."""
    c = 0.5 * (r00 + r11 + r22 - 1.0)
    c = min(1.0, max(-1.0, c))
    s = 1.0 - c
    if s < 5e-3:
        # small angles (below about 0.1 rad, every bushing in service): series, no acos/sin.
        # th^2 = 2s + s^2/3 + 4 s^3/45, f = th / (2 sin th) = 1/2 + th^2/12 + 7 th^4/720 (error < 1e-9)
        t2 = s * (2.0 + s * (1.0 / 3.0 + s * 4.0 / 45.0))
        f = 0.5 + t2 * (1.0 / 12.0 + t2 * 7.0 / 720.0)
        return f * vx, f * vy, f * vz
    th = math.acos(c)
    if th > math.pi - 1e-6:
        # near pi: axis from the symmetric part
        f = 0.0
    else:
        f = 0.5 * th / math.sin(th)
    if f > 0.0:
        return f * vx, f * vy, f * vz
    d0 = math.sqrt(max(0.0, 0.5 * (r00 + 1.0)))
    d1 = math.sqrt(max(0.0, 0.5 * (r11 + 1.0)))
    d2 = math.sqrt(max(0.0, 0.5 * (r22 + 1.0)))
    if vx < 0:
        d0 = -d0
    if vy < 0:
        d1 = -d1
    if vz < 0:
        d2 = -d2
    return th * d0, th * d1, th * d2


@njit(inline="always")
def jr_inv_mul3(th0, th1, th2, v0, v1, v2, sign):
    """(I + sign/2 [th]x + c [th]x^2) v, c = 1/t^2 - (1 + cos t)/(2 t sin t) (series below 0.1 rad)."""
    t2 = th0 * th0 + th1 * th1 + th2 * th2
    if t2 < 1e-2:  # series to t^4: relative error below 1e-10 for |theta| < 0.1 rad
        c = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 / 30240.0)
    else:
        t = math.sqrt(t2)
        c = (1.0 - 0.5 * t * math.sin(t) / (1.0 - math.cos(t))) / t2
    a0 = th1 * v2 - th2 * v1      # th x v
    a1 = th2 * v0 - th0 * v2
    a2 = th0 * v1 - th1 * v0
    b0 = th1 * a2 - th2 * a1          # th x (th x v)
    b1 = th2 * a0 - th0 * a2
    b2 = th0 * a1 - th1 * a0
    return v0 + 0.5 * sign * a0 + c * b0, v1 + 0.5 * sign * a1 + c * b1, v2 + 0.5 * sign * a2 + c * b2


@njit(inline="always")
def jr_inv_T_apply(th0, th1, th2, m, out):
    """out = J_r(theta)^{-T} m, with J_r the right Jacobian of SO(3).

    A potential V(theta) of the relative rotation vector gives the torque J_r^{-T} dV/dtheta about the
    body-fixed virtual rotation; using dV/dtheta directly would not conserve energy at finite angles.
    J_r^{-1} = I + 1/2 [th]x + c [th]x^2, so J_r^{-T} = I - 1/2 [th]x + c [th]x^2.
    """
    out[0], out[1], out[2] = jr_inv_mul3(th0, th1, th2, m[0], m[1], m[2], -1.0)


@njit(inline="always")
def jr_inv_apply(th0, th1, th2, w, out):
    """out = J_r(theta)^{-1} w: rate of the rotation vector from the body-fixed relative angular velocity."""
    out[0], out[1], out[2] = jr_inv_mul3(th0, th1, th2, w[0], w[1], w[2], 1.0)
