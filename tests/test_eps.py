"""Electric power steering (``parameters.steering_type: electric``, element ``eps_assist``): the
template keeps the manual steering, the steady assist follows the speed-scheduled map, the assist
loop is stable (eigenvalues) with hands on and off, rack blocked and free, across the map, and
without its stability compensator it is found unstable, the blocked-rack ramp that used to
limit-cycle stays on its static curve, the judder run completes.

Why friction is taken out of the hands-on cases: the regularised Coulomb friction of the column
(0.3 N*m below 0.01 rad/s) and of the motor (0.2 N*m below 0.05 rad/s) is a viscous damper of 30
and 4 N*m*s/rad at rest, which a linearisation at rest sees, but turning the wheel slides it and
that damping is gone: the first controller (no lead) was stable at rest and limit-cycled on the
ramp. Sliding friction (no incremental damping) is the worst case, so the loop must be stable
without it."""

from __future__ import annotations

import numpy as np
import pytest

from judder.vehicle.car import load_car

EPS = {"parameters.steering_type": "electric"}
SLIDING = {"steering.assist": {"friction_torque": 0.0}, "steering.column_friction": {"friction_torque": 0.0}}
NO_COMPENSATOR = {"steering.assist": {"lead_zero": None, "lead_pole": None, "max_gradient": 1e9}}


def test_electric_template_keeps_the_manual_steering():
    man, eps = load_car(), load_car(EPS)
    assert man.bodies == eps.bodies
    extra = {k for k in eps.elements if k not in man.elements}
    assert extra == {"steering.assist"} and eps.elements["steering.assist"].type == "eps_assist"
    assert all(eps.elements[k] == e for k, e in man.elements.items())


def _assist():
    return load_car(EPS).elements["steering.assist"]


def test_map_gradient_limit_and_speed_schedule():
    """The map's slope never passes max_gradient x the speed factor, is continuous at the switch
    T* = T_k sqrt((g_max/G - 1)/3), and the factor interpolates the speed table."""
    from judder.elements.eps_assist import boost
    a = _assist()
    T = np.linspace(-8, 8, 16001)
    for s in (1.0, 0.4):
        A = np.array([boost(x, a.assist_gain, a.knee_torque, a.max_torque, a.max_gradient, s) for x in T])
        g = np.gradient(A, T)
        assert g.max() <= s * a.max_gradient * (1 + 1e-6)
        assert g.max() > 0.95 * s * a.max_gradient            # the limit is reached (the map is steep enough)
        assert np.abs(np.diff(g)).max() < 1e-2 * g.max()      # no kink
    t_star = a.knee_torque * np.sqrt((a.max_gradient / a.assist_gain - 1) / 3)
    k = np.argmin(np.abs(T - t_star))
    assert np.gradient(np.array([boost(x, a.assist_gain, a.knee_torque, 1e6, a.max_gradient) for x in T]), T)[k] \
        == pytest.approx(a.max_gradient, rel=1e-2)
    # without the limit the same map is steeper: 16.8 at 3.4 N*m
    A0 = np.array([boost(x, a.assist_gain, a.knee_torque, a.max_torque) for x in T])
    assert np.gradient(A0, T).max() > 16.0


def test_steady_assist_follows_the_map_at_each_speed():
    """Rack blocked, wheel turned slowly (3 deg in 1 s): the motor torque at the pinion equals the
    map of the sensed torque within 1.5 % of the largest assist (the torque loop's lag, the lead,
    the friction, the return), at standstill (past the knee: the gain has risen) and at 100 km/h
    (the factor 0.4 of the speed table)."""
    from judder.elements.eps_assist import boost
    from judder.rigs.steering import boost_curve
    a = _assist()
    for v, s in ((0.0, 1.0), (100 / 3.6, 0.4)):
        bc = boost_curve("electric", turn_deg=3.0, ramp=1.0, speed=v)
        T, A = bc["sensed_torque"], bc["assist_torque"]
        m = np.array([boost(x, a.assist_gain, a.knee_torque, a.max_torque, a.max_gradient, s) for x in T])
        assert np.abs(T).max() > 1.1 * a.knee_torque
        assert np.max(np.abs(A - m)) < 0.015 * np.abs(m).max(), v
        k = np.argmax(np.abs(T))
        assert abs(A[k] / T[k]) > 2 * s * a.assist_gain       # not a straight line


def _rig(rack="blocked", hands="on", deg=0.0, patch=None, linear=False):
    """The steering rig linearised at a static operating point: rack ``blocked`` (in the housing)
    or ``free`` (pushed, held by a stand-in for the tie rods, 200 kN/m, with a constant 2 kN per
    degree of ``deg``); hands ``on`` (the rig's servo holds the wheel at ``deg`` on a blocked rack,
    at centre on a free one) or ``off`` (no hands: the driver's torque 0.6 N*m per degree as a pure
    torque on the wheel, blocked rack; none on a free rack). Returns the eigenvalues without the
    integrated angles' exact zeros and the operating point's sensed torque."""
    from judder.mbs.compile import compile_model
    from judder.rigs.steering import rig_model
    from judder.solve.linearize import linearize
    from judder.solve.statics import equilibrium
    a = float(np.radians(deg)) if (rack, hands) == ("blocked", "on") else 0.0
    const = lambda v: {"type": "table", "t": [0.0, 1.0], "values": [v, v]}   # noqa: E731
    cm0, _ = rig_model("electric", "blocked" if rack == "blocked" else "pushed", steer_signal=const(a))
    m = cm0.model
    d = m.model_dump()
    for k, v in (patch or {}).items():
        d["elements"][k].update(v)
    if hands == "off":
        d["elements"]["steering.hands"].update(mode="free", input=None, stiffness=None, damping=None)
        if rack == "blocked":
            ax = m.elements["steering.hands"].orientation.matrix()[:, 2]
            d["inputs"]["rig_wheel_torque"] = {"dimension": "torque", "signal": const(0.6 * deg)}
            d["elements"]["rig_wheel_torque"] = {"type": "torque", "body": "steering.steering_wheel",
                                                 "direction": list(ax), "input": "rig_wheel_torque"}
    if rack == "free":
        p = d["elements"]["rig_rack_force"]["point"]
        d["elements"]["rig_rack_spring"] = {"type": "spring_damper", "i": "steering.rack_housing", "j": "steering.rack",
                                            "point_i": [p[0], p[1] - 0.1, p[2]], "point_j": p,
                                            "stiffness": 2e5, "damping": 2e3}
        d["inputs"]["rig_rack_force"]["signal"] = const(2000.0 * deg)
    cm = compile_model(type(m).model_validate(d))
    eq = equilibrium(cm, tol_force=1e-3)
    ts = float(cm.sensors(0.0, eq.y)[cm.channel_names.index("steering.assist.sensed_torque")])
    A = linearize(cm, eq.y, inputs=[], outputs=[]).A
    if linear:
        return cm, A
    lam = np.linalg.eigvals(A)
    return lam[np.abs(lam) > 1e-3], ts


def _rig_linear(rack, deg, patch):
    """The compiled rig (hands on) and its linearisation's A at the operating point of ``_rig``."""
    return _rig(rack, "on", deg, patch, linear=True)


@pytest.mark.parametrize("deg", [0.0, 3.0, 5.0, 7.0, 10.0])
def test_hands_on_blocked_rack_stable_across_the_map_and_unstable_without_the_compensator(deg):
    """Hands on, rack blocked, sliding friction, the wheel held at 0-10 deg (sensed torque 0-7.5
    N*m: the map's slope from 1.5 through its limit 10 into saturation): every eigenvalue in the
    left half plane, the slowest -6.9 1/s (the column's own 19 Hz mode). The same loop without the
    lead and the gradient limit (the first controller): the motor-and-pinion mode (the reflected
    rotor on the mesh and torsion bar) goes unstable where the slope is steep, +30 1/s and more
    at 35-45 Hz with the slope near 15-17."""
    lam, ts = _rig("blocked", "on", deg, SLIDING)
    assert lam.real.max() < -3.0, (deg, ts, lam[np.argmax(lam.real)])
    if 3.0 <= deg <= 7.0:
        bad, _ = _rig("blocked", "on", deg, {**SLIDING, "steering.assist": {**SLIDING["steering.assist"],
                                                                          **NO_COMPENSATOR["steering.assist"]}})
        k = np.argmax(bad.real)
        assert bad.real[k] > 15.0 and 30 < abs(bad.imag[k]) / (2 * np.pi) < 50, bad[k]


@pytest.mark.parametrize("deg", [0.0, 5.0, 10.0])
def test_hands_off_blocked_rack_stable(deg):
    """Hands off, the driver's torque (0-6 N*m) as a pure torque on the free wheel, rack blocked,
    the template's friction (the wheel stands: the friction is in its viscous range): stable."""
    lam, ts = _rig("blocked", "off", deg)
    # the torsion bar carries the torque, times the two universal joints' ratio at their angles (1.16-1.17)
    assert 1.1 * 0.6 * deg - 0.05 < abs(ts) < 1.2 * 0.6 * deg + 0.05
    assert lam.real.max() < -0.1, (deg, lam[np.argmax(lam.real)])


@pytest.mark.parametrize("hands", ["on", "off"])
@pytest.mark.parametrize("deg", [0.0, 2.0])
def test_free_rack_stable(hands, deg):
    """Rack free (a tie-rod stand-in, 0 or 4 kN of rack force), hands on or off, sliding friction
    with hands on: stable. An on-centre gain of 100 (the loop gain far beyond the compensator's
    reach): a pair with a positive real part is found."""
    lam, _ = _rig("free", hands, deg, SLIDING if hands == "on" else None)
    assert lam.real.max() < -0.1, lam[np.argmax(lam.real)]
    if deg == 0.0:
        bad, _ = _rig("free", hands, 0.0, {"steering.assist": {"assist_gain": 100.0, "max_gradient": 100.0}})
        assert bad.real.max() > 10.0


def _sampled_eigenvalues(cm, A, fs):
    """The exact sampled-data loop about the same point: the plant (every state but the Pade delay,
    the torque loop driven by the held command u) discretised with a zero-order hold at 1/fs, the
    command c x computed at each sample and applied one sample later (u_{k+1} = c x_k). c is read off
    the linearisation: the Pade state z follows z' = 2 (c x - z) / tau, so c x = z + tau/2 z'."""
    from scipy.linalg import expm
    off = -cm.nb                                                # full state index -> reduced (13 -> 12 per body)
    iz = cm.state_index("steering.assist.delay_state") + off
    iT = cm.state_index("steering.assist.motor_torque") + off
    c = 0.5 * (1.5 / fs) * A[iz]
    c[iz] += 1.0
    keep = np.array([k for k in range(A.shape[0]) if k != iz])
    n, jT = len(keep), int(np.flatnonzero(keep == iT)[0])
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A[np.ix_(keep, keep)]
    wbw = -A[iT, iT]
    M[jT, :] = 0.0
    M[jT, jT], M[jT, n] = -wbw, wbw
    E = expm(M / fs)
    Z = np.zeros((n + 1, n + 1))
    Z[:n, :n], Z[:n, n], Z[n, :n] = E[:n, :n], E[:n, n], c[keep]
    mu = np.linalg.eigvals(Z)
    s = np.log(mu[np.abs(mu) > 1e-9].astype(complex)) * fs
    return s[np.abs(s) > 1e-3]


@pytest.mark.parametrize("fs", [1000.0, 2000.0])
def test_sampled_data_controller_matches_its_continuous_equivalent(fs):
    """The controller's sampling enters the model as its delay, 1.5 samples (the ZOH's half and one
    of computation) as a first-order Pade. The exact sampled-data loop (ZOH discretisation of the
    linearised rig, blocked rack, 5 deg, sliding friction) has the same least-damped eigenvalues
    within 1 1/s: stable with the compensator at 1 and 2 kHz, unstable without it (+45 1/s and more)."""
    for patch, stable in ((SLIDING, True), ({**SLIDING, "steering.assist": {**SLIDING["steering.assist"],
                                                                             **NO_COMPENSATOR["steering.assist"]}}, False)):
        p = {**patch, "steering.assist": {**patch["steering.assist"], "sample_rate": fs}}
        cm, A = _rig_linear("blocked", 5.0, p)
        lam = np.linalg.eigvals(A)
        lam = lam[np.abs(lam) > 1e-3]
        sd = _sampled_eigenvalues(cm, A, fs)
        band = lambda x: x[np.abs(x.imag) < 2 * np.pi * 150]          # noqa: E731  (below the sampled band's edge)
        a, b = band(lam).real.max(), band(sd).real.max()
        assert abs(a - b) < 1.0, (a, b)
        assert (b < -3.0) if stable else (b > 30.0), b


def test_blocked_rack_ramp_without_limit_cycle():
    """The case that was not merged: rack blocked, the wheel turned to 10 deg in 1 s (and back).
    The sensed torque follows the static curve: at 10 deg it is the static equilibrium's (7.46
    N*m, computed by the statics solver: the torsion bar, the mesh and the map in balance), within
    5 %, and it rises without oscillating (total variation on the first ramp within 10 % of its
    rise). The first controller went to 31-34 N*m here, 95 % off the map."""
    from judder.rigs.steering import boost_curve
    _, ts_static = _rig("blocked", "on", 10.0)
    bc = boost_curve("electric", turn_deg=10.0, ramp=1.0)
    t, T = bc["t"], bc["sensed_torque"]
    up = t <= 1.0
    assert abs(T[up][-1]) == pytest.approx(abs(ts_static), rel=0.05)
    assert np.abs(T).max() < 1.05 * abs(ts_static)
    assert np.abs(np.diff(T[up])).sum() < 1.1 * abs(T[up][-1])


def test_judder_run_completes_with_electric_steering():
    """The short judder run: the motor works and the schedule follows the car's speed (the housing's
    speed over the ground, 175-180 km/h: the factor 0.35 of the table's last points)."""
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    run = run_maneuver(judder_braking(speed_end="175 km/h"), overrides=EPS, progress=False)
    r = run.result
    assert r.t[-1] > 0.3 and all(np.isfinite(v) and v > 0 for v in run.responses.values())
    A = r.channels["steering.assist.assist_torque"]
    assert np.isfinite(A).all() and np.ptp(A) > 0           # the motor works in the run
    v = r.channels["steering.assist.speed"] * 3.6
    assert 170 < v.min() and v.max() < 185
    assert np.allclose(r.channels["steering.assist.assist_scale"], 0.35, atol=1e-6)


def _car_modes(overrides, patch=None):
    from judder.analysis.linear import modes
    from judder.mbs.compile import compile_model
    from judder.solve.linearize import linearize
    from judder.vehicle.car import compile_car, equilibrium
    cm = compile_car(overrides)
    if patch:
        d = cm.model.model_dump()
        d["elements"]["steering.assist"].update(patch)
        cm = compile_model(type(cm.model).model_validate(d))
    lin = linearize(cm, equilibrium(cm).y, inputs=[], outputs=[])
    lam = np.linalg.eigvals(lin.A)
    return lam[np.abs(lam) > 1e-3], modes(lin, f_max=60.0, f_min=0.5)


def test_car_linearised_stable_and_its_steer_modes():
    """Standing car (the schedule at 0 km/h), linearised, hands held and off: every eigenvalue in
    the left half plane. The front wheels' steer mode (13.4 Hz, zeta 0.027 manual): the motor's
    friction in its viscous range at rest (0.2 N*m below 0.05 rad/s, 55 kN*s/m at the rack) and the
    rotor's inertia (0.032 kg*m^2 at the pinion, 440 kg at the rack) hold the rack, the wheels yaw
    against it at 20.2 Hz, zeta 0.13; with the friction sliding (as in the judder run, the motor
    turning at 0.25 rad/s rms) the mode is back near the manual car's, 13.6 Hz, damped by the
    damping compensation to zeta 0.17."""
    steer = lambda ms: [m for m in ms if m.label == "front_left.wheel rz" and 10 < m.frequency_hz < 22]  # noqa: E731
    lam, ms = _car_modes(EPS)
    assert lam.real.max() < -0.1
    m = steer(ms)[0]
    assert m.frequency_hz == pytest.approx(20.2, abs=0.3) and m.damping_ratio == pytest.approx(0.131, abs=0.02)
    lam_off, _ = _car_modes({**EPS, "parameters.hands": "free"})
    assert lam_off.real.max() < 0.0
    _, ms_s = _car_modes(EPS, {"friction_torque": 0.0})
    m = steer(ms_s)[0]
    assert m.frequency_hz == pytest.approx(13.6, abs=0.3) and m.damping_ratio == pytest.approx(0.174, abs=0.02)


@pytest.mark.parametrize("bad, message", [
    ({"lead_zero": 25.0}, "lead_zero and lead_pole go together"),
    ({"lead_zero": 300.0, "lead_pole": 250.0}, "0 < lead_zero < lead_pole"),
    ({"max_gradient": 1.0}, "max_gradient"),
    ({"speed_points": [0.0, 10.0], "assist_scale": [1.0]}, "same length"),
    ({"speed_points": [10.0, 0.0], "assist_scale": [1.0, 1.0], "damping_scale": [1.0, 1.0]}, "ascending"),
    ({"sample_rate": 0.0}, "sample_rate must be positive"),
])
def test_bad_assist_settings_are_refused_with_the_field(bad, message):
    from judder.errors import ModelError
    from judder.model.load import model_from_dict
    b = {"mass": 1.0, "inertia": [0.01, 0.01, 0.01], "com": [0, 0, 0]}
    el = {"type": "eps_assist", "i": "a", "j": "b", "housing": "ground", "position": [0, 0, 0],
          "torsion_bar_rate": 115.0, **bad}
    with pytest.raises(ModelError, match=message) as exc:
        model_from_dict({"name": "m", "bodies": {"a": b, "b": b}, "elements": {"assist": el}}, file="m.yaml")
    assert "elements.assist" in str(exc.value) + str(exc.value.field or "")
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("w", [0.0, 0.02, -0.06, 0.3])
def test_the_motor_friction_is_a_tracked_law_with_its_slope(w):
    """The motor and worm friction T_f(w) is tracked in the Newton matrix (its slope falls from
    T_f/w_s to almost nothing as the motor breaks away): the element reports dT_f/d(motor_rate),
    which gives the motor equation's own derivative d w'/d w = -(c_g + N dT_f/d(N w)) / J_r."""
    from judder.rigs.steering import rig_model
    cm, _ = rig_model("electric", "blocked")
    spec = cm.model.elements["steering.assist"]
    e = next(x for x in cm.elements if x.name == "steering.assist")
    row = [r for r in cm.tangents if r[5] == cm.elements.index(e)]
    assert len(row) == 1 and row[0][3] == -1                     # F(motor_rate), no slope in a position
    iw = cm.state_index("steering.assist.motor_rate")
    y = cm.y0.copy()
    y[iw] = w
    out = dict(zip(e.output_names, cm.element_outputs(0.0, y)[e.outputs]))
    h = 1e-7
    yp, ym = y.copy(), y.copy()
    yp[iw] += h
    ym[iw] -= h
    dwdw = (cm.f(0.0, yp)[iw] - cm.f(0.0, ym)[iw]) / (2 * h)
    N, J = spec.gear_ratio, spec.reflected_inertia()
    assert dwdw == pytest.approx(-(spec.gear_damping + N * out["friction_slope"]) / J, rel=1e-5)
    slope_w = spec.friction_torque / spec.velocity_scale * (1 - np.tanh(w / spec.velocity_scale) ** 2)
    assert N * out["friction_slope"] == pytest.approx(slope_w, rel=1e-12)
    rest = spec.friction_torque / spec.velocity_scale
    if w == 0.0:
        assert N * out["friction_slope"] == pytest.approx(rest)      # stuck: the steepest slope
    if abs(w) >= 5 * spec.velocity_scale:
        assert N * out["friction_slope"] < 1e-3 * rest               # sliding: almost none
