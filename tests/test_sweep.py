"""Sine sweep: on the linear quarter car the H1 estimate from the simulated sweep equals the linear
FRF; with the tyre lifting off (a large amplitude) the two part and the coherence falls."""

import json
import subprocess
import sys

import numpy as np
import pytest

from judder.errors import ModelError
from judder.maneuvers.sweep import Sweep, run_sweep, sweep_settings
from judder.model.examples import example_path

QC = example_path("quarter_car")
OUT = ["body_acc.acc_z", "wheel_acc.acc_z"]


def test_sweep_of_the_linear_quarter_car_matches_its_frf():
    sr = run_sweep(QC, Sweep(input="road", amplitude="2 mm", outputs=OUT, f0=0.5, f1=25.0, duration=20.0))
    assert abs(np.abs(sr.result["input.road"]).max() - 0.002) < 1e-5      # the chirp as recorded
    assert sr.result["tyre.force"].min() > 0                                # stays on the road: linear
    for o in OUT:
        s = sr.summary["outputs"][o]
        assert s["coherent_share"] > 0.95
        assert s["median_magnitude_difference"] < 0.02                      # 0.6 % and 0.9 % measured
        assert abs(s["peak_hz"] - s["linear_peak_hz"]) <= 2 * sr.summary["resolution_hz"]


def test_a_sweep_that_lifts_the_tyre_off_departs_from_the_linear_frf():
    # 40 mm near the wheel-hop resonance takes the tyre's dynamic load past its static load
    sr = run_sweep(QC, Sweep(input="road", amplitude="40 mm", outputs=OUT, f0=0.5, f1=25.0, duration=20.0))
    assert sr.result["tyre.force"].min() == 0.0
    for o in OUT:          # measured: 60 % coherent, 22-26 % median difference
        s = sr.summary["outputs"][o]
        assert s["coherent_share"] < 0.8 and s["median_magnitude_difference"] > 0.1


def test_bad_sweeps_are_refused():
    with pytest.raises(ModelError, match="unknown input"):
        run_sweep(QC, Sweep(input="raod", amplitude="1 mm", outputs=OUT))
    with pytest.raises(ModelError, match="f0 < f1"):
        sweep_settings(input="road", amplitude="1 mm", outputs=OUT, f0=10, f1=5)
    with pytest.raises(ModelError, match="unknown outputs"):
        run_sweep(QC, Sweep(input="road", amplitude="1 mm", outputs=["body_acc.acc_q"]))
    with pytest.raises(ModelError, match="length"):
        run_sweep(QC, Sweep(input="road", amplitude="1 N", outputs=OUT))


def test_cli(tmp_path):
    r = subprocess.run([sys.executable, "-m", "judder.cli", "sweep", str(QC), "--input", "road", "--amplitude",
                        "1 mm", "--output", "body_acc.acc_z", "--f0", "1", "--f1", "20", "--duration", "8",
                        "--out", str(tmp_path / "s.parquet"), "--figure", str(tmp_path / "s.png"), "--json"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert (tmp_path / "s.parquet").exists() and (tmp_path / "s.png").stat().st_size > 10000
    assert out["outputs"]["body_acc.acc_z"]["coherent_share"] > 0.9
    r = subprocess.run([sys.executable, "-m", "judder.cli", "sweep", str(QC), "--input", "road", "--amplitude",
                        "1 mm", "--output", "body_acc.acc_z", "--out", str(tmp_path / "s.xyz")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 2 and "unknown result format" in r.stderr and "Traceback" not in r.stderr
