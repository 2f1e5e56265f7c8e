"""A study that names a maneuver runs end to end: the design points are judder runs of the shipped
maneuver file with the study's settings, their responses are the maneuver's, and the report says
what a run was. Shortened (179 km/h end speed, a 2^2 design) to keep it in the default test run."""

import json

import pytest

from judder.doe.study import run_study
from judder.errors import ModelError

STUDY = """
name: short-maneuver-study
maneuver: judder_braking
maneuver_settings: {speed_end: 179 km/h}
responses: [{name: rms_steering_wheel, goal: minimize}, {name: rms_tie_rod}]
factors:
  - {name: DV1, paths: [parameters.dv1_gbush_hardness], low: 60, high: 70}
  - {name: DV3, paths: [parameters.dv3_rack_mount_hardness], low: 70, high: 90}
design: {type: full_factorial}
steps: [fit]
fit: {model: linear}
execution: {workers: 0}
"""


def test_a_maneuver_study_runs_and_reports(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY)
    res = run_study(f, progress=False)
    assert res["n_ok"] == res["n_runs"] == 4
    assert res["maneuver"] == "judder_braking" and res["maneuver_settings"] == {"speed_end": "179 km/h"}
    ys = [r["responses"]["rms_steering_wheel"] for r in res["runs"]]
    assert len(set(ys)) == 4 and all(y > 0 for y in ys)
    html = (tmp_path / "s.html").read_text() if (tmp_path / "s.html").exists() else \
        next(tmp_path.glob("*.html")).read_text()
    assert "Maneuver <code>judder_braking</code>" in html and "speed_end 179 km/h" in html
    json.dumps(res, default=float)


def test_a_maneuver_study_refuses_an_unknown_response_or_setting(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY.replace("{name: rms_tie_rod}", "{name: rms_tie_rood}"))
    with pytest.raises(ModelError, match="has no response 'rms_tie_rood'.*did you mean 'rms_tie_rod'"):
        run_study(f, progress=False)
    f.write_text(STUDY.replace("speed_end: 179 km/h", "speed_end: 179 kg"))
    with pytest.raises(ModelError, match="speed_end"):
        run_study(f, progress=False)
    f.write_text(STUDY.replace("maneuver: judder_braking\n", "maneuver: judder_braking\nevaluator: a.b:c\n"))
    with pytest.raises(ModelError, match="either a maneuver"):
        run_study(f, progress=False)
