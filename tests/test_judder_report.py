"""The judder run's analysis and report on a synthetic run with known content."""

import json

import numpy as np

from judder.maneuvers.judder_report import PathSensors, analyse, write
from judder.results import Result


def _synthetic_run():
    fs, a, r = 500.0, 0.2 * 9.80665, 0.3
    v0, v1 = 50.0, 70 / 3.6
    T = (v0 - v1) / a
    t = np.arange(0, T, 1 / fs)
    v = v0 - a * t
    theta = (v0 * t - 0.5 * a * t ** 2) / r
    ps = PathSensors.default_car()
    ch = {ps.speed: v, ps.wheel_angle: theta, ps.brake_torque: 300 + 30 * np.sin(theta)}
    amps = {"tie rod (outer end), lateral": 2.0, "rack housing, lateral": 0.5,
            "steering wheel rim (12 o'clock), tangential": 3.0, "knuckle, fore-aft": 1.0}
    for label, name in ps.sensors.items():
        ch[name] = amps[label] * np.sin(theta) + 0.8 * amps[label] * np.sin(2 * np.pi * 40 * t)
    units = {k: "m/s^2" for k in ch}
    units[ps.speed] = "m/s"
    units[ps.wheel_angle] = "rad"
    units[ps.brake_torque] = "N*m"
    return Result(t=t, channels=ch, units=units, metadata={"wall_time_s": 1.0, "real_time_factor": T})


def test_analysis_finds_the_order_amplitude_and_the_fixed_peak():
    res = _synthetic_run()
    s = analyse(res)
    sw = s["sensors"]["steering wheel rim (12 o'clock), tangential"]
    # RMS of 3 sin + 2.4 sin: sqrt(9/2 + 5.76/2)
    assert abs(sw["rms"] - np.sqrt(4.5 + 2.88)) < 0.02 * np.sqrt(7.38)
    assert abs(sw["order1_max"]["amplitude"] - 3.0) < 0.06
    assert abs(sw["peaks"][0]["frequency_hz"] - 40.0) < 0.1
    assert abs(s["mean_deceleration_g"] - 0.2) < 1e-3
    assert abs(s["speed_kmh"]["start"] - 180.0) < 0.1


def test_report_files(tmp_path):
    res = _synthetic_run()
    summary = write(res, tmp_path, parameters={"dv1_gbush_hardness": 65})
    for f in ("result.parquet", "summary.json", "report.html", "waterfall.png", "order_cuts.png", "spectra.png"):
        assert (tmp_path / f).stat().st_size > 0
    assert json.loads((tmp_path / "summary.json").read_text())["analysis"] == json.loads(
        json.dumps(summary["analysis"], default=float))
    html = (tmp_path / "report.html").read_text()
    assert html.count("<figure") == 4
