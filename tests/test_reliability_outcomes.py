"""Issue 17, classes 5 and 8: failures that used to exit 0, and output paths that failed only after
the work was done."""

import os
import subprocess
import sys
from importlib import resources

import pytest
import yaml

QC = str(resources.files("judder") / "data" / "models" / "quarter_car.yaml")
EXAMPLE = resources.files("judder") / "data" / "studies" / "paper_j_standin.yaml"
UNSUPPORTED = "parameters.tyre_rate=0 N/m"   # nothing holds the car up: no static equilibrium


def judder(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "judder.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def _one_error(r, *words):
    assert r.returncode == 2, (r.returncode, r.stdout[-500:], r.stderr[-2000:])
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    for w in words:
        assert w in r.stderr, r.stderr


# --- class 5 ------------------------------------------------------------------------------------
@pytest.mark.parametrize("cmd", [["statics"], ["simulate", "--t-end", "0.1"], ["modes"]])
def test_unconverged_statics_is_an_error(cmd):
    r = judder(cmd[0], QC, *cmd[1:], "--set", UNSUPPORTED)
    _one_error(r, "static equilibrium not found", "--allow-unconverged")
    assert r.stdout == ""


def test_allow_unconverged_goes_on_and_says_so():
    r = judder("statics", QC, "--set", UNSUPPORTED, "--allow-unconverged")
    assert r.returncode == 0 and r.stdout.startswith("equilibrium NOT found"), r.stderr
    r = judder("statics", QC)
    assert r.returncode == 0 and r.stdout.startswith("equilibrium found"), r.stderr


def _study(tmp_path, **changes):
    spec = yaml.safe_load(EXAMPLE.read_text())
    spec.update(steps=["fit"], **changes)
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(spec))
    return p


def test_study_whose_every_run_fails_is_an_error(tmp_path):
    p = _study(tmp_path, evaluator_options={"fail_above": -1.0})
    r = judder("study", p, "--workers", "0")
    _one_error(r, "all 25 design runs failed", "stand-in failure", str(tmp_path / "s.sqlite"))
    assert not (tmp_path / "s-report.html").exists()


def test_study_whose_response_no_run_returns_is_an_error(tmp_path):
    p = _study(tmp_path, responses=[{"name": "rms_acel", "goal": "minimize"}])
    r = judder("study", p, "--workers", "0")
    _one_error(r, "no run returned response(s) ['rms_acel']", "returns ['rms_accel']")


# --- class 8 ------------------------------------------------------------------------------------
def _bad_outputs(tmp_path):
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "a_dir.parquet").mkdir()
    return {"directory": (tmp_path / "a_dir.parquet", "is a directory"),
            "inside a file": (tmp_path / "a_file" / "out.parquet", "is a file, not a directory"),
            "system directory": ("/proc/judder-out.parquet", "no file can be made in /proc")}


@pytest.mark.parametrize("case", ["directory", "inside a file", "system directory"])
def test_simulate_output_checked_before_the_run(tmp_path, case):
    path, words = _bad_outputs(tmp_path)[case]
    r = judder("simulate", QC, "--t-end", "1e4", "-o", path)   # 1e4 s: the check must come first
    _one_error(r, "--out", words)


def test_figure_outputs_checked_before_the_work(tmp_path):
    path, words = _bad_outputs(tmp_path)["inside a file"]
    _one_error(judder("modes", QC, "--sparsity", path.with_suffix(".png")), "--sparsity", words)
    _one_error(judder("paths", QC, "--input", "road", "--output", "body.z", "--source", "wheel",
                      "--figure", path.with_suffix(".png")), "--figure", words)
    _one_error(judder("doe", "design", "ccd", "--k", "3", "--csv", path.with_suffix(".csv")), "--csv", words)


def test_study_report_and_store_checked_before_any_run(tmp_path):
    p = _study(tmp_path, evaluator_options={"delay": 5.0})    # 25 runs x 5 s if it started
    path, words = _bad_outputs(tmp_path)["inside a file"]
    r = judder("study", p, "--workers", "0", "--report", path.with_suffix(".html"), timeout=60)
    _one_error(r, "report", words)
    assert not (tmp_path / "s.sqlite").exists()
    r = judder("study", p, "--workers", "0", "--store", tmp_path / "a_dir.parquet", timeout=60)
    _one_error(r, "store", "is a directory")


def test_check_writable_leaves_nothing_behind(tmp_path):
    from judder.io import check_writable
    target = tmp_path / "new" / "deeper" / "x.parquet"
    assert check_writable(target, "--out") == target
    assert os.listdir(tmp_path) == []          # neither the probe file nor the directories
