"""A worker runs many study points in one process: what it keeps between runs (the generated and
Numba-loaded module, the warm-up) must never leak one point's model into the next."""

import json
import subprocess
import sys

import numpy as np
import pytest

from judder.maneuvers.base import ManeuverEvaluator
from judder.mbs.codegen import compiled_module

V_END = 179.0  # 0.14 s recorded after the 1 s pre-roll: enough to tell the points apart
EV = ManeuverEvaluator("judder_braking", {"speed_end": f"{V_END} km/h"})
A = {"parameters.dv3_rack_mount_hardness": 70.0, "parameters.dv1_gbush_hardness": 60.0}
B = {"parameters.dv3_rack_mount_hardness": 90.0, "parameters.dv1_gbush_hardness": 70.0}


def _responses(out: dict) -> dict:
    return {k: v for k, v in out.items() if not k.startswith("_")}


def _fresh(params: dict) -> subprocess.Popen:
    code = (
        "import json, sys; from judder.maneuvers.base import ManeuverEvaluator; "
        f"out = ManeuverEvaluator('judder_braking', {{'speed_end': '{V_END} km/h'}})({params!r}); "
        "print(json.dumps({k: v for k, v in out.items() if not k.startswith('_')}))"
    )
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_points_run_in_one_process_equal_fresh_processes():
    procs = {"A": _fresh(A), "B": _fresh(B)}  # each alone in a new process, no warm-up
    EV.warm_up()
    mod = compiled_module()
    n_sig = {name: len(getattr(mod, name).signatures) for name in ("f_eval", "integrate")}
    first = EV(A)
    second = EV(B)
    again = EV(A)
    fresh = {}
    for key, p in procs.items():
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
        fresh[key] = json.loads(out.strip().splitlines()[-1])
    assert _responses(first) == fresh["A"] and _responses(second) == fresh["B"] and _responses(again) == fresh["A"]
    # the points differ, so a model kept from the previous point would have been caught
    assert all(abs(fresh["A"][k] - fresh["B"][k]) > 1e-3 * abs(fresh["A"][k]) for k in fresh["A"])
    # new parameter values reuse the loaded module: no new Numba compilation in this process
    assert compiled_module() is mod
    assert {name: len(getattr(mod, name).signatures) for name in n_sig} == n_sig


def test_runs_record_their_setup_and_loop_time():
    out = EV(A)
    info = out["_info"]
    stages = {k for k in info if k.startswith("stage.") and not k.startswith("stage.cpu.")}
    assert stages == {f"stage.{s}_s" for s in ("load", "prepare", "compile", "statics", "rolling_start",
                                                 "pre_roll", "recorded")}
    assert info["loop_s"] > 0 and info["setup_s"] > 0
    assert info["simulated_s"] == pytest.approx((180 - V_END) / 3.6 / (0.2 * 9.80665), abs=2e-3)
    # the set-up is what the recorded loop does not cover, stage by stage
    assert info["setup_s"] >= sum(info[k] for k in stages) - info["stage.recorded_s"]


def test_design_point_statics_from_the_nominal_equilibrium():
    """A design point settled from the nominal car's equilibrium (Gauss-Newton alone) is an
    equilibrium of that point: its wheel loads carry the weight, near those of its own cold statics, and
    it keeps the nominal car's free coordinates (disc angles), which a cold start leaves elsewhere."""
    from judder.maneuvers.base import nominal_equilibrium
    from judder.maneuvers.judder_braking import judder_braking
    from judder.mbs.compile import compile_model
    from judder.solve.statics import equilibrium
    from judder.vehicle.car import load_car
    from judder.vehicle.view import VehicleView

    m = judder_braking()
    names, y_nom = nominal_equilibrium(m)
    car = load_car(B)
    cm = compile_model(m.prepare(car, VehicleView(car)))
    assert list(cm.state_names) == names
    warm, cold = equilibrium(cm, y0=y_nom, relax=False), equilibrium(cm)
    assert warm.success and warm.residual_force < 1e-4
    assert warm.message.startswith("0 relaxation steps")

    def loads(y):
        eo = cm.element_outputs(0.0, y)
        return np.array([eo[e.outputs][e.output_names.index("Fz")] for e in cm.elements
                         if cm.model.elements[e.name].type == "tire"])

    # vertical balance: the wheel loads carry the car's weight (to the residual force)
    weight = float(cm.M.bodies[:cm.nb, 0].sum()) * 9.80665
    assert abs(loads(warm.y).sum() - weight) < 1e-3
    # the cold start is another equilibrium of the same point (the free coordinates and the tyres'
    # lateral preload differ; its path moves with rounding-level changes of the kernels): measured
    # 0.1 N and, after such a change, 4.9 N apart, out of 2.5-4.2 kN
    assert np.abs(loads(warm.y) - loads(cold.y)).max() < 20.0
    # the points differ (B is not the nominal car), so the loads moved a little from the nominal ones
    assert np.abs(loads(warm.y) - loads(y_nom)).max() > 0.3   # 0.7 N measured
    discs = [names.index(n) for n in names if n.endswith("brake.theta")]
    assert len(discs) == 4
    assert np.abs(warm.y[discs] - y_nom[discs]).max() < 1e-6 < np.abs(cold.y[discs] - y_nom[discs]).max()
