"""Signal analysis: RMS, PSD scaling (Parseval), amplitude spectra, peaks, RMS vs speed."""

import numpy as np
import pytest

from judder.analysis import signals as S
from judder.results import Result

FS = 1000.0


def _t(T, fs=FS):
    return np.arange(int(round(T * fs))) / fs


def test_rms_of_sine_is_amplitude_over_root2():
    t = _t(10.0)
    A = 2.5
    x = A * np.sin(2 * np.pi * 7.0 * t + 0.4)  # 70 whole periods
    assert S.rms(x) == pytest.approx(A / np.sqrt(2), rel=1e-6)
    # an offset counts unless detrended
    assert S.rms(x + 1.0) == pytest.approx(np.sqrt(A**2 / 2 + 1), rel=1e-6)
    assert S.rms(x + 1.0, detrend="constant") == pytest.approx(A / np.sqrt(2), rel=1e-6)
    assert S.rms(x + 3.0 * t, detrend="linear") == pytest.approx(A / np.sqrt(2), rel=2e-3)


def test_band_limited_rms_selects_one_component():
    t = _t(10.0)
    x = 1.0 * np.sin(2 * np.pi * 5 * t) + 2.0 * np.sin(2 * np.pi * 50 * t)
    assert S.rms(x, FS, band=(30, 80)) == pytest.approx(2 / np.sqrt(2), rel=0.01)
    assert S.rms(x, FS, band=(None, 15)) == pytest.approx(1 / np.sqrt(2), rel=0.01)
    assert S.rms(x, FS, band=(20, None)) == pytest.approx(2 / np.sqrt(2), rel=0.01)
    # forward-backward: -6 dB at the edge
    edge = S.rms(np.sin(2 * np.pi * 30 * _t(10.0)), FS, band=(30, None))
    assert edge == pytest.approx(0.5 / np.sqrt(2), rel=0.02)
    # zero phase: the filtered 50 Hz component lines up with the raw one
    y = S.bandpass(x, FS, (30, 80))
    ref = 2.0 * np.sin(2 * np.pi * 50 * t)
    assert np.max(np.abs(y - ref)[2000:-2000]) < 0.02
    with pytest.raises(ValueError):
        S.rms(x, band=(30, 80))  # no fs
    with pytest.raises(ValueError):
        S.bandpass(x, FS, (80, 30))


def test_welch_psd_integrates_to_variance():
    rng = np.random.default_rng(1)
    t = _t(60.0)
    x = (0.7 * np.sin(2 * np.pi * 15 * t) + 0.3 * np.sin(2 * np.pi * 40.3 * t)
         + rng.normal(0, 0.5, t.size) + 4.0)
    f, P = S.psd(x, FS, df=0.5)
    assert f[1] - f[0] == pytest.approx(0.5)
    var = np.var(x)
    assert np.sum(P) * (f[1] - f[0]) == pytest.approx(var, rel=0.01)
    assert S.band_rms(f, P) == pytest.approx(np.sqrt(var), rel=0.005)
    # a narrow band around one sine holds its mean square plus a little noise
    noise_density = 0.5**2 / (FS / 2)
    expect = np.sqrt(0.7**2 / 2 + noise_density * 4.0)
    assert S.band_rms(f, P, (13, 17)) == pytest.approx(expect, rel=0.03)


def test_amplitude_spectrum_and_peaks_of_sum_of_sines():
    rng = np.random.default_rng(2)
    t = _t(40.0)
    comps = [(3.1, 0.7), (12.5, 1.5), (40.3, 0.4)]  # off-bin frequencies on purpose
    x = sum(a * np.sin(2 * np.pi * f * t + k) for k, (f, a) in enumerate(comps))
    x = x + rng.normal(0, 0.02, t.size)
    f, A = S.amplitude_spectrum(x, FS, df=0.2)
    tab = S.peaks(f, A, n=3, prominence=0.05)
    assert len(tab) == 3
    got = tab.sort_values("frequency")
    for (fe, ae), fg, ag in zip(comps, got["frequency"], got["amplitude"], strict=True):
        assert fg == pytest.approx(fe, abs=0.01)
        assert ag == pytest.approx(ae, rel=0.01)
    assert list(tab["amplitude"]) == sorted(tab["amplitude"], reverse=True)  # largest first


def test_peaks_min_distance_and_prominence():
    f = np.linspace(0, 100, 1001)
    a = (1.0 * np.exp(-((f - 20) / 0.5) ** 2) + 0.6 * np.exp(-((f - 22) / 0.5) ** 2)
         + 0.05 * np.exp(-((f - 70) / 0.5) ** 2))
    assert len(S.peaks(f, a, n=None)) == 3
    near = S.peaks(f, a, n=None, min_distance=5.0)
    assert sorted(np.round(near["frequency"])) == [20, 70]
    big = S.peaks(f, a, n=None, prominence=0.1)
    assert sorted(np.round(big["frequency"])) == [20, 22]
    assert S.peaks(f, a, n=1)["frequency"].iloc[0] == pytest.approx(20, abs=1e-6)


def _rundown(fs=FS):
    v0, v1, dec = 180 / 3.6, 70 / 3.6, 0.2 * 9.81
    t = _t((v0 - v1) / dec, fs)
    return t, v0 - dec * t


def test_rms_in_speed_bins_follows_known_amplitude():
    t, v = _rundown()
    kmh = v * 3.6
    amp = 0.02 * kmh  # amplitude proportional to speed
    x = amp * np.sin(2 * np.pi * 40 * t)
    edges = np.arange(70, 181, 10.0)
    b = S.rms_in_bins(x, kmh, edges)
    assert b.count.sum() == t.size
    np.testing.assert_allclose(b.rms, 0.02 * b.centres / np.sqrt(2), rtol=0.01)
    # empty or thin bins are NaN, not zero
    b2 = S.rms_in_bins(x, kmh, [0, 50, 100], min_count=10)
    assert np.isnan(b2.rms[0]) and b2.count[0] == 0
    # running RMS with the mean speed per window
    tc, r, vm = S.running_rms(x, FS, window=0.5, ref=kmh)
    np.testing.assert_allclose(r, 0.02 * vm / np.sqrt(2), rtol=0.01)
    assert np.all(np.diff(tc) > 0) and np.all(np.diff(vm) < 0)


def test_spectrogram_scalings():
    t = _t(8.0)
    x = 1.2 * np.sin(2 * np.pi * 25 * t)
    sg = S.spectrogram(x, FS, nperseg=200, scaling="amplitude")  # 25 Hz is on a 5 Hz bin
    k = np.argmin(np.abs(sg.f - 25))
    np.testing.assert_allclose(sg.S[k], 1.2, rtol=1e-3)
    sp = S.spectrogram(x, FS, nperseg=200, scaling="psd", t0=2.0)
    np.testing.assert_allclose(np.sum(sp.S, axis=0) * (sp.f[1] - sp.f[0]), 1.2**2 / 2, rtol=0.02)
    assert sp.t[0] == pytest.approx(2.0 + 0.1)
    with pytest.raises(ValueError):
        S.spectrogram(x, FS, scaling="dB")


def test_result_wrappers_and_nonuniform_time():
    t = _t(4.0)
    x = 1.5 * np.sin(2 * np.pi * 10 * t)
    res = Result(t, {"sw.acc_y": x, "speed": 20 + 0 * t}, {"sw.acc_y": "m/s^2", "speed": "m/s"})
    assert S.rms_of(res, "sw.acc_y") == pytest.approx(S.rms(x))
    f, A = S.amplitude_spectrum_of(res, "sw.acc_y", df=0.5)
    assert A[np.argmin(np.abs(f - 10))] == pytest.approx(1.5, rel=0.01)
    tab = S.peaks_of(res, "sw.acc_y", n=1, spectrum={"df": 0.5})
    assert tab["frequency"].iloc[0] == pytest.approx(10, abs=0.05)
    assert S.rms_in_bins_of(res, "sw.acc_y", "speed", [19, 21]).rms[0] == pytest.approx(1.5 / np.sqrt(2))
    # a variable-step output is interpolated onto a uniform grid
    tn = np.sort(np.concatenate([t, t[:-1] + 0.3e-3]))
    rn = Result(tn, {"a": 1.5 * np.sin(2 * np.pi * 10 * tn)})
    with pytest.raises(ValueError):
        S.sample_rate(tn)
    xu, fs, t0 = S.channel(rn, "a", fs=500.0)
    assert fs == 500.0 and t0 == 0.0
    assert S.rms(xu) == pytest.approx(1.5 / np.sqrt(2), rel=1e-3)
    with pytest.raises(KeyError):
        S.rms_of(res, "nope")
