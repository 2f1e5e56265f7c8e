"""Rotations about x, y and z alike (issue 22): the bushing rig and the mounting angle, per axis.

References are independent of the package: scipy's ``Rotation`` for matrices, closed forms for the
linear and K(s) laws, scipy's PCHIP for the curve and a ``solve_ivp`` integration of the Bouc-Wen
equation for the hysteresis. Every direction must give the same signed result.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import PchipInterpolator
from scipy.spatial.transform import Rotation

from judder.elements.bushing import BushingSpec
from judder.elements.bushing_nonlinear import NonlinearBushingSpec
from judder.rigs.bushing import DIRS, sine_test

AXES = ("x", "y", "z")
X = 2e-3                 # amplitude: m or rad
F = 10.0                 # Hz
W = 2 * math.pi * F


def _nl(directions=None, **extra):
    return NonlinearBushingSpec.model_validate({
        "type": "nonlinear_bushing", "i": "ground", "j": "b", "position": [0, 0, 0],
        "directions": directions or {}, **extra})


def _six(d, value):
    """(translational triple, rotational triple) with ``value`` in direction d, zero elsewhere."""
    k = DIRS.index(d)
    v = [0.0] * 6
    v[k] = value
    return v[:3], v[3:]


# -- the helper and the mounting angle --------------------------------------------------------

@pytest.mark.parametrize("axis", AXES)
@pytest.mark.parametrize("angle", [0.3, -1.1, 2.9])
def test_axis_matrix_is_the_rotation_of_angle_times_axis(axis, angle):
    from judder.mbs.rotations import axis_matrix
    e = np.eye(3)["xyz".index(axis)]
    np.testing.assert_allclose(axis_matrix(axis, angle), Rotation.from_rotvec(angle * e).as_matrix(),
                               atol=1e-15)


@pytest.mark.parametrize("axis", AXES)
def test_mounting_angle_about_each_axis_is_the_rotation_vector(axis):
    e = np.eye(3)["xyz".index(axis)]
    a = math.radians(30.0)
    spec = _nl(angle="30 deg", angle_axis=axis)
    np.testing.assert_allclose(spec.frame(), Rotation.from_rotvec(a * e).as_matrix(), atol=1e-15)
    # after an orientation the angle turns about the frame's own axis: A exp(a [e]x)
    rpy = (0.1, -0.2, 0.7)
    spec = _nl(angle="30 deg", angle_axis=axis, orientation={"rpy": list(rpy)})
    A = Rotation.from_euler("ZYX", rpy[::-1]).as_matrix()
    np.testing.assert_allclose(spec.frame(), A @ Rotation.from_rotvec(a * e).as_matrix(), atol=1e-14)
    # the turned frame's axis is unchanged, and the next axis (cyclic) goes towards the one after
    col = spec.frame()
    A_e = A @ e
    np.testing.assert_allclose(col[:, "xyz".index(axis)], A_e, atol=1e-14)
    nxt, aft = ("xyz".index(axis) + 1) % 3, ("xyz".index(axis) + 2) % 3
    assert col[:, nxt] @ A[:, aft] == pytest.approx(math.sin(a), abs=1e-14)


# -- the rig measures the element's own law, in every direction --------------------------------

@pytest.mark.parametrize("d", DIRS)
@pytest.mark.parametrize("family", ["bushing", "nonlinear_bushing"])
def test_rig_linear_law_every_direction(d, family):
    k, c = 7.0e5, 900.0
    ks, kr = _six(d, k)
    cs, cr = _six(d, c)
    fields = {"stiffness": ks, "rot_stiffness": kr, "damping": cs, "rot_damping": cr}
    if family == "bushing":
        spec = BushingSpec.model_validate({"type": "bushing", "i": "ground", "j": "b",
                                           "position": [0, 0, 0], **fields})
    else:
        spec = _nl(**fields)
    r = sine_test(spec, d, X, F)
    K = complex(k, W * c)
    assert r.K.real == pytest.approx(K.real, rel=1e-9)
    assert r.K.imag == pytest.approx(K.imag, rel=1e-9)
    assert r.loss_angle == pytest.approx(math.atan2(W * c, k), abs=1e-9)
    np.testing.assert_allclose(r.force, k * r.x + c * X * W * np.cos(W * r.t), rtol=1e-9, atol=1e-9)


CURVE_X = [-3e-3, -1e-3, 0.0, 0.5e-3, 1.5e-3, 3e-3]
CURVE_F = [-2500.0, -600.0, 0.0, 450.0, 1900.0, 5200.0]      # asymmetric: f(-x) != -f(x)


@pytest.mark.parametrize("d", DIRS)
def test_rig_curve_law_every_direction(d):
    r = sine_test(_nl({d: {"curve": {"x": CURVE_X, "f": CURVE_F}}}), d, X, F)
    f = PchipInterpolator(CURVE_X, CURVE_F)
    np.testing.assert_allclose(r.force, f(r.x), rtol=1e-9, atol=1e-9)
    # describing function of the static curve: fundamental of f(X sin wt) over X
    th = 2 * math.pi * np.arange(4000) / 4000
    K = np.mean(f(X * np.sin(th)) * np.exp(-1j * th)) / np.mean(X * np.sin(th) * np.exp(-1j * th))
    assert r.K.real == pytest.approx(K.real, rel=1e-6)
    assert abs(r.loss_angle) < 1e-9


def _bouc_wen_reference(bw, settle=3, samples=400):
    """Force of alpha k x + (1 - alpha) k z along x = X sin(w t), z from rest, at the rig's samples."""
    k, alpha, A, beta, gamma, n = (bw[key] for key in ("k", "alpha", "A", "beta", "gamma", "n"))
    T = 1.0 / F

    def rhs(t, z):
        xd = X * W * math.cos(W * t)
        az = abs(z[0])
        return [A * xd - beta * abs(xd) * az ** (n - 1) * z[0] - gamma * xd * az ** n]
    t = settle * T + np.arange(samples) * (T / samples)
    sol = solve_ivp(rhs, (0.0, (settle + 1) * T), [0.0], method="Radau", t_eval=t, rtol=1e-11,
                    atol=1e-14, max_step=T / 200)
    x = X * np.sin(W * t)
    return alpha * k * x + (1 - alpha) * k * sol.y[0]


BW = dict(k=4e5, alpha=0.25, A=1.0, beta=6e5, gamma=2e5, n=2.0)    # yields at 1.1e-3 (m or rad)


@pytest.mark.parametrize("d", DIRS)
def test_rig_bouc_wen_law_every_direction(d):
    r = sine_test(_nl({d: {"bouc_wen": BW}}), d, X, F)
    ref = _bouc_wen_reference(BW)
    np.testing.assert_allclose(r.force, ref, rtol=0, atol=1e-6 * np.max(np.abs(ref)))
    ph = np.exp(-1j * W * r.t)
    K = complex(np.sum(ref * ph) / np.sum(r.x * ph))
    assert abs(r.K - K) < 1e-6 * abs(K)
    assert r.loss_angle == pytest.approx(math.atan2(K.imag, K.real), abs=1e-6)
    assert r.loss_angle > 0.1          # a real hysteresis loop, not a spring


def test_bouc_wen_loop_in_ry_equals_rx_and_rz():
    loops = {d: sine_test(_nl({d: {"bouc_wen": BW}}), d, X, F) for d in ("rx", "ry", "rz")}
    for d in ("ry", "rz"):
        np.testing.assert_allclose(loops[d].x, loops["rx"].x, rtol=0, atol=0)
        np.testing.assert_allclose(loops[d].force, loops["rx"].force, rtol=1e-9, atol=1e-9)
        assert loops[d].energy == pytest.approx(loops["rx"].energy, rel=1e-9)


DYN = {"a0": 8e5, "a1": 2400.0, "b0": 1.0, "b1": 1.5e-3}


@pytest.mark.parametrize("d", DIRS)
def test_rig_dynamic_stiffness_law_every_direction(d):
    r = sine_test(_nl({d: {"dynamic": DYN}}), d, X, F)
    s = 1j * W
    K = (DYN["a0"] + DYN["a1"] * s) / (DYN["b0"] + DYN["b1"] * s)
    assert r.K.real == pytest.approx(K.real, rel=1e-6)
    assert r.K.imag == pytest.approx(K.imag, rel=1e-6)
    assert r.loss_angle == pytest.approx(np.angle(K), abs=1e-6)
