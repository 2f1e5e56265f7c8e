"""The default car with hydraulic power steering (``parameters.steering_type: hydraulic``): the same
mechanical steering as the manual car, statics with the pressure states, the judder run, and the
steering modes moved as the assist predicts."""

from __future__ import annotations

import numpy as np
import pytest

from judder.vehicle.car import compile_car, load_car

HYD = {"parameters.steering_type": "hydraulic"}
HYDRAULIC_TYPES = {"hydraulic_valve", "hydraulic_supply", "hydraulic_chamber", "hydraulic_cylinder"}


def test_hydraulic_template_keeps_the_manual_steering():
    """steering_hydraulic.yaml is steering_manual.yaml plus the assist: every body and every other
    element identical, so the two cars differ by the hydraulics only."""
    man, hyd = load_car(), load_car(HYD)
    assert man.parameters["steering_type"] == "manual"
    assert man.bodies == hyd.bodies
    extra = {k for k in hyd.elements if k not in man.elements}
    assert {hyd.elements[k].type for k in extra} == HYDRAULIC_TYPES and len(extra) == 5
    assert all(hyd.elements[k] == e for k, e in man.elements.items())
    assert not any(getattr(e, "type", "") in HYDRAULIC_TYPES for e in man.elements.values())


def test_bad_steering_type_names_the_field():
    from judder.errors import ModelError
    with pytest.raises(ModelError, match="template 'steering_electrc' not found") as exc:
        load_car({"parameters.steering_type": "electrc"})
    assert "subsystems.steering.template" in (exc.value.field or "")


@pytest.fixture(scope="module")
def statics():
    from judder.vehicle.car import equilibrium
    out = {}
    for typ in ("manual", "hydraulic"):
        cm = compile_car({"parameters.steering_type": typ})
        out[typ] = (cm, equilibrium(cm))
    return out


def test_statics_converge_with_the_pressure_states(statics):
    """At rest on centre the supply sits at the valve's no-load pressure rho Q^2 / (4 Cd^2 A_c^2)
    (0.30 MPa) and the chambers at half of it; the body's pose is the manual car's."""
    from judder.elements.hydraulic_valve import area
    cm, eq = statics["hydraulic"]
    assert eq.success and eq.residual_force < 1e-3
    ps, pl, pr = (eq.y[cm.state_index(f"steering.{n}.pressure")] for n in ("supply", "chamber_left", "chamber_right"))
    v = cm.model.elements["steering.valve"]
    Ac = area(0.0, v.area_gradient, v.underlap, v.leak_area, v.smoothing)
    q = cm.model.elements["steering.supply"].pump_flow
    assert ps == pytest.approx(v.density * q ** 2 / (4 * v.discharge_coefficient ** 2 * Ac ** 2), rel=2e-2)
    assert (pl + pr) / 2 == pytest.approx(ps / 2, rel=2e-2)
    cmm, eqm = statics["manual"]
    b = cmm.body_slice("body")
    assert np.allclose(eq.y[cm.body_slice("body")][:3], eqm.y[b][:3], atol=2e-4)


def test_steering_modes_move_as_the_assist_predicts(statics):
    """Standing car, linearised: the servo acts between the rack and the input shaft with the
    stiffness r A K_q / K_c (62 N*m/rad at the pinion, 8.6e5 N/m at the rack, about half the
    torsion bar's) and the damping (r A)^2 / K_c (4.2 kN*s/m at the rack). Above the hands-held
    wheel's own few-Hz mode the wheel barely moves, so in the road wheels' steer mode (front wheels
    yawing against the rack, 13.4 Hz, zeta 0.027 manual) the servo adds stiffness and damping in
    parallel: the mode rises (15.7 Hz) and its damping ratio grows fourfold (0.12), the other modes
    stay."""
    from judder.analysis.linear import modes
    from judder.solve.linearize import linearize
    res = {}
    for typ, (cm, eq) in statics.items():
        ms = modes(linearize(cm, eq.y, inputs=[], outputs=[]), f_max=60.0, f_min=0.5)
        res[typ] = ms
    steer = {t: [m for m in ms if m.label == "front_left.wheel rz" and 10 < m.frequency_hz < 20]
             for t, ms in res.items()}
    man, hyd = steer["manual"][0], steer["hydraulic"][0]
    assert man.frequency_hz == pytest.approx(13.36, abs=0.1) and man.damping_ratio < 0.05
    assert hyd.frequency_hz == pytest.approx(15.73, abs=0.2)
    assert hyd.damping_ratio == pytest.approx(0.119, abs=0.02) and hyd.damping_ratio > 3 * man.damping_ratio
    # the body's modes (below 3 Hz) do not see the steering
    low = {t: sorted(m.frequency_hz for m in ms if m.frequency_hz < 3) for t, ms in res.items()}
    assert np.allclose(low["manual"], low["hydraulic"], rtol=1e-3)


def test_judder_run_completes_with_hydraulic_steering():
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    run = run_maneuver(judder_braking(speed_end="175 km/h"), overrides=HYD, progress=False)
    r = run.result
    assert r.t[-1] > 0.3 and all(np.isfinite(v) and v > 0 for v in run.responses.values())
    pl, pr = r.channels["steering.chamber_left.pressure"], r.channels["steering.chamber_right.pressure"]
    ps = r.channels["steering.supply.pressure"]
    assert np.all(ps > pl) and np.all(ps > pr) and np.all(ps < 1e6)     # on centre: open valve, low pressure
    assert np.ptp(pl - pr) > 100.0                                      # the valve works in the run
    tb = r.channels["steering.torsion_bar.tz"]
    assert np.isfinite(tb).all() and np.ptp(tb) > 0
