"""Rotary valve, supply node and the chambers they join (hydraulic power steering): the bridge's
closed-form pressure split at zero flow, continuity at every node, the blocked rack's pressure
build-up and the relief valve, and the small-signal servo impedance at the pinion against the
valve coefficients (Merritt's K_q, K_c) from piston area and torsion-bar stiffness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from judder.elements.hydraulic_valve import area
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.linearize import linearize
from judder.solve.simulate import simulate

Q_P = 7e-3 / 60              # pump flow, m^3/s
RHO, CD = 870.0, 0.7
C = CD * math.sqrt(2 / RHO)
G, U, LEAK, EPS = 6.08e-5, math.radians(4.2), 1e-8, math.radians(0.05)
V, B, VS, BS = 8e-5, 7e8, 8e-5, 5e8
P_T = 0.05e6                 # tank (gauge), so the tank side is not at zero
A_P, R_P, K_T, C_T = 9e-4, 8.5e-3, 2 * 180 / math.pi, 0.05


def A(theta):
    return area(theta, G, U, LEAK, EPS)


def _valve(i, j, relief=9e6):
    return {
        "valve": {"type": "hydraulic_valve", "i": i, "j": j, "position": [0, 0, 0], "supply": "sup",
                  "left": "cl", "right": "cr", "area_gradient": G, "underlap": U, "leak_area": LEAK,
                  "smoothing": EPS, "discharge_coefficient": CD, "density": RHO, "tank_pressure": P_T},
        "sup": {"type": "hydraulic_supply", "volume": VS, "bulk_modulus": BS, "pump_flow": Q_P,
                "relief_pressure": relief, "tank_pressure": P_T, "pressure": 0.35e6},
        "cl": {"type": "hydraulic_chamber", "volume": V, "bulk_modulus": B, "pressure": 0.2e6},
        "cr": {"type": "hydraulic_chamber", "volume": V, "bulk_modulus": B, "pressure": 0.2e6},
    }


SENSORS = {k: {"type": "element", "element": k} for k in ("valve", "sup", "cl", "cr")}


def blocked(relief=9e6) -> Model:
    """The valve between ground and a free shaft (no forces on it: it keeps the twist it starts
    with), its chambers without pistons: the rack blocked, zero load flow."""
    return Model.model_validate({
        "name": "bridge", "gravity": [0, 0, 0],
        "bodies": {"shaft": {"mass": 1.0, "inertia": [1e-3, 1e-3, 1e-3], "com": [0, 0, 0]}},
        "elements": _valve("ground", "shaft", relief), "sensors": SENSORS})


def twisted(cm, theta, y=None):
    y = (cm.y0 if y is None else y).copy()
    o = cm.body_slice("shaft").start
    y[o + 3:o + 7] = (math.cos(theta / 2), 0, 0, math.sin(theta / 2))
    return y


def steady(cm, theta, t_end=0.5):
    """Settled pressures at a twist (the slowest node, near closure at 3 deg, takes ~50 ms)."""
    r = simulate(cm, t_end=t_end, step=2e-4, output_rate=100, y0=twisted(cm, theta), progress=False)
    return r, np.asarray(r.metadata["final_state"])


def pressures(cm, y):
    return [y[cm.state_index(f"{n}.pressure")] for n in ("sup", "cl", "cr")]


@pytest.mark.parametrize("deg", [0.0, 1.0, 2.5, -3.0])
def test_bridge_at_zero_flow_equals_closed_form(deg):
    """Turbulent orifices in series: (p_s - p_l) A1^2 = (p_l - p_t) A2^2 and the pump flow through
    the two branches, 2 c A1 A2 / sqrt(A1^2 + A2^2) sqrt(p_s - p_t) = Q (relief set out of reach)."""
    cm = compile_model(blocked(relief=200e6))
    th = math.radians(deg)
    _, y = steady(cm, th)
    ps, pl, pr = pressures(cm, y)
    a1, a2 = A(th), A(-th)
    # the flow into the valve: the pump's less the relief's below its cracking pressure (6e-6 of it)
    q = Q_P - dict(zip(cm.channel_names, cm.sensors(0.0, y)))["sup.relief_flow"]
    assert q == pytest.approx(Q_P, rel=1e-5)
    dps = (q * math.sqrt(a1 ** 2 + a2 ** 2) / (2 * C * a1 * a2)) ** 2
    assert ps - P_T == pytest.approx(dps, rel=1e-6)
    assert pl - P_T == pytest.approx(dps * a1 ** 2 / (a1 ** 2 + a2 ** 2), rel=1e-6)
    assert pr - P_T == pytest.approx(dps * a2 ** 2 / (a1 ** 2 + a2 ** 2), rel=1e-6)
    if deg == 0:
        assert ps - P_T == pytest.approx(RHO * q ** 2 / (4 * CD ** 2 * A(0.0) ** 2), rel=1e-6)


def test_continuity_at_every_node():
    """At any state (pressures off equilibrium, the shaft turning, a piston moving), each node's
    pressure rate is B/V times the net inflow the valve reports for it: supply Q_pump - relief -
    (S->L + S->R); left S->L - L->T - A dx/dt; right S->R - R->T + A dx/dt; and the four flows
    balance the pump's at steady state."""
    els = _valve("ground", "shaft")
    els["cyl"] = {"type": "hydraulic_cylinder", "i": "ground", "j": "rack", "point_i": [-0.3, 0, 0],
                  "point_j": [0, 0, 0], "area": A_P, "chamber": "cl", "opposite": "cr"}
    m = Model.model_validate({
        "gravity": [0, 0, 0], "elements": els, "sensors": {**SENSORS, "cyl": {"type": "element", "element": "cyl"}},
        "bodies": {"shaft": {"mass": 1.0, "inertia": [1e-3] * 3, "com": [0, 0, 0], "angular_velocity": [0, 0, 0.7]},
                   "rack": {"mass": 2.0, "inertia": [1e-3] * 3, "com": [0, 0, 0], "velocity": [0.05, 0, 0]}}})
    cm = compile_model(m)
    y = twisted(cm, math.radians(1.7))
    for n, p in (("sup", 2.1e6), ("cl", 1.3e6), ("cr", 0.4e6)):
        y[cm.state_index(f"{n}.pressure")] = p
    yd = cm.f(0.0, y)
    ch = dict(zip(cm.channel_names, cm.sensors(0.0, y)))
    q_sl, q_sr = ch["valve.flow_supply_left"], ch["valve.flow_supply_right"]
    q_lt, q_rt = ch["valve.flow_left_tank"], ch["valve.flow_right_tank"]
    xd = ch["cyl.velocity"]
    assert xd == pytest.approx(0.05, rel=1e-9) and min(q_sl, q_sr, q_lt, q_rt) > 0
    assert ch["sup.valve_flow"] == pytest.approx(q_sl + q_sr, rel=1e-12)
    rate = {n: yd[cm.state_index(f"{n}.pressure")] for n in ("sup", "cl", "cr")}
    assert rate["sup"] * VS / BS == pytest.approx(Q_P - ch["sup.relief_flow"] - q_sl - q_sr, rel=1e-9)
    assert rate["cl"] * V / B == pytest.approx(q_sl - q_lt - A_P * xd, rel=1e-9)
    assert rate["cr"] * V / B == pytest.approx(q_sr - q_rt + A_P * xd, rel=1e-9)
    # steady, rack blocked: what the pump delivers leaves through the two return orifices
    cmb = compile_model(blocked())
    r, yb = steady(cmb, math.radians(1.7))
    chb = dict(zip(cmb.channel_names, cmb.sensors(0.0, yb)))
    assert chb["valve.flow_left_tank"] + chb["valve.flow_right_tank"] == pytest.approx(
        Q_P - chb["sup.relief_flow"], rel=1e-6)
    assert chb["valve.flow_supply_left"] == pytest.approx(chb["valve.flow_left_tank"], rel=1e-6)


def test_blocked_rack_time_constant_from_volume_bulk_modulus_and_conductance():
    """A small twist on centre: the load pressure p_l - p_r settles with tau = V / (2 B K_c),
    K_c = c A_c / (2 sqrt(d)), d = (p_s - p_t)/2 the drop across each orifice (the common mode and
    the supply do not enter at first order, by symmetry). Eigenvalue of the linearisation exact,
    the simulated rise within 1 %."""
    cm = compile_model(blocked())
    _, y0 = steady(cm, 0.0)
    ps = pressures(cm, y0)[0]
    d = (ps - P_T) / 2
    Kc = C * A(0.0) / (2 * math.sqrt(d))
    tau = V / (2 * B * Kc)
    assert 1e-4 < tau < 1e-3                          # ~0.3 ms: the implicit states the brief asks for
    lam = np.linalg.eigvals(linearize(cm, y0, inputs=[], outputs=[]).A)
    assert np.min(np.abs(lam.real[lam.real < -1] + 1 / tau)) < 1e-6 / tau
    th = math.radians(0.05)
    r = simulate(cm, t_end=5e-3, step=1e-5, output_rate=1e5, y0=twisted(cm, th, y0), progress=False)
    dp = r.channels["valve.load_pressure"]
    final = dp[-1]
    t63 = np.interp(1 - math.exp(-1), dp / final, r.t)
    assert t63 == pytest.approx(tau, rel=1e-2)


def test_blocked_rack_build_up_rate_and_relief_cap():
    """Full twist on a blocked rack: the pump fills the supply and the left chamber at
    dp/dt = Q / (V_s / B_s + V / B) (the return orifice closed to its leak) until the relief valve
    opens; it then holds the supply within its gradient's overshoot (the whole pump flow 0.5 MPa
    over the cracking pressure)."""
    relief = 9e6
    cm = compile_model(blocked(relief))
    _, y0 = steady(cm, 0.0)
    r = simulate(cm, t_end=0.15, step=1e-4, output_rate=1e4, y0=twisted(cm, math.radians(6.0), y0),
                 progress=False)
    ps, pl = r.channels["sup.pressure"], r.channels["cl.pressure"]
    sel = (ps > 2e6) & (ps < 6e6)
    rate = np.polyfit(r.t[sel], ps[sel], 1)[0]
    assert rate == pytest.approx(Q_P / (VS / BS + V / B), rel=2e-2)
    assert ps.max() < relief + 0.5e6 and ps[-1] > relief
    assert r.channels["sup.relief_flow"][-1] == pytest.approx(Q_P, rel=2e-2)
    assert pl[-1] == pytest.approx(ps[-1], rel=1e-3)     # the open orifice: the chamber at supply


def servo() -> Model:
    """Pinion on a revolute joint, rack in a translational guide (x), a backlash-free stiff mesh, a
    torsion bar from the pinion to ground (the input shaft held), the valve on its twist, the
    double-acting cylinder on the rack, a torque input on the pinion."""
    els = _valve("pinion", "ground")                  # twist: the input (ground) ahead of the pinion
    els.update({
        # joints far stiffer than the car's (1e8 N/m): in series with the mesh they would soften
        # the servo's path by ~1 %
        "bearing": {"type": "joint", "kind": "revolute", "i": "ground", "j": "pinion", "position": [0, 0, 0],
                    "stiffness": 1e12, "rot_stiffness": 1e9},
        "guide": {"type": "joint", "kind": "translational", "i": "ground", "j": "rack", "position": [0, 0, 0],
                  "orientation": {"z_axis": [1, 0, 0]}, "stiffness": 1e12, "rot_stiffness": 1e9},
        "mesh": {"type": "rack_pinion", "i": "pinion", "j": "rack", "position": [0, 0, 0],
                 "orientation": {"z_axis": [0, 0, 1], "x_axis": [1, 0, 0]}, "pinion_radius": R_P,
                 "backlash": 0.0, "K": 1e7, "n": 1.0, "C": 0.0},            # 1e10 N/m
        "torsion_bar": {"type": "bushing", "i": "ground", "j": "pinion", "position": [0, 0, 0],
                        "rot_stiffness": [0, 0, K_T], "rot_damping": [0, 0, C_T]},
        "cyl": {"type": "hydraulic_cylinder", "i": "ground", "j": "rack", "point_i": [-0.3, 0, 0],
                "point_j": [0, 0, 0], "area": A_P, "chamber": "cl", "opposite": "cr"},
        "T": {"type": "torque", "body": "pinion", "direction": [0, 0, 1], "input": "T"},
    })
    return Model.model_validate({
        "gravity": [0, 0, 0], "elements": els, "inputs": {"T": {"dimension": "torque"}},
        "sensors": {**SENSORS, "mesh": {"type": "element", "element": "mesh"}},
        "bodies": {"pinion": {"mass": 0.4, "inertia": [2e-4, 2e-4, 2e-5], "com": [0, 0, 0]},
                   "rack": {"mass": 2.5, "inertia": [0.09, 5e-4, 0.09], "com": [0, 0, 0]}}})


def servo_impedance(s, ps, J):
    """Torque per pinion angle: inertia, torsion bar, and the servo r A (K_q + A r s) / (K_c + s V/(2B))."""
    d = (ps - P_T) / 2
    dA = G * 0.5 * (1 + U / math.sqrt(U * U + EPS * EPS))        # A'(0)
    Kq, Kc = 2 * C * dA * math.sqrt(d), C * A(0.0) / (2 * math.sqrt(d))
    return J * s ** 2 + C_T * s + K_T + R_P * A_P * (Kq + A_P * R_P * s) / (Kc + s * V / (2 * B)), Kq, Kc


def test_on_centre_servo_stiffness_and_damping_from_linearisation():
    from judder.analysis.linear import frf
    from judder.solve.statics import equilibrium
    cm = compile_model(servo())
    eq = equilibrium(cm, tol_force=1e-6)
    ps, pl, pr = pressures(cm, eq.y)
    assert abs(pl - pr) < 1e-3
    lin = linearize(cm, eq.y, inputs=["T"], outputs=["mesh.theta"])
    f = np.array([0.2, 2.0, 20.0, 80.0])
    H = frf(lin, f, ["T"], ["mesh.theta"])[:, 0, 0]
    J = 2e-5 + 2.5 * R_P ** 2
    Z, Kq, Kc = servo_impedance(2j * np.pi * f, ps, J)
    assert np.allclose(1 / H, Z, rtol=2e-3)
    # the quasi-static servo: stiffness r A K_q / K_c (Merritt's pressure sensitivity), damping
    # r^2 A^2 / K_c less the lag's share r A K_q tau / K_c
    tau = V / (2 * B * Kc)
    k_servo, c_servo = R_P * A_P * Kq / Kc, (R_P * A_P) ** 2 / Kc - R_P * A_P * Kq / Kc * tau
    w = 2 * np.pi * f[0]
    Zl = 1 / H[0]
    assert Zl.real + J * w * w == pytest.approx(K_T + k_servo, rel=2e-3)
    assert Zl.imag / w == pytest.approx(C_T + c_servo, rel=2e-3)
    assert k_servo > 0.3 * K_T and c_servo > 0.1            # the assist matters on centre


def test_valve_refuses_bad_nodes():
    from judder.errors import ModelError
    els = _valve("ground", "shaft")
    els["valve"]["supply"] = "cl"
    els["valve"]["left"] = "sup"
    m = Model.model_validate({"gravity": [0, 0, 0], "elements": els,
                              "bodies": {"shaft": {"mass": 1.0, "inertia": [1e-3] * 3, "com": [0, 0, 0]}}})
    with pytest.raises(ModelError, match="supply 'cl' must be a hydraulic_supply") as exc:
        compile_model(m)
    assert exc.value.field == "elements.valve.supply"
    with pytest.raises(Exception, match="three different nodes"):
        Model.model_validate({"bodies": {}, "elements": {"v": {**_valve("ground", "ground")["valve"], "right": "cl"}}})
