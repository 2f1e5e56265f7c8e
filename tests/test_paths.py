"""Transfer path analysis: the paths' contributions against the quarter car's closed form, and their
sum against the coupled FRF on a preloaded 3-D chain (where a wrongly framed torque would not add up)."""

import numpy as np
import pytest
from core_models import chain, quarter_car

from judder.analysis.paths import cut_around, transfer_paths
from judder.errors import ModelError
from judder.mbs.compile import compile_model
from judder.model.schema import Model
from judder.solve.statics import equilibrium


def test_quarter_car_spring_path_is_the_suspension_force_over_the_body_mass():
    ms, mu, ks, cs, kt, ct = 300.0, 40.0, 25000.0, 1500.0, 200000.0, 80.0
    cm = compile_model(quarter_car(ms, mu, ks, cs, kt, ct))
    st = equilibrium(cm)
    f = np.linspace(0.5, 30, 120)
    pa = transfer_paths(cm, st.y, "road", "b.acc_z", ["spring", "g2"], f)
    assert pa.receiver == ["body"] and pa.receiver_body == {"spring": "body", "g2": "body"}
    M = np.diag([ms, mu])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    C = np.array([[cs, -cs], [-cs, cs + ct]])
    for k, fk in enumerate(f):
        s = 2j * np.pi * fk
        xb, xw = np.linalg.solve(M * s ** 2 + C * s + K, np.array([0.0, kt]))
        spring = (ks + cs * s) * (xw - xb) / ms          # its force on the body, over the body's mass
        assert abs(pa.contributions["spring"][k] / spring - 1) < 1e-6
        assert abs(pa.total[k] / (s ** 2 * xb) - 1) < 1e-6
        assert abs(pa.forces["spring"][k, 2] / ((ks + cs * s) * (xw - xb)) - 1) < 1e-6
    # the guide carries no vertical force: its share is nothing next to the spring's
    assert np.abs(pa.contributions["g2"]).max() < 1e-6 * np.abs(pa.contributions["spring"]).max()
    assert pa.closure < 1e-8
    assert pa.ranking()[0][0] == "spring"


def _driven_chain():
    d = chain(n=5).model_dump(mode="python")
    d["inputs"] = {"shake": {"dimension": "force"}}
    d["elements"]["shaker"] = {"type": "force", "body": "b1", "point": [0.3, 0.02, 0.01],
                               "direction": [0.3, 1.0, 0.5], "input": "shake"}
    d["sensors"] = {"tip": {"type": "marker", "body": "b4", "point": [0.95, 0.03, 0.0]}}
    return Model.model_validate(d)


def test_contributions_add_up_to_the_coupled_frf_in_3d_under_gravity_preload():
    cm = compile_model(_driven_chain())
    st = equilibrium(cm)
    assert st.success
    f = np.geomspace(1.0, 300.0, 60)
    # a cut of two paths: b2 is the source side's last body, so bush3 (b2-b4 chain link) is one path
    # and the cut between b1 and b2 the other (receiver b2..b4 after removing bush2)
    pa = transfer_paths(cm, st.y, "shake", "tip.acc_y", ["bush2"], f)
    assert pa.receiver == ["b2", "b3", "b4"]
    assert pa.closure < 1e-7
    assert np.abs(pa.direct).max() < 1e-9 * np.abs(pa.total).max()     # the shaker is on the source
    # the torque components matter here (bushing with rotational stiffness, preloaded by gravity)
    tq = np.abs(pa.components["bush2"][:, 3:]).max()
    assert tq > 0.05 * np.abs(pa.total).max()
    # two paths in parallel: a cut through bush3 and a second element between the same bodies
    d = _driven_chain().model_dump(mode="python")
    d["elements"]["strut"] = {"type": "spring_damper", "i": "b2", "j": "b3", "point_i": [0.5, 0.05, 0.0],
                              "point_j": [0.7, -0.04, 0.02], "stiffness": 5e3, "damping": 3.0}
    cm2 = compile_model(Model.model_validate(d))
    st2 = equilibrium(cm2)
    paths = cut_around(cm2, ["b0", "b1", "b2"])
    assert sorted(paths) == ["bush3", "strut"]
    pa2 = transfer_paths(cm2, st2.y, "shake", "tip.acc_y", paths, f)
    assert pa2.closure < 1e-7
    assert all(np.abs(c).max() > 1e-3 * np.abs(pa2.total).max() for c in pa2.contributions.values())


def test_a_set_that_does_not_cut_is_refused():
    cm = compile_model(_driven_chain())
    st = equilibrium(cm)
    with pytest.raises(ModelError, match="both its bodies are in the receiver|neither"):
        transfer_paths(cm, st.y, "shake", "tip.acc_y", ["bush4", "bush2"], [1.0, 2.0])
    with pytest.raises(ModelError, match="unknown path"):
        transfer_paths(cm, st.y, "shake", "tip.acc_y", ["nope"], [1.0])
    with pytest.raises(ModelError, match="positive"):
        transfer_paths(cm, st.y, "shake", "tip.acc_y", ["bush2"], [0.0, 1.0])


def test_cli_on_the_quarter_car_example(tmp_path):
    import json
    import subprocess
    import sys

    from judder.model.examples import example_path

    qc = str(example_path("quarter_car"))
    fig = tmp_path / "paths.png"

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "judder.cli", "paths", qc, *args], capture_output=True,
                              text=True, timeout=600)
    r = cli("--input", "road", "--output", "body_acc.acc_z", "--source", "wheel", "--f-min", "1", "--f-max", "25",
            "--n", "50", "--figure", str(fig), "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert sorted(out["paths"]) == ["damper", "spring", "wheel_guide"]
    assert out["closure"] < 1e-8 and fig.stat().st_size > 10000
    # spring and damper share the top-mount line, so their contributions are c jw : k (1.5 kN s/m, 25 kN/m)
    f = np.array(out["frequency_hz"])
    sp, dp = out["paths"]["spring"]["contribution"], out["paths"]["damper"]["contribution"]
    ratio = np.array(dp["magnitude"]) / np.array(sp["magnitude"])
    assert np.abs(ratio / (1500.0 * 2 * np.pi * f / 25000.0) - 1).max() < 1e-6
    assert np.abs((np.array(dp["phase_deg"]) - np.array(sp["phase_deg"]) - 90.0 + 180.0) % 360.0 - 180.0).max() < 1e-4
    assert out["ranking"][-1]["path"] == "wheel_guide"
    r = cli("--input", "raod", "--output", "body_acc.acc_z", "--path", "spring")
    assert r.returncode == 2 and "unknown input 'raod'" in r.stderr and "Traceback" not in r.stderr


def test_default_car_front_left_road_to_steering_wheel():
    """The car's road inputs reach its Magic Formula tyres; the cut around the front-left corner
    closes on the full car and the tie rod carries most at the front steer / hop resonance."""
    from judder.model.load import load_model
    from judder.vehicle.car import default_car_path

    cm = compile_model(load_model(default_car_path()))
    st = equilibrium(cm)
    paths = cut_around(cm, [b for b in cm.body_names if b.startswith("front_left.")])
    assert sorted(paths) == ["front_left.a_bush", "front_left.g_bush", "front_left.spring", "front_left.tie_rod",
                             "front_left.top_mount"]
    f = np.linspace(8.0, 20.0, 49)
    pa = transfer_paths(cm, st.y, "front_left.road", "steering.steering_wheel_rim.acc_lat", paths, f)
    assert pa.closure < 1e-8
    assert pa.receiver_body["front_left.tie_rod"] == "steering.rack"
    k = int(np.argmax(np.abs(pa.total)))
    assert 12.0 < f[k] < 15.0 and np.abs(pa.total[k]) > 100.0      # m/s^2 per m of road height
    at_peak = {p: abs(c[k]) for p, c in pa.contributions.items()}
    assert max(at_peak, key=at_peak.get) == "front_left.tie_rod"
