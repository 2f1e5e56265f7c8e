"""Disc brake (order-based and timed BTV, DTV, stick at standstill, reaction path), wheel bearing,
brake force distribution."""

import numpy as np
import pytest

from judder.elements.brake_system import brake_system
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.simulate import simulate


def _corner(brakes, extra=None, w0=0.0, inputs=None, J=10.0, knuckle_on_body=False, n=1):
    """n wheels spinning about z on wheel bearings to their knuckles (ground, or a knuckle body on a
    torsionally soft bushing to a body fixed to ground)."""
    bodies, els, sens = {}, {}, {}
    if knuckle_on_body:
        bodies["body"] = {"mass": 500.0, "inertia": [200, 300, 400], "com": [0, 0, 0.5]}
        els["fix"] = {"type": "joint", "kind": "fixed", "i": "ground", "j": "body", "position": [0, 0, 0.5]}
    for k in range(n):
        x = 2.0 * k
        kn = "ground"
        if knuckle_on_body:
            kn = f"kn{k}"
            bodies[kn] = {"mass": 8.0, "inertia": [0.1, 0.1, 0.1], "com": [x, 0, 0]}
            els[f"kb{k}"] = {"type": "bushing", "i": "body", "j": kn, "position": [x, 0, 0],
                             "stiffness": [1e7, 1e7, 1e7], "rot_stiffness": [1e5, 1e5, 2e4],
                             "damping": [1e3, 1e3, 1e3], "rot_damping": [50, 50, 50]}
            sens[f"kb{k}"] = {"type": "element", "element": f"kb{k}"}
        bodies[f"w{k}"] = {"mass": 15.0, "inertia": [0.6 * J, 0.6 * J, J], "com": [x, 0, 0],
                           "angular_velocity": [0, 0, w0]}
        els[f"wb{k}"] = {"type": "wheel_bearing", "i": kn, "j": f"w{k}", "position": [x, 0, 0]}
        els[f"br{k}"] = dict({"type": "disc_brake", "i": kn, "j": f"w{k}", "position": [x, 0, 0]}, **brakes[k])
        sens[f"br{k}"] = {"type": "element", "element": f"br{k}"}
    els.update(extra or {})
    return compile_model(Model.model_validate({"gravity": [0, 0, 0], "bodies": bodies, "elements": els,
                                               "inputs": inputs or {}, "sensors": sens}))


def _amplitude_at(t, x, f):
    w = 2 * np.pi * f
    A = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(np.hypot(a, b))


def test_btv_spectrum_has_the_orders_at_multiples_of_wheel_speed_and_timed_mode_a_fixed_line():
    order = {"input": "p", "btv": [{"order": 1, "amplitude": 30.0}, {"order": 2, "amplitude": 15.0,
                                                                      "phase": "40 deg"}]}
    timed = {"value": 200.0, "btv_mode": "time", "btv": [{"amplitude": 20.0, "frequency": 15.0}]}
    # drive torques cancel the mean brake torque so the speed stays at 50 rad/s (7.96 Hz)
    extra = {f"drive{k}": {"type": "torque", "body": f"w{k}", "direction": [0, 0, 1], "value": 200.5}
             for k in range(2)}
    inputs = {"p": {"dimension": "torque", "signal": {"type": "constant", "value": 200.0}}}
    cm = _corner([order, timed], extra=extra, w0=50.0, inputs=inputs, n=2)
    res = simulate(cm, t_end=4.0, step=5e-4, output_rate=500)
    sel = res.t > 0.5
    t = res.t[sel]
    wheel = np.mean(res["br0.spin_rate"][sel])
    assert wheel == pytest.approx(50.0, rel=0.01)
    T0 = np.asarray(res["br0.torque"])[sel]
    f1 = wheel / (2 * np.pi)
    spec = np.abs(np.fft.rfft((T0 - T0.mean()) * np.hanning(len(T0))))
    fr = np.fft.rfftfreq(len(T0), d=t[1] - t[0])
    loc = np.flatnonzero((spec[1:-1] > spec[:-2]) & (spec[1:-1] > spec[2:])) + 1   # local maxima
    peaks = fr[loc[np.argsort(spec[loc])[-2:]]]
    assert spec[loc[np.argsort(spec[loc])[-3]]] < 0.02 * spec.max()
    assert sorted(peaks) == pytest.approx([f1, 2 * f1], abs=fr[1])      # the two orders, nothing else
    th = np.asarray(res["br0.theta"])[sel]      # order amplitudes, fitted in the angle domain
    assert _amplitude_at(th, T0, 1 / (2 * np.pi)) == pytest.approx(30.0, rel=0.01)
    assert _amplitude_at(th, T0, 2 / (2 * np.pi)) == pytest.approx(15.0, rel=0.02)
    T1 = np.asarray(res["br1.torque"])[sel]
    assert _amplitude_at(t, T1, 15.0) == pytest.approx(20.0, rel=0.01)
    assert _amplitude_at(t, T1, f1) < 0.5


def test_dtv_adds_pad_force_variation_times_mu_radius_faces():
    dtv = {"value": 100.0, "dtv": [{"order": 2, "amplitude": 50.0}], "friction_coefficient": 0.4,
           "effective_radius": 0.12}
    extra = {"drive0": {"type": "torque", "body": "w0", "direction": [0, 0, 1], "value": 100.5}}
    cm = _corner([dtv], extra=extra, w0=40.0)
    res = simulate(cm, t_end=2.0, step=5e-4, output_rate=500)
    sel = res.t > 0.5
    f2 = 2 * np.mean(res["br0.spin_rate"][sel]) / (2 * np.pi)
    amp = _amplitude_at(res.t[sel], np.asarray(res["br0.torque"])[sel], f2)
    assert amp == pytest.approx(50.0 * 0.4 * 0.12 * 2, rel=0.03)          # 4.8 N*m


def test_brake_reaction_goes_into_the_knuckle():
    extra = {"drive0": {"type": "torque", "body": "w0", "direction": [0, 0, 1], "value": 300.5}}
    cm = _corner([{"value": 300.0}], extra=extra, w0=30.0, knuckle_on_body=True)
    res = simulate(cm, t_end=0.5, step=5e-4, output_rate=200)
    Tb = res["br0.torque"][-1]
    assert Tb == pytest.approx(300.0, rel=1e-3)
    # the knuckle's bushing to the body carries the brake torque (its torque on the knuckle opposes
    # the brake's reaction torque about +z on the knuckle); the drive reacts on ground
    # (plus the bearing drag, 0.5 N*m, which reacts on the knuckle too)
    assert res["kb0.tz"][-1] == pytest.approx(-(Tb + 0.5), rel=1e-3)


def test_braked_wheel_stops_and_holds_without_chatter():
    push = {"type": "torque", "body": "w0", "direction": [0, 0, 1], "input": "ext"}
    inputs = {"ext": {"dimension": "torque", "signal": {"type": "step", "time": 0.3, "after": 80.0,
                                                         "rise": 0.05}}}
    cm = _corner([{"value": 300.0}], extra={"push": push}, w0=10.0, J=1.0, inputs=inputs)
    res = simulate(cm, t_end=1.5, step=1e-3, output_rate=1000)
    w = np.asarray(res["br0.spin_rate"])
    t = res.t
    t_stop = 10.0 / 300.5                         # J w0 / (brake + drag)
    assert np.abs(w[(t > t_stop + 0.05) & (t < 0.3)]).max() < 1e-3   # spring-back of the pad decayed
    late = t > 0.5
    th = np.asarray(res["br0.theta"])
    assert np.ptp(th[late]) < 1e-6                 # holds still under 80 N*m (below 300 N*m)
    T = np.asarray(res["br0.torque"])[late]
    assert T.mean() == pytest.approx(80.0 - 0.0, abs=0.5) and np.ptp(T) < 0.1   # no chatter
    assert np.abs(res["br0.bristle"][-1] - 80.0 / 1e5) < 1e-5   # stick deflection T / sigma0


def test_wheel_bearing_axial_play_and_drag():
    cm = _corner([{"value": 0.0}], extra={}, w0=0.0)
    cmp = compile_model(cm.model.model_copy(update={"elements": {
        **cm.model.elements, "wb0": cm.model.elements["wb0"].model_copy(update={"axial_play": 2e-4})}}))
    e = next(e for e in cmp.elements if e.name == "wb0")
    zi = cmp.state_index("w0.r_z")
    for dz, expect in ((5e-5, 0.0), (-9e-5, 0.0), (3e-4, None), (-2.5e-4, None)):
        y = cmp.y0.copy()
        y[zi] += dz
        fz = cmp.element_outputs(0.0, y)[e.outputs][2]
        if expect is not None:
            assert fz == 0.0
        else:
            p = abs(dz) - 1e-4
            assert fz == pytest.approx(-np.sign(dz) * 1e8 * p * p / (p + 1e-6), rel=1e-9)


def test_brake_system_splits_80_20():
    tq = brake_system(0.2 * 9.80665, mass=1400.0, wheel_radius=0.3)
    total = 1400.0 * 0.2 * 9.80665 * 0.3
    assert tq["fl"] == tq["fr"] == pytest.approx(0.4 * total)
    assert tq["rl"] == tq["rr"] == pytest.approx(0.1 * total)
    arr = brake_system(np.array([0.0, 1.0]), 1000.0, 0.3, front_share=0.7)
    assert arr["fl"][1] == pytest.approx(105.0)
