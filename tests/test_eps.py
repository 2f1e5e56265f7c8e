"""Electric power steering (``parameters.steering_type: electric``, element ``eps_assist``): the
template keeps the manual steering, the steady assist follows the boost map, the assist loop is
stable with hands on and off and an excessive gain is found unstable, the judder run completes."""

from __future__ import annotations

import numpy as np
import pytest

from judder.vehicle.car import load_car

EPS = {"parameters.steering_type": "electric"}


def test_electric_template_keeps_the_manual_steering():
    man, eps = load_car(), load_car(EPS)
    assert man.bodies == eps.bodies
    extra = {k for k in eps.elements if k not in man.elements}
    assert extra == {"steering.assist"} and eps.elements["steering.assist"].type == "eps_assist"
    assert all(eps.elements[k] == e for k, e in man.elements.items())


def test_steady_assist_follows_the_map():
    """Rack blocked, wheel turned slowly (2 deg in 1 s, sensed torque up to 1.8 N*m): the motor
    torque at the pinion equals the boost map of the sensed torque within 1 % of the largest assist
    (0.56 % measured: the torque loop's lag and the friction), past the map's knee."""
    from judder.elements.eps_assist import boost
    from judder.rigs.steering import boost_curve
    bc = boost_curve("electric", turn_deg=2.0, ramp=1.0)
    T, A = bc["sensed_torque"], bc["assist_torque"]
    a = load_car(EPS).elements["steering.assist"]
    m = np.array([boost(x, a.assist_gain, a.knee_torque, a.max_torque) for x in T])
    assert np.abs(T).max() > 1.1 * a.knee_torque        # beyond the knee: the gain has risen
    assert np.max(np.abs(A - m)) < 0.01 * np.abs(m).max()
    # the assist is not a straight line: its secant gain at the top is well above the on-centre gain
    k = np.argmax(np.abs(T))
    assert abs(A[k] / T[k]) > 2 * a.assist_gain


def _eigenvalues(gain, hands):
    """The steering rig (rack pushed, held by a stand-in for the tie rods: 200 kN/m) linearised;
    hands ``prescribed`` (on: the rig's servo holds the wheel) or ``free`` (off)."""
    from judder.mbs.compile import compile_model
    from judder.rigs.steering import rig_model
    from judder.solve.linearize import linearize
    from judder.solve.statics import equilibrium
    cm0, _ = rig_model("electric", "pushed")
    d = cm0.model.model_dump()
    d["elements"]["steering.assist"]["assist_gain"] = gain
    if hands == "free":
        d["elements"]["steering.hands"].update(mode="free", input=None)
    p = d["elements"]["rig_rack_force"]["point"]
    d["elements"]["rig_rack_spring"] = {"type": "spring_damper", "i": "steering.rack_housing", "j": "steering.rack",
                                        "point_i": [p[0], p[1] - 0.1, p[2]], "point_j": p,
                                        "stiffness": 2e5, "damping": 2e3}
    cm = compile_model(type(cm0.model).model_validate(d))
    lam = np.linalg.eigvals(linearize(cm, equilibrium(cm, tol_force=1e-4).y, inputs=[], outputs=[]).A)
    return lam[np.abs(lam) > 1e-3]       # the integrated angles (column, mesh): exact zeros


@pytest.mark.parametrize("hands", ["prescribed", "free"])
def test_assist_loop_stable_and_excessive_gain_unstable(hands):
    """Default gain 1.5: every eigenvalue in the left half plane. Gain 100 (boost loop gain far above
    the gear mode's margin): a pair at ~70 Hz with a positive real part (the torque loop's lag and
    the motor inertia on the gear compliance)."""
    ok = _eigenvalues(1.5, hands)
    assert ok.real.max() < 0
    bad = _eigenvalues(100.0, hands)
    k = np.argmax(bad.real)
    assert bad.real[k] > 10.0 and 40 < abs(bad.imag[k]) / (2 * np.pi) < 120


def test_judder_run_completes_with_electric_steering():
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    run = run_maneuver(judder_braking(speed_end="175 km/h"), overrides=EPS, progress=False)
    r = run.result
    assert r.t[-1] > 0.3 and all(np.isfinite(v) and v > 0 for v in run.responses.values())
    A = r.channels["steering.assist.assist_torque"]
    assert np.isfinite(A).all() and np.ptp(A) > 0           # the motor works in the run
