"""judder calibrate on the shipped SYNTHETIC measurement: the changed rack-housing mount hardness
(85 Shore A, the model's is 80) comes back within 5 %, the driver seat joint's stiffness (modes far
above the features' band) is reported not identified, and a resumed calibration runs only the
points the store does not hold.

Reduced against the shipped file to keep the test short (about 35 runs of 0.4 s): the speed window
176 -> 168 km/h (two bins) on a run to 164 km/h, 4 Latin-hypercube points, 2 Morris trajectories."""

import json
import sqlite3
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from judder.errors import StudyError
from judder.measurement.calibrate import Calibration, run_calibration

DATA = Path(__file__).resolve().parents[1] / "src/judder/data/measurements"
SHIPPED = DATA / "judder_braking_150.calibrate.yaml"
TRUE_DV3 = 85.0


def reduced(tmp_path, **changes) -> Path:
    d = yaml.safe_load(SHIPPED.read_text())
    d["measurement"], d["map"] = str(DATA / d["measurement"]), str(DATA / d["map"])
    d["maneuver_settings"] = {"speed_end": "164 km/h"}
    d["features"]["speed_window"] = ["176 km/h", "168 km/h"]
    d["global"] = {"points": 4, "seed": 18}
    d["sensitivity"] = {"method": "morris", "trajectories": 2, "levels": 4, "seed": 18}
    d["local"] = {"max_evaluations": 32, "step": 0.02}
    for k, v in changes.items():
        d[k] = v
    p = tmp_path / "cal.yaml"
    p.write_text(yaml.safe_dump(d, sort_keys=False))
    return p


def test_recovers_the_changed_stiffness_and_names_the_inert_parameter(tmp_path):
    out = tmp_path / "out"
    res = run_calibration(reduced(tmp_path), out, workers=2)
    dv3, dv1, seat = (res["parameters"][n] for n in ("DV3", "DV1", "seat_rot_stiffness"))
    assert res["synthetic"] is True and dv3["synthetic_truth"] == TRUE_DV3
    assert abs(dv3["value"] - TRUE_DV3) < 0.05 * TRUE_DV3
    assert dv3["identified"] and dv3["interval"][1] - dv3["interval"][0] < 0.25 * (dv3["high"] - dv3["low"])
    # the hardness stands for a stiffness (Gent, the model's reference 80 Shore A): 1.41 x, within 5 %
    from judder.materials import hardness_stiffness_factor
    k_true = hardness_stiffness_factor(TRUE_DV3, 80.0)
    assert float(k_true) == pytest.approx(1.41, abs=0.01)
    assert hardness_stiffness_factor(dv3["value"], 80.0) == pytest.approx(k_true, rel=0.05)
    # (below 1e-6 of the largest column the reason says it does not depend on it at all)
    assert not seat["identified"] and ("hardly depend" in seat["reason"] or "do not depend" in seat["reason"])
    assert seat["relative_sensitivity"] < 1e-3 < dv1["relative_sensitivity"]
    sens = res["sensitivity"]["summary"]
    assert sens["DV3"]["seen"] and not sens["seat_rot_stiffness"]["seen"]
    # before/after: the calibrated model fits the measurement far better than the nominal one
    assert res["cost"] < 0.05 * res["cost_before"]
    ba = res["before_after"]
    rack = "steering.rack_housing.acc_lat"
    assert abs(ba["after"]["channels"][rack]["level_db"]) < 1.0 < abs(ba["before"]["channels"][rack]["level_db"])
    for f in ("report.html", "calibration.json", "before/report.html", "after/report.html", "calibrate.sqlite"):
        assert (out / f).is_file(), f
    assert json.loads((out / "calibration.json").read_text())["parameters"]["DV3"]["value"] == dv3["value"]
    assert "NOT IDENTIFIED" in (out / "report.html").read_text()


def _runs(store: Path) -> list[tuple]:
    with sqlite3.connect(store) as con:
        return con.execute("SELECT stage, run_id, coded FROM runs ORDER BY stage, run_id").fetchall()


def test_resume_runs_only_the_missing_points(tmp_path, monkeypatch):
    cfg = reduced(tmp_path, parameters=[yaml.safe_load(SHIPPED.read_text())["parameters"][0]],
                  features={"speed_window": ["176 km/h", "172 km/h"], "bin": "4 km/h",
                            "items": [{"kind": "order", "channel": "steering.rack_housing.acc_lat"}]},
                  maneuver_settings={"speed_end": "170 km/h"}, sensitivity={"method": "none"},
                  local={"max_evaluations": 6, "step": 0.02})
    cfg_doc = yaml.safe_load(cfg.read_text())
    cfg_doc["global"]["points"] = 3
    cfg.write_text(yaml.safe_dump(cfg_doc))
    out = tmp_path / "out"
    first = run_calibration(cfg, out, workers=0, limit=2, report=False)
    assert first["complete"] is False and first["executed_runs"] == 2
    done = _runs(out / "calibrate.sqlite")
    assert len(done) == 2
    with pytest.raises(StudyError, match="--resume"):
        run_calibration(cfg, out, workers=0, report=False)
    # count the simulations the resumed calibration really does
    from judder.measurement import calibrate_config
    calls = []
    real = calibrate_config.FeatureEvaluator.__call__
    monkeypatch.setattr(calibrate_config.FeatureEvaluator, "__call__",
                        lambda self, params: calls.append(params) or real(self, params))
    second = run_calibration(cfg, out, workers=0, resume=True, report=False)
    runs = _runs(out / "calibrate.sqlite")
    assert second["resumed_runs"] == 2 and second["executed_runs"] == len(calls) == len(runs) - 2
    assert runs[:2] == done or set(done) <= set(runs)
    assert len({r[2] for r in runs}) == len(runs)        # no point run twice
    finished = [json.loads(r[2]) for r in done]
    for p in calls:                                       # none of the finished points was run again
        assert not any(np.isclose(p["parameters.dv3_rack_mount_hardness"], 80 + 10 * c[0]) for c in finished)
    calls.clear()
    third = run_calibration(cfg, out, workers=0, resume=True, report=False)
    assert third["executed_runs"] == 0 and calls == []
    assert third["parameters"]["DV3"]["value"] == second["parameters"]["DV3"]["value"]
    # another calibration file on the same store is refused
    cfg_doc["global"]["seed"] = 99
    cfg.write_text(yaml.safe_dump(cfg_doc))
    with pytest.raises(StudyError, match="different calibration"):
        run_calibration(cfg, out, workers=0, resume=True, report=False)


def test_cli_on_the_shipped_file_refuses_a_file_as_out(tmp_path, monkeypatch, capsys):
    from judder import cli
    f = tmp_path / "afile"
    f.write_text("x")
    monkeypatch.setattr(sys, "argv", ["judder", "calibrate", str(SHIPPED), "--out", str(f)])
    with pytest.raises(SystemExit) as e:
        cli.main()
    assert e.value.code == 2 and "--out" in capsys.readouterr().err
    assert f.read_text() == "x"


def test_calibration_object_reports_paths_of_the_shipped_file():
    cal = Calibration.from_yaml(SHIPPED)
    assert cal.names == ["DV3", "DV1", "seat_rot_stiffness"]
    assert cal.params(np.array([0.5, 0.0, -1.0])) == pytest.approx(
        {"parameters.dv3_rack_mount_hardness": 85.0, "parameters.dv1_gbush_hardness": 65.0,
         "elements.driver_seat.rot_stiffness": 3e6})
