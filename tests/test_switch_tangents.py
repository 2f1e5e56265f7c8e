"""Switching laws in the Newton matrix (tangents.tangent_*): the rack-and-pinion mesh's slopes, the
rank-one update of the factorised matrix, and a run with and without it."""

import numpy as np
import pytest
from steer_models import mesh_state, outputs

from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import SolverOptions, _run_fixed, newton_workspace, output_times, simulate

H = 0.125e-3            # half the default backlash


def _model(jacobian="grouped", rack_v=0.0):
    """steer_models.rack_pinion with the grouped Jacobian (the tracked laws' dq/dy come from it)."""
    from steer_models import rack_pinion
    cm = rack_pinion(rack_v=rack_v)
    return compile_model(cm.model, jacobian=jacobian)


_state = mesh_state


@pytest.mark.parametrize("q, qd", [(1.5 * H, 0.0), (2.0 * H, 0.01), (-1.7 * H, -0.02), (1.2 * H, -0.002)])
def test_the_mesh_reports_the_slopes_of_its_force_law(q, qd):
    cm = _model()
    y = _state(cm, x=-q, v=-qd)
    o = outputs(cm, "rp", 0.0, y)
    eps = 1e-9
    fq = (outputs(cm, "rp", 0.0, _state(cm, x=-q - eps, v=-qd))["force"]
          - outputs(cm, "rp", 0.0, _state(cm, x=-q + eps, v=-qd))["force"]) / (2 * eps)
    fv = (outputs(cm, "rp", 0.0, _state(cm, x=-q, v=-qd - 1e-6))["force"]
          - outputs(cm, "rp", 0.0, _state(cm, x=-q, v=-qd + 1e-6))["force"]) / 2e-6
    assert o["dx_rate"] == pytest.approx(qd, abs=1e-12)
    assert o["mesh_stiffness"] == pytest.approx(fq, rel=1e-5)
    assert o["mesh_damping"] == pytest.approx(fv, rel=1e-5)
    assert o["mesh_stiffness"] > 0


def _newton_setup(cm, y0, beta):
    code = cm.code
    W = cm.work()
    du = np.zeros(0)
    f0 = np.empty(cm.n)
    NW = newton_workspace(cm)
    J = np.zeros((cm.n, cm.n))
    code.f_eval(0.0, y0, cm.M, W, du, f0)
    code.tangent_pending(W, NW)
    code.jacobian(0.0, y0, cm.M, W, du, f0, cm.typ, cm.cptr, cm.cidx, cm.rptr, cm.ridx, cm.JG, J)
    code.tangent_renewed(0.0, y0, cm.M, W, du, f0, J, NW, cm.JG, np.zeros(0, dtype=np.int64), True)
    code.schur_factor(J, beta, cm.nb, NW)
    code.tangent_factored(cm.nb, NW, cm.JG)
    return W, NW


@pytest.mark.parametrize("q1", [2.5 * H, 1.1 * H, 0.5 * H])    # deeper, barely in contact, in the gap
def test_the_rank_one_update_gives_the_solve_with_the_present_slopes(q1):
    cm = _model()
    beta = 2 * 5e-4 / 3
    y0 = _state(cm, x=-1.4 * H)                       # in contact: the Jacobian's slopes
    W, NW = _newton_setup(cm, y0, beta)
    assert NW.tgK[0, 3] == 1.0 and NW.tgK[0, 0] > 0   # B taken
    y1 = _state(cm, x=-q1, v=-0.003)
    J1 = cm.jacobian(0.0, y1)
    rng = np.random.default_rng(3)
    r = rng.standard_normal(cm.n) * cm.sc * 1e3
    exact = np.linalg.solve(np.eye(cm.n) - beta * J1, r)
    plain = r.copy()
    cm.code.schur_solve(plain, cm.nb, NW)
    corrected = plain.copy()
    cm.code.f_eval(0.0, y1, cm.M, W, np.zeros(0), np.empty(cm.n))   # the outputs at y1 in W
    cm.code.tangent_correct(corrected, W, NW, cm.JG, beta)
    err_plain = np.linalg.norm((plain - exact) / cm.sc)
    err_corr = np.linalg.norm((corrected - exact) / cm.sc)
    assert err_plain > 1e-2 * np.linalg.norm(exact / cm.sc)           # the slope change matters
    assert err_corr < 1e-3 * err_plain


def test_a_rattling_mesh_moves_the_same_with_fewer_renewals():
    cm = _model(rack_v=0.05)
    ts, h = output_times(0.0, 0.08, 2e-4, 5000.0)
    res = {}
    for on in (False, True):
        out, Y, st = _run_fixed(cm, ts, h, 2, cm.y0, SolverOptions(switch_tangents=on), True, False)
        res[on] = (Y, st)
    (Y0, s0), (Y1, s1) = res[False], res[True]
    ix = cm.state_index("rack.r_x")
    amp = np.ptp(Y0[:, ix])
    assert amp > 2 * H                                     # it crosses the gap
    assert np.max(np.abs(Y1[:, ix] - Y0[:, ix])) < 1e-3 * amp
    renew = {on: s["jacobians"] + s["partial_jacobians"] for on, (_, s) in res.items()}
    assert renew[True] < renew[False]
    assert s1["newton_failures"] <= s0["newton_failures"]


def _column(phi, w):
    cm = compile_model(Model.model_validate({
        "gravity": [0, 0, 0],
        "bodies": {"wheel": {"mass": 1.5, "inertia": [0.02, 0.02, 0.04], "com": [0, 0, 0]}},
        "elements": {
            "shaft": {"type": "joint", "kind": "revolute", "i": "ground", "j": "wheel", "position": [0, 0, 0]},
            "cb": {"type": "column_bearing", "i": "ground", "j": "wheel", "position": [0, 0, 0],
                   "friction_torque": 0.3, "viscous": 0.01, "stop_angles": [-0.1, 0.1]}}}))
    y = cm.y0.copy()
    y[cm.state_index("cb.angle")] = phi
    y[cm.state_index("wheel.w_z")] = w
    return cm, y


@pytest.mark.parametrize("phi, w", [(0.0, 0.004), (0.0, -0.03), (0.1002, 0.2), (-0.13, -0.05), (0.05, 0.0)])
def test_the_column_bearing_reports_the_slopes_of_its_torque(phi, w):
    def torque(p, v):
        cm, y = _column(p, v)
        return outputs(cm, "cb", 0.0, y)
    o = torque(phi, w)
    dp, dw = 1e-7, 1e-7
    assert o["stiffness"] == pytest.approx((torque(phi + dp, w)["torque"] - torque(phi - dp, w)["torque"]) / (2 * dp),
                                           rel=1e-5, abs=1e-6)
    assert o["damping"] == pytest.approx((torque(phi, w + dw)["torque"] - torque(phi, w - dw)["torque"]) / (2 * dw),
                                         rel=1e-5, abs=1e-6)
    assert o["damping"] < 0               # friction and stop damping oppose the rate


def _hardening_block() -> Model:
    """A 2 kg block on a hardening bush (2e4 N/m plus 4e8 N/m^3), pushed by a ramp to 3 kN over a
    second with a 40 Hz, 200 N shake: its stiffness grows fivefold, slowly enough that Newton is
    never slow enough at one step to renew the Jacobian."""
    xs = np.linspace(-0.02, 0.02, 21)
    f = 2e4 * xs + 4e8 * xs ** 3
    push = {"type": "force", "body": "block", "point": [0, 0, 0], "direction": [1, 0, 0]}
    return Model.model_validate({
        "name": "hardening", "gravity": [0, 0, 0],
        "bodies": {"block": {"mass": 2.0, "inertia": [0.01, 0.01, 0.01], "com": [0, 0, 0]}},
        "inputs": {"push": {"dimension": "force",
                            "signal": {"type": "table", "t": [0.0, 1.0], "values": [0.0, 3000.0]}},
                   "shake": {"dimension": "force", "signal": {"type": "sine", "amplitude": 200.0, "frequency": 40.0}}},
        "elements": {
            "bush": {"type": "nonlinear_bushing", "i": "ground", "j": "block", "position": [0, 0, 0],
                     "stiffness": [2e4, 2e5, 2e5], "rot_stiffness": [2e3, 2e3, 2e3], "damping": [20, 200, 200],
                     "rot_damping": [2, 2, 2], "directions": {"x": {"curve": {"x": xs.tolist(), "f": f.tolist()}}}},
            "push": {**push, "input": "push"}, "shake": {**push, "input": "shake"}},
        "sensors": {"block": {"type": "body", "body": "block"}}})


def test_a_drifting_newton_renews_its_jacobian():
    """A Jacobian gone stale by a slow change of stiffness costs iterations without ever making
    Newton slow enough for a renewal; the drift rule renews it (docs/architecture.md)."""
    runs = {d: simulate(_hardening_block(), t_end=1.0, step=5e-4, output_rate=2000,
                        options=SolverOptions(renew_on_drift=d)) for d in (0.0, 0.5)}
    s0, s1 = (runs[d].metadata["stats"] for d in (0.0, 0.5))
    assert s1["newton_iterations"] < 0.92 * s0["newton_iterations"], (s0, s1)
    assert s1["factorisations"] > s0["factorisations"]
    # the same motion to a small part of the step's own error (the h/2 run's difference; the 40 Hz
    # shake at 80 steps a period: 20 % of the amplitude in phase)
    half = simulate(_hardening_block(), t_end=1.0, step=2.5e-4, output_rate=2000)
    x0, x1, xh = (r["block.pos_x"] for r in (runs[0.0], runs[0.5], half))
    assert np.abs(x1 - x0).max() < 0.1 * np.abs(xh - x0).max()


FF, VS = 120.0, 1e-3      # rack friction [N] and its regularising velocity [m/s]


def _friction_model(rack_v=0.0):
    """The mesh model with rack friction: a second tracked law on the element (its own force
    direction: along the rack only, no pinion torque)."""
    from steer_models import rack_pinion
    cm = rack_pinion(rack_v=rack_v, mesh={"friction_force": FF, "friction_velocity": VS})
    return compile_model(cm.model, jacobian="grouped")


@pytest.mark.parametrize("v", [0.0, 0.4 * VS, -1.5 * VS, 4 * VS])
def test_the_rack_friction_reports_its_rate_and_slope(v):
    cm = _friction_model()
    assert cm.tangents.shape[0] == 2 and cm.tangents[1, 3] == -1      # no slope in the travel
    o = outputs(cm, "rp", 0.0, _state(cm, x=-1.4 * H, v=v))
    dv = 1e-8
    fd = (outputs(cm, "rp", 0.0, _state(cm, x=-1.4 * H, v=v + dv))["friction"]
          - outputs(cm, "rp", 0.0, _state(cm, x=-1.4 * H, v=v - dv))["friction"]) / (2 * dv)
    assert o["rack_rate"] == pytest.approx(v, abs=1e-15)
    assert o["friction_slope"] == pytest.approx(fd, rel=1e-5)
    assert o["friction_slope"] < 0


@pytest.mark.parametrize("v1", [3 * VS, VS])     # broken away; half way down the slope
def test_the_update_gives_the_solve_with_the_frictions_present_slope(v1):
    cm = _friction_model()
    beta = 2 * 5e-4 / 3
    y0 = _state(cm, x=-1.4 * H, v=0.0)                   # stuck: the steepest slope, F_f / v_s
    W, NW = _newton_setup(cm, y0, beta)
    assert NW.tgK[1, 3] == 1.0 and NW.tgK[1, 1] == pytest.approx(-FF / VS)
    y1 = _state(cm, x=-1.4 * H, v=v1)
    J1 = cm.jacobian(0.0, y1)
    r = np.random.default_rng(5).standard_normal(cm.n) * cm.sc * 1e3
    exact = np.linalg.solve(np.eye(cm.n) - beta * J1, r)
    plain = r.copy()
    cm.code.schur_solve(plain, cm.nb, NW)
    corrected = plain.copy()
    cm.code.f_eval(0.0, y1, cm.M, W, np.zeros(0), np.empty(cm.n))
    cm.code.tangent_correct(corrected, W, NW, cm.JG, beta)
    err_plain = np.linalg.norm((plain - exact) / cm.sc)
    err_corr = np.linalg.norm((corrected - exact) / cm.sc)
    assert err_plain > 1e-2 * np.linalg.norm(exact / cm.sc)
    assert err_corr < 1e-3 * err_plain


def test_a_rack_sliding_through_its_friction_moves_as_the_reference_with_fewer_renewals():
    """A rack pushed to and fro by a sine force through its stick band (the realistic car's yoke
    friction), the mesh without backlash: with the friction tracked, the motion of a reference run
    (the law untracked, every step iterated, quarter steps, Newton scales / 100) with fewer
    Jacobians and failures than the untracked run iterated to the same tolerance. (Untracked, the
    first iterate accepted across the switches gave a rate swing three times the reference's: the
    acceptance watches the tracked laws only; docs/architecture.md.)"""
    from steer_models import rack_pinion
    force = {"f": {"type": "force", "body": "rack", "point": [0, 0, 0], "direction": [1, 0, 0], "input": "push"}}
    rig = rack_pinion(mesh={"friction_force": FF, "friction_velocity": VS, "backlash": 0.0}, extra=force,
                      inputs={"push": {"dimension": "force",
                                       "signal": {"type": "sine", "amplitude": 150.0, "frequency": 18.0}}})
    cm = compile_model(rig.model, jacobian="grouped")
    iv = cm.state_index("rack.v_x")

    def run(h, scale=1.0, **opt):
        ts, hh = output_times(0.0, 0.2, h, 2000.0)
        sc = cm.sc
        cm.sc = sc * scale
        try:
            _, Y, st = _run_fixed(cm, ts, hh, 2, cm.y0, SolverOptions(**opt), True, False)
        finally:
            cm.sc = sc
        return Y[:, iv], st
    ref, _ = run(1.25e-4, 0.01, switch_tangents=False, accept_first=False)
    tracked, s1 = run(5e-4)
    plain, s0 = run(5e-4, switch_tangents=False, accept_first=False)
    swing = np.ptp(ref)
    assert swing > 50 * VS                                  # it slides both ways through the band
    assert np.max(np.abs(tracked - ref)) < 0.05 * swing
    assert np.max(np.abs(plain - ref)) < 0.05 * swing
    assert s1["jacobians"] + s1["partial_jacobians"] < s0["jacobians"] + s0["partial_jacobians"]
    assert s1["newton_failures"] < s0["newton_failures"]
