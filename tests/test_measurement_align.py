"""judder.measurement.align: known shifts are found within one sample, a known speed offset of a
coast-down is turned into the time the car takes to lose it."""

import numpy as np
import pytest

from judder.measurement.align import align, by_speed, by_trigger, by_xcorr
from judder.results import Result

FS = 1000.0


def _chirp(t):
    return np.sin(2 * np.pi * (5 * t + 4 * t ** 2)) * (1 + 0.3 * np.sin(2 * np.pi * 0.7 * t))


def test_xcorr_recovers_a_shift_within_one_sample_across_rates():
    rng = np.random.default_rng(3)
    ts = np.arange(0, 4, 1 / FS)
    sim = Result(ts, {"x": _chirp(ts)})
    shift = 0.1234
    tm = np.arange(0.05, 4.5, 1 / 800.0)               # another logger rate, another start
    meas = Result(tm, {"x": 1.3 * _chirp(tm - shift) + 0.05 * rng.standard_normal(tm.size)})
    a = by_xcorr(sim, meas, "x")
    assert abs(a.shift - shift) < 1 / FS
    assert a.details["correlation"] > 0.9


def test_trigger_recovers_a_shift_within_one_sample():
    ts = np.arange(0, 3, 1 / FS)
    sim = Result(ts, {"p": np.clip((ts - 0.5) * 40, 0, 1)})
    shift = 0.3217
    tm = np.arange(0, 4, 1 / 512.0)
    meas = Result(tm, {"p": np.clip((tm - shift - 0.5) * 40, 0, 1)})
    a = by_trigger(sim, meas, "p", threshold=0.5, sim_channel="p")
    assert abs(a.shift - shift) < 1 / FS
    assert abs(by_trigger(sim, meas, "p", threshold=0.5).shift - (shift + 0.5 + 0.5 / 40)) < 1 / FS


def _coast(t, v0, k=0.004):
    """Coast-down under aerodynamic drag: dv/dt = -k v^2 (not linear, so the shift is unique)."""
    return v0 / (1 + k * v0 * t)


def test_speed_alignment_recovers_a_speed_offset_as_a_time_shift():
    """The measured run starts at 185 km/h, the simulated one at 180: the shift is the time the car
    coasts from 185 to 180 km/h, and the speed offset at the common start is 5 km/h."""
    rng = np.random.default_rng(5)
    k, v0m, v0s = 0.004, 185 / 3.6, 180 / 3.6
    t_lose = (1 / v0s - 1 / v0m) / k                     # time from 185 to 180 km/h
    ts = np.arange(0, 8, 1 / FS)
    sim = Result(ts, {"v": _coast(ts, v0s, k)})
    tm = np.arange(0, 9, 1 / 600.0)
    meas = Result(tm, {"v": _coast(tm, v0m, k) + 0.03 * rng.standard_normal(tm.size)})
    a = by_speed(sim, meas, "v")
    assert abs(a.shift - t_lose) < 1 / FS, (a.shift, t_lose)
    assert a.details["speed_offset_m_s"] * 3.6 == pytest.approx(5.0, abs=0.1)
    assert a.details["rms_speed_error_m_s"] == pytest.approx(0.03, rel=0.1)


def test_speed_alignment_without_monotonic_speed_searches():
    ts = np.arange(0, 6, 1 / FS)
    v = 30 + 2 * np.sin(2 * np.pi * 0.3 * ts) + 0.5 * ts
    sim = Result(ts, {"v": v})
    shift = -0.4567
    tm = np.arange(0, 5, 1 / FS)
    meas = Result(tm, {"v": np.interp(tm - shift, ts, v)})
    assert abs(by_speed(sim, meas, "v").shift - shift) < 1 / FS


def test_no_alignment_and_unknown_method():
    from judder.errors import ModelError
    r = Result([0, 1, 2], {"x": [0, 1, 0]})
    assert align(r, r, "none").shift == 0.0
    with pytest.raises(ModelError, match="unknown alignment"):
        align(r, r, "phase")
