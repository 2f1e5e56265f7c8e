"""Calibration features and statistics against closed forms: a sine of known amplitude and frequency
gives its peak and RMS, an order of known amplitude its order cut; the confidence of a linear
least-squares problem is the textbook covariance; Morris mu* of a linear function is its slope."""

import numpy as np
import pytest

from judder.errors import ModelError
from judder.measurement.features import FeatureSet, extract, residuals, transform
from judder.measurement.identify import confidence, morris_indices, morris_sample
from judder.results import Result

KMH = 3.6
FS = 1000.0
A, F0 = 0.37, 17.3          # sine: amplitude, Hz
B, ORDER = 0.21, 2.0        # order-2 content of the wheel angle


def braking(v0=50.0, v1=40.0, T=5.0, radius=0.3):
    t = np.arange(int(T * FS) + 1) / FS
    v = v0 + (v1 - v0) * t / T
    theta = (v0 * t + 0.5 * (v1 - v0) / T * t ** 2) / radius
    ch = {"body.vel_x": v, "front_left.brake.theta": theta,
          "a": A * np.sin(2 * np.pi * F0 * t + 0.4),
          "b": B * np.cos(ORDER * theta + 0.3)}
    return Result(t, ch, {"body.vel_x": "m/s", "front_left.brake.theta": "rad", "a": "m/s^2", "b": "m/s^2"}, {})


def fset(items, window=("175 km/h", "150 km/h"), bin_="5 km/h"):
    return FeatureSet.model_validate({"speed_window": list(window), "bin": bin_, "items": items})


def test_peak_of_a_sine_is_its_frequency_and_rms():
    fs_ = fset([{"kind": "peak", "channel": "a", "band": ["5 Hz", "60 Hz"], "df": "0.5 Hz"}])
    f = extract(braking(), fs_)
    assert f["a.frequency"] == pytest.approx(F0, abs=0.02)
    assert f["a.level"] == pytest.approx(A / np.sqrt(2), rel=0.01)


def test_rms_per_speed_bin_of_a_sine():
    fs_ = fset([{"kind": "rms", "channel": "a", "band": ["5 Hz", "60 Hz"]}])
    f = extract(braking(), fs_)
    # 175 -> 150 km/h in 5 km/h bins: five bins, each the sine's RMS
    assert sorted(f) == [f"a.rms@{c:g}kmh" for c in (152.5, 157.5, 162.5, 167.5, 172.5)]
    for v in f.values():
        assert v == pytest.approx(A / np.sqrt(2), rel=0.01)


def test_order_cut_per_speed_bin_is_the_order_amplitude():
    fs_ = fset([{"kind": "order", "channel": "b", "order": ORDER}, {"kind": "order", "channel": "b", "order": 1}])
    f = extract(braking(), fs_)
    two = [v for k, v in f.items() if ".order2@" in k]
    one = [v for k, v in f.items() if ".order1@" in k]
    assert len(two) == len(one) == 5
    assert np.allclose(two, B, rtol=0.01)
    assert max(one) < 0.01 * B          # no order-1 content


def test_window_outside_the_run_is_refused():
    with pytest.raises(ModelError, match="not the whole speed window") as e:
        extract(braking(), fset([{"kind": "order", "channel": "b"}], window=("190 km/h", "150 km/h")))
    assert e.value.field == "features.speed_window"


def test_residuals_in_tolerance_units():
    fs_ = fset([{"kind": "peak", "channel": "a", "band": ["5 Hz", "60 Hz"], "level_tolerance_db": 2.0,
                 "frequency_tolerance": "0.5 Hz", "weight": 3.0}])
    sim, meas = {"a.level": 2.0, "a.frequency": 20.0}, {"a.level": 1.0, "a.frequency": 19.0}
    r = residuals(fs_, sim, meas, ["a.level", "a.frequency"])
    assert r[0] == pytest.approx(3.0 * 20 * np.log10(2.0) / 2.0)
    assert r[1] == pytest.approx(3.0 * 1.0 / 0.5)
    assert transform(fs_, "a.level", 1.0) == 0.0


def test_confidence_is_the_least_squares_covariance_and_flags_a_zero_column():
    rng = np.random.default_rng(3)
    m = 40
    X = np.column_stack([np.linspace(-1, 1, m), rng.standard_normal(m), np.zeros(m)])
    r = 0.1 * rng.standard_normal(m)
    out = confidence(X, r, ["a", "b", "inert"], half_ranges=[2.0, 1.0, 5.0], max_interval=0.25)
    s2 = r @ r / (m - 3)
    C = s2 * np.linalg.inv(X[:, :2].T @ X[:, :2])
    pa, pb, pi = (out["parameters"][n] for n in ("a", "b", "inert"))
    assert out["residual_variance"] == pytest.approx(s2)
    assert pa["se_coded"] == pytest.approx(np.sqrt(C[0, 0]))
    assert pa["se"] == pytest.approx(2.0 * np.sqrt(C[0, 0]))          # natural units: x the half-range
    assert pb["se_coded"] == pytest.approx(np.sqrt(C[1, 1]))
    assert pa["identified"] and pb["identified"]
    assert not pi["identified"] and np.isinf(pi["half_width"]) and "do not depend" in pi["reason"]
    # the same problem with ten times the residuals: intervals ten times wider, past the limit for b
    wide = confidence(X, 30 * r, ["a", "b", "inert"], half_ranges=[2.0, 1.0, 5.0], max_interval=0.25)
    assert wide["parameters"]["b"]["half_width_coded"] == pytest.approx(30 * pb["half_width_coded"])
    assert not wide["parameters"]["b"]["identified"] and "interval" in wide["parameters"]["b"]["reason"]


def test_a_weak_column_correlated_with_another_is_not_identified():
    """A column 1e-6 of the largest and collinear with another: its variance is huge (the
    least-squares covariance on columns scaled to unit norm), not cut off with the pseudo-inverse's
    small singular values, which had called such a parameter identified to 4e-6 of its bounds."""
    rng = np.random.default_rng(5)
    m = 40
    a = np.linspace(-1, 1, m)
    b = rng.standard_normal(m)
    X = np.column_stack([a, 0.1 * b, 1.1e-6 * b + 1e-9 * rng.standard_normal(m)])
    r = 0.01 * rng.standard_normal(m)
    out = confidence(X, r, ["a", "b", "weak"], half_ranges=[1.0, 1.0, 1.0], max_interval=0.25)
    p = out["parameters"]
    assert p["a"]["identified"]
    assert not p["weak"]["identified"] and "hardly depend" in p["weak"]["reason"]
    assert p["weak"]["half_width_coded"] > 1.0
    # and the well-posed directions keep the exact least-squares errors
    C = (r @ r / (m - 3)) * np.linalg.inv(X.T @ X)
    assert p["a"]["se_coded"] == pytest.approx(np.sqrt(C[0, 0]), rel=1e-6)


def test_morris_mu_star_of_a_linear_function():
    X = morris_sample(["x1", "x2"], trajectories=6, levels=4, seed=1)
    y = 3.0 * X[:, 0] + 0.0 * X[:, 1]
    idx = morris_indices(["x1", "x2"], X, {"y": y}, levels=4)["y"]
    # the change over the whole range (-1 .. 1) of x1 is 6; x2 does nothing
    assert idx["x1"]["mu_star"] == pytest.approx(6.0)
    assert idx["x2"]["mu_star"] == 0.0
