"""Make the shipped SYNTHETIC "measured" braking run (src/judder/data/measurements/).

Not a test of a car: a judder run with known errors put in, so that ``judder compare`` (and later the
model updating) can be tried and tested on data whose answers are known.

    PYTHONPATH=src python tools/make_synthetic_measurement.py [--seed 18] [--out DIR]
        [--sim nominal.parquet --truth truth.parquet]   # reuse two runs instead of simulating

What it does (every number below lands in the file's metadata, ``synthetic``):

1. Two judder braking runs, 180 -> 150 km/h (4.25 s): the nominal car (the "simulation") and the
   "test car" with a changed bush, ``parameters.dv3_rack_mount_hardness = 85`` (the truth).
2. The test car's channels as a data logger would have them: sampled at 1024 Hz on its own clock,
   ``measured(t) = truth(t - SHIFT)`` (cubic spline of the 1000 Hz run), cut to the truth's
   0.05-4.20 s; in the logger's units (km/h, deg wrapped to 0-360 like an encoder, g, m/s^2); with a
   sensor gain per accelerometer, the tie-rod sensor mounted reversed (sign -1, which the map
   undoes), a triaxial steering-wheel sensor tilted by 22 deg about x where the map says 20 deg (a
   2 deg orientation error the map does not know), and white Gaussian noise (seeded).
3. ``expected``: the scores ``judder compare`` should find against the nominal run, computed here
   from the noise-free truth with plain numpy (not through judder.measurement): the time shift, and
   per channel the level ratio in the 2-60 Hz band from Welch PSDs at 1 Hz resolution (gain x
   truth / nominal, with the 2 deg cross-talk of the steering-wheel sensor).

Writes ``judder_braking_150.synthetic.mf4`` (the measurement), ``judder_braking_150.map.yaml`` (its
channel map) and ``judder_braking_150.sim.parquet`` (the nominal run's channels that the map names,
the same numbers ``judder run judder_braking --set maneuver.speed_end="150 km/h"`` gives).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

SEED = 18
SHIFT = 0.7373                 # s, measured(t) = truth(t - SHIFT)
RATE = 1024.0                  # Hz, the logger's rate
SPAN = (0.05, 4.20)            # s of the truth that the logger recorded
BAND = (2.0, 60.0)             # Hz, the band of the expected level ratios
G0 = 9.80665
HARDNESS = 85                  # the test car's rack-housing mount hardness (nominal: the model's)
MOUNT_TRUE, MOUNT_MAP = 22.0, 20.0   # deg about x, steering-wheel triaxial sensor
GAINS = {"TieRodAccY": 1.05, "RackAccY": 0.97, "SWAcc": 1.0}
NOISE = {"VehSpd": 0.1, "TieRodAccY": 0.01, "RackAccY": 0.001, "SWAcc": 0.003}   # in the logger's units

RIM = "steering.steering_wheel_rim"
CHANNELS = ["body.vel_x", "front_left.brake.theta", "front_left.tie_rod_outer.acc_lat",
            "steering.rack_housing.acc_lat", f"{RIM}.acc_x", f"{RIM}.acc_lat", f"{RIM}.acc_z"]

MAP = f"""\
# Channel map of the SYNTHETIC measurement judder_braking_150.synthetic.mf4
# (made by tools/make_synthetic_measurement.py from a judder run; not a test of a car).
description: SYNTHETIC braking run 180 -> 150 km/h, rack-housing mount hardness {HARDNESS}
rate: 1000 Hz                 # the logger's 1024 Hz brought to judder's 1000 Hz (resample_poly)
speed: body.vel_x
wheel_angle: front_left.brake.theta
align: {{method: speed}}        # a braking run: line up on speed, not on the logger's clock
channels:
  VehSpd: {{judder: body.vel_x, unit: km/h}}
  WhlAngFL: {{judder: front_left.brake.theta, unit: deg}}        # encoder, wraps at 360 deg
  TieRodAccY: {{judder: front_left.tie_rod_outer.acc_lat, unit: g, sign: -1}}   # mounted reversed
  RackAccY: {{judder: steering.rack_housing.acc_lat, unit: m/s^2}}
triaxial:
  steering_wheel:             # on the rim at 12 o'clock, tilted with the wheel's plane
    channels: [SWAccX, SWAccY, SWAccZ]
    unit: g
    angles: {{x: {MOUNT_MAP:g} deg}}
    judder: [{RIM}.acc_x, {RIM}.acc_lat, {RIM}.acc_z]
"""


def rot_x(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def band_rms(x, fs, band=BAND, df=1.0) -> float:
    """RMS in the band from a Welch PSD (Hann, 50 % overlap, ``df`` resolution), as judder compare."""
    from scipy import signal as sig
    n = int(round(fs / df))
    f, P = sig.welch(x, fs, window="hann", nperseg=n, noverlap=n // 2, detrend="constant")
    m = (f >= band[0]) & (f <= band[1])
    return float(np.sqrt(np.sum(P[m]) * (f[1] - f[0])))


def runs(sim: str | None, truth: str | None):
    from judder.results import Result
    if sim and truth:
        return Result.load(sim), Result.load(truth)
    from judder.maneuvers.base import run_maneuver
    from judder.maneuvers.judder_braking import judder_braking
    m = judder_braking(speed_end="150 km/h")
    nominal = run_maneuver(m).result
    changed = run_maneuver(m, overrides={"parameters.dv3_rack_mount_hardness": HARDNESS}).result
    return nominal, changed


def make(nominal, truth, seed: int = SEED):
    """The measured Result (logger names and units) and the expected scores."""
    from scipy.interpolate import CubicSpline

    from judder.results import Result
    rng = np.random.default_rng(seed)
    fs = 1.0 / float(np.median(np.diff(truth.t)))
    k0, k1 = int(np.ceil((SPAN[0] + SHIFT) * RATE)), int(np.floor((SPAN[1] + SHIFT) * RATE))
    tm = np.arange(k0, k1 + 1) / RATE                 # the logger's clock
    at = {n: CubicSpline(truth.t, truth[n])(tm - SHIFT) for n in CHANNELS}
    R_true = rot_x(MOUNT_TRUE)
    sensor = R_true.T @ np.vstack([at[f"{RIM}.acc_x"], at[f"{RIM}.acc_lat"], at[f"{RIM}.acc_z"]])
    ch = {"VehSpd": at["body.vel_x"] * 3.6,
          "WhlAngFL": np.mod(np.degrees(at["front_left.brake.theta"]), 360.0),
          "TieRodAccY": -GAINS["TieRodAccY"] * at["front_left.tie_rod_outer.acc_lat"] / G0,
          "RackAccY": GAINS["RackAccY"] * at["steering.rack_housing.acc_lat"],
          "SWAccX": GAINS["SWAcc"] * sensor[0] / G0, "SWAccY": GAINS["SWAcc"] * sensor[1] / G0,
          "SWAccZ": GAINS["SWAcc"] * sensor[2] / G0}
    for n in ch:
        sigma = NOISE.get(n, NOISE["SWAcc"] if n.startswith("SWAcc") else 0.0)
        if n != "WhlAngFL":
            ch[n] = ch[n] + sigma * rng.standard_normal(tm.size)
    units = {"VehSpd": "km/h", "WhlAngFL": "deg", "TieRodAccY": "g", "RackAccY": "m/s^2",
             "SWAccX": "g", "SWAccY": "g", "SWAccZ": "g"}
    # expected level ratios from the noise-free truth at 1000 Hz, the map's (20 deg) correction applied
    v = rot_x(MOUNT_MAP) @ R_true.T @ np.vstack([truth[f"{RIM}.acc_x"], truth[f"{RIM}.acc_lat"], truth[f"{RIM}.acc_z"]])
    seen = {"front_left.tie_rod_outer.acc_lat": GAINS["TieRodAccY"] * truth["front_left.tie_rod_outer.acc_lat"],
            "steering.rack_housing.acc_lat": GAINS["RackAccY"] * truth["steering.rack_housing.acc_lat"],
            f"{RIM}.acc_x": v[0], f"{RIM}.acc_lat": v[1], f"{RIM}.acc_z": v[2]}
    m = (truth.t >= SPAN[0]) & (truth.t <= SPAN[1])
    expected = {n: {"level_ratio": band_rms(x[m], fs) / band_rms(nominal[n][m], fs)} for n, x in seen.items()}
    md = {"SYNTHETIC": True,
          "label": "SYNTHETIC measurement made from a judder run with known errors; not a test of a car",
          "generator": "tools/make_synthetic_measurement.py", "seed": seed,
          "truth": {"maneuver": "judder_braking", "settings": {"speed_end": "150 km/h"},
                    "overrides": {"parameters.dv3_rack_mount_hardness": HARDNESS},
                    "model_hash": truth.metadata.get("model_hash")},
          "nominal": {"model_hash": nominal.metadata.get("model_hash")},
          "errors": {"time_shift_s": SHIFT, "logger_rate_hz": RATE, "truth_span_s": list(SPAN), "gains": GAINS,
                     "signs": {"TieRodAccY": -1}, "noise_sd": NOISE,
                     "steering_wheel_sensor_tilt_deg": {"true": MOUNT_TRUE, "map": MOUNT_MAP}},
          "expected": {"time_shift_s": SHIFT, "band_hz": list(BAND), "channels": expected}}
    return Result(tm, ch, units, md), expected


def main(argv=None) -> None:
    from judder.io import write_text
    from judder.results import Result
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "src/judder/data/measurements")
    ap.add_argument("--sim", help="nominal run (.parquet) instead of simulating it")
    ap.add_argument("--truth", help="the changed car's run (.parquet) instead of simulating it")
    a = ap.parse_args(argv)
    nominal, truth = runs(a.sim, a.truth)
    meas, expected = make(nominal, truth, a.seed)
    a.out.mkdir(parents=True, exist_ok=True)
    meas.to_mdf(a.out / "judder_braking_150.synthetic.mf4")
    write_text(a.out / "judder_braking_150.map.yaml", MAP)
    Result(nominal.t, {n: nominal[n] for n in CHANNELS}, {n: nominal.unit(n) for n in CHANNELS},
           {**nominal.metadata, "note": "the nominal run's channels named by judder_braking_150.map.yaml"}
           ).save(a.out / "judder_braking_150.sim.parquet")
    print(json.dumps({"out": str(a.out), "shift_s": SHIFT, "expected": expected}, indent=1))


if __name__ == "__main__":
    main()
