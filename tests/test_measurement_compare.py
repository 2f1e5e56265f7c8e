"""judder.measurement.compare: scores recover a known gain and a known peak-frequency offset; the
PSD confidence bands have the degrees of freedom of the Welch average; order cuts correlate."""

import numpy as np
import pytest
from scipy.stats import chi2

from judder.measurement.align import Alignment
from judder.measurement.compare import compare, welch, welch_dof
from judder.results import Result

FS = 1000.0


def _runs(gain=1.0, f_meas=23.0, shift=0.0, noise=0.01, seed=1):
    rng = np.random.default_rng(seed)
    ts = np.arange(0, 8, 1 / FS)
    tm = np.arange(0, 8.5, 1 / 1024.0)

    def sig(t, f):
        return np.sin(2 * np.pi * f * t) + 0.3 * np.sin(2 * np.pi * 41.3 * t) + 0.1 * np.sin(2 * np.pi * 3.1 * t)
    sim = Result(ts, {"a": sig(ts, 23.0)}, {"a": "m/s^2"})
    meas = Result(tm, {"a": gain * sig(tm - shift, f_meas) + noise * rng.standard_normal(tm.size)}, {"a": "m/s^2"})
    return sim, meas


def test_level_ratio_recovers_a_known_gain_within_one_percent():
    sim, meas = _runs(gain=1.234)
    c = compare(sim, meas, ["a"], Alignment("none", 0.0), band=(2, 60), df=0.5)
    sc = c.pairs[0].scores
    assert sc["level_ratio"] == pytest.approx(1.234, rel=0.01)
    assert sc["level_db"] == pytest.approx(20 * np.log10(1.234), abs=0.09)
    assert sc["coherence"] > 0.95
    assert abs(sc["peak_frequency_error"]) < 0.05


def test_peak_frequency_error_recovers_an_offset_within_the_resolution():
    sim, meas = _runs(f_meas=23.6)
    c = compare(sim, meas, ["a"], Alignment("none", 0.0), band=(10, 35), df=0.5)
    sc = c.pairs[0].scores
    assert sc["resolution_hz"] == pytest.approx(0.5)
    assert abs(sc["peak_frequency_error"] - 0.6) < sc["resolution_hz"]
    assert abs(sc["peak_frequency_sim"] - 23.0) < 0.1


def test_the_shift_is_applied_before_scoring():
    """A 37 ms delay: unaligned, the coherence of the 23 Hz tone survives but the time histories
    differ; aligned, the difference is the noise."""
    sim, meas = _runs(shift=0.037, noise=0.0)
    c = compare(sim, meas, ["a"], Alignment("given", 0.037), band=(2, 60))
    a = c.aligned
    assert np.max(np.abs(a.meas["a"][50:-50] - a.sim["a"][50:-50])) < 0.01
    assert c.pairs[0].scores["time_shift"] == 0.037


def test_welch_degrees_of_freedom():
    # no overlap, boxcar: independent segments, exactly 2 per average
    assert welch_dof(1000, 0, 10000, "boxcar") == (20.0, 10)
    # Hann at 50 %: the window overlaps its neighbour with correlation 1/6 (Welch 1967)
    nu, K = welch_dof(1000, 500, 10000, "hann")
    assert K == 19 and nu == pytest.approx(2 * K / (1 + 2 * (1 - 1 / K) / 36), rel=1e-3)


def test_psd_band_covers_white_noise_at_its_confidence():
    rng = np.random.default_rng(11)
    hits = []
    for _ in range(40):
        w = welch(rng.standard_normal(20000), FS, 10.0, confidence=0.9)
        m = (w.f > 20) & (w.f < 480)
        true = 2.0 / FS                                   # one-sided PSD of unit white noise
        hits.append(np.mean((w.lo[m] <= true) & (w.hi[m] >= true)))
        assert np.allclose(w.hi / w.P, w.dof / chi2.ppf(0.05, w.dof))
    assert 0.87 < np.mean(hits) < 0.93


def test_order_cut_correlation_and_speed_bins():
    """An order-1 response that rises with speed in the simulation; measured once the same and once
    falling with speed: correlation +1 and about -1."""
    t = np.arange(0, 6, 1 / FS)
    v = 50 - 2.0 * t
    theta = np.cumsum(v / 0.3) / FS
    up = (1 + 0.2 * (v - 38)) * np.sin(theta)
    down = (1 + 0.2 * (50 - v)) * np.sin(theta)
    sim = Result(t, {"x": up, "body.vel_x": v, "front_left.brake.theta": theta})
    for y, sign in ((up, 1), (down, -1)):
        meas = Result(t, {"x": y, "body.vel_x": v, "front_left.brake.theta": theta})
        sc = compare(sim, meas, ["x"], Alignment("none", 0.0), band=(2, 60)).pairs[0].scores
        assert sc["order_cut_correlation"]["1"] == pytest.approx(sign, abs=0.02)
    bins = sc["rms_by_speed"]
    assert [b["speed_kmh"] for b in bins][:2] == [142.5, 147.5]
    assert bins[-1]["sim"] > bins[0]["sim"] and bins[-1]["measured"] < bins[0]["measured"]
