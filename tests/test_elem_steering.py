"""Rack and pinion with backlash, universal-joint kinematics, column bearing, hands."""

import numpy as np
import pytest
from core_models import kinetic_energy
from steer_models import RP, cardan, joint_energy, mesh_state, outputs, rack_pinion

from judder.mbs.rotations import quat_matrix
from judder.solve.simulate import simulate

_state = mesh_state


def test_backlash_no_force_inside_gap_and_force_law_beyond():
    cm = rack_pinion()
    h = 0.125e-3
    K, n, C = 1e7 * h, 1.5, 5e3
    for q in (0.0, 0.5 * h, -0.99 * h, 0.999 * h):            # inside the gap: nothing
        for v in (0.0, 0.3, -0.3):
            o = outputs(cm, "rp", 0.0, _state(cm, x=-q, v=v))
            assert o["force"] == 0.0 and o["penetration"] == 0.0
    for q, qd in ((1.5 * h, 0.0), (2.0 * h, 0.01), (-1.7 * h, 0.0), (-2.5 * h, -0.02), (1.2 * h, -0.002)):
        for split in (0.0, 0.4, 1.0):        # share of q from the pinion turn vs the rack travel
            theta, x = split * q / RP, -(1 - split) * q
            y = _state(cm, theta=theta, x=x, w=split * qd / RP, v=-(1 - split) * qd)
            o = outputs(cm, "rp", 0.0, y)
            r = (abs(q) - h) / h
            mag = max(K * r ** n + C * np.sign(q) * qd * r ** (n + 1), 0.0)
            assert o["dx"] == pytest.approx(q, rel=1e-9)
            assert o["force"] == pytest.approx(np.sign(q) * mag, rel=1e-7)
            yd = cm.f(0.0, y)      # rack pushed along +q's sign, pinion torqued back by -R_p F
            assert yd[cm.state_index("rack.v_x")] * 3.0 == pytest.approx(o["force"], rel=1e-6, abs=1e-6)
            assert yd[cm.state_index("pinion.w_z")] * 2 * RP ** 2 == pytest.approx(-RP * o["force"],
                                                                                   rel=1e-6, abs=1e-9)
    # a separating tooth never pulls
    assert outputs(cm, "rp", 0.0, _state(cm, x=-1.01 * h, v=30.0))["force"] == 0.0
    # the paper's Table 2 values stay reachable: K = 100 N, C = 20 N s/m
    cmp = rack_pinion(mesh={"K": 100.0, "C": 20.0, "n": 1.0})
    assert outputs(cmp, "rp", 0.0, _state(cmp, x=-2 * h))["force"] == pytest.approx(100.0)


def _mesh_energy(o, K=1e7 * 0.125e-3, n=1.5, h=0.125e-3):
    return K * h / (n + 1) * (o["penetration"] / h) ** (n + 1)


def test_undamped_rattle_through_the_gap_conserves_energy():
    cm = rack_pinion(mesh={"C": 0.0}, joint_damping=False, rack_v=0.02)
    res = simulate(cm, t_end=0.06, step=1e-5, output_rate=20000, method="bdf2", store_states=True)
    Y = np.column_stack([res[f"state.{s}"] for s in cm.state_names])
    E = []
    for t, y in zip(res.t, Y):
        o = outputs(cm, "rp", t, y)
        E.append(kinetic_energy(cm, y) + _mesh_energy(o) + joint_energy(cm, t, y))
    E = np.asarray(E)
    pen = np.asarray(res["rp.penetration"])
    contacts = np.count_nonzero(np.diff((pen > 0).astype(int)) == 1)
    assert contacts >= 4, contacts               # several impacts on both flanks
    assert np.ptp(E) / E[0] < 2e-3, np.ptp(E) / E[0]


def test_long_rattle_with_thousands_of_contact_changes_steps_without_failures():
    """Rack shaken at 60 Hz against a pinion on a torsion spring: the teeth separate and hit again
    every half period for 10 s (about 3200 contact changes). At h = 50 us (11 steps per impact of
    the 460 Hz mesh mode) BDF2 needs no step reduction; its simplified Newton fails on some contact
    onsets with the Jacobian of the open gap and recovers by refreshing it (counted as
    newton_failures, about one per four contact changes)."""
    extra = {"tb": {"type": "bushing", "i": "ground", "j": "pinion", "position": [0, 0, 0],
                    "rot_stiffness": [0, 0, 30.0], "rot_damping": [0, 0, 0.02]},
             "tie": {"type": "spring_damper", "i": "ground", "j": "rack", "point_i": [-0.3, 0, 0],
                     "point_j": [0, 0, 0], "stiffness": 2e5, "damping": 50.0},
             "shake": {"type": "force", "body": "rack", "point": [0, 0, 0], "direction": [1, 0, 0],
                       "input": "f"}}
    inputs = {"f": {"dimension": "force", "signal": {"type": "sine", "amplitude": 150.0, "frequency": 60.0}}}
    cm = rack_pinion(extra=extra, inputs=inputs)
    res = simulate(cm, t_end=10.0, step=5e-5, output_rate=5000, method="bdf2")
    st = res.metadata["stats"]
    pen = np.asarray(res["rp.penetration"])
    changes = np.count_nonzero(np.diff((pen > 0).astype(int)))
    print("contact changes", changes, st)
    assert changes > 3000, changes
    assert st["step_reductions"] == 0, st
    # a Newton failure here is a Jacobian refresh at a tooth impact, and the step then succeeds: at
    # most one per contact change (the integrator keeps its Jacobian through slow convergence, which
    # is cheaper on the full car); no step is ever reduced
    assert st["newton_failures"] < 1.0 * changes, st
    assert 300.0 < np.abs(res["rp.force"]).max() < 1000.0     # real impacts, no blow-up


@pytest.mark.parametrize("beta_deg", [20.0, 35.0])
def test_universal_joint_follows_the_cardan_relation(beta_deg):
    beta = np.radians(beta_deg)
    cm = cardan(beta)
    res = simulate(cm, t_end=1.0, step=5e-4, output_rate=500, method="bdf2", store_states=True)
    R02 = cm.model.bodies["s2"].orientation.matrix()
    phi1, phi2 = [], []
    for k in range(len(res.t)):
        q1 = [res[f"state.s1.q_{c}"][k] for c in "wxyz"]
        q2 = [res[f"state.s2.q_{c}"][k] for c in "wxyz"]
        R1 = quat_matrix(np.asarray(q1))
        R2 = R02.T @ quat_matrix(np.asarray(q2))
        phi1.append(np.arctan2(R1[2, 1], R1[1, 1]))
        phi2.append(np.arctan2(R2[2, 1], R2[1, 1]))
    phi1, phi2 = np.unwrap(phi1), np.unwrap(phi2)
    assert phi1[-1] > 9.0                    # the input made more than a full turn (10 rad/s)
    # angles from the yokes' in-plane position: tan(psi2) = tan(psi1) / cos(beta)
    psi1 = phi1 + np.pi / 2
    expect = np.unwrap(np.arctan2(np.sin(psi1), np.cos(psi1) * np.cos(beta))) - np.pi / 2
    err = np.abs(phi2 - expect)
    assert err.max() < 2e-3, err.max()
    # and the output really oscillates (not just a 1:1 copy of the input)
    assert np.abs(phi2 - phi1).max() > 0.5 * np.abs(expect - phi1).max() > 0.01


def _wheel(elements, inputs=None, w0=0.0, sensors=None):
    """A steering wheel (J = 0.04 kg m^2 about z) on a revolute bearing to ground."""
    from judder.mbs.compile import compile_model
    from judder.model.schema import Model
    els = {"bear": {"type": "joint", "kind": "revolute", "i": "ground", "j": "sw", "position": [0, 0, 0]}}
    els.update(elements)
    return compile_model(Model.model_validate({
        "gravity": [0, 0, 0], "inputs": inputs or {},
        "bodies": {"sw": {"mass": 1.5, "inertia": [0.02, 0.02, 0.04], "com": [0, 0, 0],
                          "angular_velocity": [0, 0, w0]}},
        "elements": els, "sensors": sensors or {}}))


def test_column_friction_decelerates_at_coulomb_rate_and_end_stop_holds():
    col = {"type": "column_bearing", "i": "ground", "j": "sw", "position": [0, 0, 0], "friction_torque": 0.5}
    cm = _wheel({"col": col}, w0=2.0, sensors={"c": {"type": "element", "element": "col"}})
    res = simulate(cm, t_end=0.3, step=5e-4, output_rate=1000)
    w = np.asarray(res["c.rate"])
    k = np.searchsorted(res.t, 0.08)
    assert w[k] == pytest.approx(2.0 - 0.5 / 0.04 * 0.08, rel=0.01)     # 12.5 rad/s^2
    assert abs(w[-1]) < 0.01                                            # stopped (within w_s)
    assert res["c.angle"][-1] == pytest.approx(2.0 ** 2 / (2 * 12.5), rel=0.02)
    # end stop at +0.5 rad under 100 N*m: overtravel p with 1e5 p^2 + 1e6 p^3 = 100
    stop = dict(col, stop_angles=[-0.5, 0.5])
    push = {"type": "torque", "body": "sw", "direction": [0, 0, 1], "value": 100.0}
    cm = _wheel({"col": stop, "push": push}, sensors={"c": {"type": "element", "element": "col"}})
    res = simulate(cm, t_end=0.5, step=5e-4, output_rate=1000)
    p = np.roots([1e6, 1e5, 0.0, -100.0])
    p = float(p[np.isreal(p) & (p.real > 0)].real[0])
    assert res["c.angle"][-1] == pytest.approx(0.5 + p, abs=1e-4)
    assert res["c.stop_torque"][-1] == pytest.approx(-100.0, rel=1e-3)
    assert res["c.angle"].max() < 0.5 + 3 * p                            # no run-through


def test_hands_held_and_prescribed():
    hands = {"type": "hands", "i": "ground", "j": "sw", "position": [0, 0, 0], "mode": "held"}
    push = {"type": "torque", "body": "sw", "direction": [0, 0, 1], "value": 4.0}
    cm = _wheel({"h": hands, "push": push}, sensors={"h": {"type": "element", "element": "h"}})
    res = simulate(cm, t_end=1.5, step=1e-3, output_rate=100)
    assert res["h.angle"][-1] == pytest.approx(4.0 / 40.0, rel=1e-3)      # k = 40 N*m/rad
    cmd = {"a": {"dimension": "angle", "signal": {"type": "sine", "amplitude": 0.2, "frequency": 2.0}}}
    servo = dict(hands, mode="prescribed", input="a")
    cm = _wheel({"h": servo}, inputs=cmd, sensors={"h": {"type": "element", "element": "h"}})
    res = simulate(cm, t_end=1.0, step=5e-4, output_rate=1000)
    sel = res.t > 0.2
    t, w = res.t[sel], 4 * np.pi
    A = np.column_stack([np.sin(w * t), np.cos(w * t)])
    (a1, b1), (a0, b0) = (np.linalg.lstsq(A, np.asarray(res[c])[sel], rcond=None)[0]
                          for c in ("h.angle", "h.command"))
    H = complex(b1, -a1) / complex(b0, -a0)
    H0 = 1e4 / (1e4 + 50.0 * 1j * w - 0.04 * w ** 2)      # servo k_s, c_s on the wheel inertia
    assert abs(H) == pytest.approx(abs(H0), abs=1e-3) and abs(H) == pytest.approx(1.0, abs=0.01)
    assert np.angle(H) == pytest.approx(np.angle(H0), abs=1e-3)   # the c_s / k_s = 5 ms lag
    # the servo torque is the inertia torque J phi'' of the sine: 0.04 * 0.2 * (4 pi)^2 = 1.26 N*m
    assert np.abs(res["h.torque"][sel]).max() == pytest.approx(0.04 * 0.2 * (4 * np.pi) ** 2, rel=0.03)
