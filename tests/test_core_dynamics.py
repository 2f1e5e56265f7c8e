"""Conservation laws, closed-form periods and convergence orders of the multibody core."""

import numpy as np
import pytest
from core_models import bushing_energy, chain, kinetic_energy
from scipy.special import ellipk

from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import simulate


def _final(res):
    return np.asarray(res.metadata["final_state"])


def _free_body(w=(0.3, 4.0, 0.2)):
    return Model.model_validate({"gravity": [0, 0, 0], "bodies": {"b": {
        "mass": 2.0, "inertia": [0.1, 0.2, 0.3], "com": [0, 0, 0], "angular_velocity": list(w)}}})


def _angular_momentum(cm, y):
    L = np.zeros(3)
    bp = cm.M.bodies
    from judder.mbs.rotations import quat_matrix
    for b in range(cm.nb):
        o = 13 * b
        R = quat_matrix(y[o + 3:o + 7])
        J = bp[b, 1:10].reshape(3, 3)
        L += bp[b, 0] * np.cross(y[o:o + 3], y[o + 7:o + 10]) + R @ (J @ y[o + 10:o + 13])
    return L


def _linear_momentum(cm, y):
    bp = cm.M.bodies
    return sum(bp[b, 0] * y[13 * b + 7:13 * b + 10] for b in range(cm.nb))


def test_torque_free_body_energy_and_momentum_converge_at_order_two():
    """Near the unstable middle axis: energy and |L| drift, and the drift shrinks as h^2 (BDF2)."""
    cm = compile_model(_free_body())
    E0 = kinetic_energy(cm, cm.y0)
    L0 = _angular_momentum(cm, cm.y0)
    drifts = []
    for h in (2e-3, 1e-3, 5e-4):
        res = simulate(cm, t_end=2.0, step=h, output_rate=50)
        y = _final(res)
        dE = abs(kinetic_energy(cm, y) - E0) / E0
        dL = np.linalg.norm(_angular_momentum(cm, y) - L0) / np.linalg.norm(L0)
        drifts.append((dE, dL))
    dE = np.array([d[0] for d in drifts])
    dL = np.array([d[1] for d in drifts])
    assert dE[0] < 1e-2 and dL[0] < 1e-2
    order_E = np.log2(dE[:-1] / dE[1:])
    order_L = np.log2(dL[:-1] / dL[1:])
    assert np.all(order_E > 1.7), order_E
    assert np.all(order_L > 1.7), order_L


def test_free_chain_keeps_linear_and_angular_momentum():
    """Unanchored chain of bushings: internal forces cancel. The right-hand side gives a zero rate of
    linear and angular momentum to round-off, and BDF2 (linear multistep: preserves linear
    invariants) keeps the linear momentum to round-off over the run."""
    cm = compile_model(chain(n=6, gravity=(0, 0, 0), anchored=False, w0=(1.0, 2.0, -1.5), v0=(0.3, -0.2, 0.1),
                             spin=3.0, c=5.0, cr=0.5))
    y = cm.y0.copy()
    y[13 * 2 + 7:13 * 2 + 10] += [0.5, 0.0, -0.4]       # relative motion so the bushings work
    y[13 * 4 + 10:13 * 4 + 13] += [0.0, 2.0, 1.0]
    bp = cm.M.bodies
    from judder.mbs.rotations import quat_matrix
    yd = cm.f(0.0, y)
    dP = sum(bp[b, 0] * yd[13 * b + 7:13 * b + 10] for b in range(cm.nb))
    dL = np.zeros(3)
    for b in range(cm.nb):
        o = 13 * b
        R = quat_matrix(y[o + 3:o + 7])
        J = bp[b, 1:10].reshape(3, 3)
        w = y[o + 10:o + 13]
        # d/dt (R J w) = R (w x J w + J w')
        dL += bp[b, 0] * np.cross(y[o:o + 3], yd[o + 7:o + 10]) + R @ (np.cross(w, J @ w) + J @ yd[o + 10:o + 13])
    P0 = _linear_momentum(cm, y)
    assert np.abs(dP).max() < 1e-10 * max(1.0, np.abs(P0).max())
    assert np.abs(dL).max() < 1e-9
    res = simulate(cm, t_end=0.5, step=1e-3, output_rate=100, y0=y)
    y1 = _final(res)
    assert np.abs(_linear_momentum(cm, y1) - P0).max() < 1e-9
    # angular momentum is quadratic: not exact for BDF2, but small
    L0 = _angular_momentum(cm, y)
    assert np.linalg.norm(_angular_momentum(cm, y1) - L0) < 1e-2 * np.linalg.norm(L0)


@pytest.mark.parametrize("amp_deg", [5.0, 60.0])
def test_pendulum_on_spherical_joint_period(amp_deg):
    """Physical pendulum on a stiff spherical joint: period against the small-angle formula (small
    amplitude) and the elliptic-integral formula (large amplitude), within 0.5 %."""
    m, L, Ic = 2.0, 0.5, 0.01
    th = np.radians(amp_deg)
    com = [L * np.sin(th), 0.0, -L * np.cos(th)]
    model = Model.model_validate({
        "bodies": {"bob": {"mass": m, "inertia": [Ic, Ic, Ic], "com": com, "orientation": {"rpy": [0, -th, 0]}}},
        "elements": {"pivot": {"type": "joint", "kind": "spherical", "i": "ground", "j": "bob", "position": [0, 0, 0]}},
        "sensors": {"bob": {"type": "marker", "body": "bob", "point": com}}})
    cm = compile_model(model)
    g = 9.80665
    Ip = Ic + m * L ** 2
    T0 = 2 * np.pi * np.sqrt(Ip / (m * g * L))
    T_exact = 4 * np.sqrt(Ip / (m * g * L)) * ellipk(np.sin(th / 2) ** 2)
    res = simulate(cm, t_end=3.2 * T_exact, step=5e-4, output_rate=2000)
    x = res["bob.pos_x"]
    t = res.t
    s = np.sign(x)
    idx = np.flatnonzero(s[:-1] > s[1:])          # downward zero crossings of x
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    T = np.mean(np.diff(tc))
    ref = T0 if amp_deg < 10 else T_exact
    assert abs(T / ref - 1) < 5e-3, (T, ref, T0, T_exact)
    if amp_deg > 30:
        assert abs(T / T0 - 1) > 0.03   # the large-amplitude case really tests the nonlinearity


def test_undamped_bushing_energy_drift_vanishes_with_step():
    """Anisotropic bushings with finite rotations (about 0.5 rad): total energy drift shrinks at the
    method's order. A missing frame-rotation torque or SO(3) tangent map makes it plateau."""
    model = chain(n=3, gravity=(0, 0, 0), k=5e3, kr=5.0, w0=(10.0, -7.0, 8.0))
    cm = compile_model(model)
    E0 = kinetic_energy(cm, cm.y0) + bushing_energy(cm, 0.0, cm.y0)
    drifts = []
    for h in (1e-3, 5e-4, 2.5e-4):
        res = simulate(cm, t_end=1.0, step=h, output_rate=100, store_states=True)
        Y = np.column_stack([res[f"state.{n}"] for n in cm.state_names])
        rmax = max(np.abs(res["state.b0.q_x"]).max(), np.abs(res["state.b0.q_y"]).max())
        E = np.array([kinetic_energy(cm, y) + bushing_energy(cm, t, y) for t, y in zip(res.t, Y)])
        drifts.append(np.abs(E - E0).max() / E0)
    assert rmax > 0.2          # the rotations are finite (|q_vec| = sin(angle/2))
    d = np.array(drifts)
    assert d[0] < 0.05
    orders = np.log2(d[:-1] / d[1:])
    print(d, orders)
    assert np.all(orders > 1.8), (d, orders)


def test_fixed_step_matches_adaptive_reference_on_nonlinear_chain():
    """10 bodies hanging under gravity on anisotropic bushings, large swinging motion."""
    cm = compile_model(chain(n=10, c=2.0, cr=0.05, w0=(0.0, 0.0, 3.0)))
    ref = simulate(cm, t_end=0.4, method="radau", output_rate=100)
    fix = simulate(cm, t_end=0.4, step=1e-4, output_rate=100)
    yr, yf = _final(ref), _final(fix)
    pos = np.concatenate([np.arange(13 * b, 13 * b + 3) for b in range(cm.nb)])
    travel = np.abs(yr[pos] - cm.y0[pos]).max()
    assert travel > 0.05
    assert np.abs(yf[pos] - yr[pos]).max() < 2e-3 * travel
