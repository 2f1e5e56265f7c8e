"""Downsampling a channel does not fold content above the new Nyquist frequency back into the band
(np.interp alone did: a 450 Hz line sampled at 200 Hz appears at 50 Hz with its full amplitude), and
the path analysis' body components from scipy's connected_components."""

import numpy as np
import pytest

from judder.analysis import signals as S
from judder.analysis.paths import _components
from judder.results import Result


def _two_lines(t):
    return np.sin(2 * np.pi * 10 * t), 0.8 * np.sin(2 * np.pi * 450 * t)


@pytest.mark.parametrize("fs", [200.0, 230.0])   # rational ratio (resample_poly), and 230/1000 too
def test_downsampling_removes_content_above_the_new_nyquist(fs):
    t = np.arange(0, 4.0, 1e-3)                    # 1000 Hz
    low, high = _two_lines(t)
    res = Result(t, {"a": low + high})
    x, fs_out, t0 = S.channel(res, "a", fs=fs)
    tu = t0 + np.arange(len(x)) / fs_out
    assert fs_out == fs and len(x) == int(np.floor(3.999 * fs + 1e-9)) + 1
    inner = slice(len(x) // 8, -len(x) // 8)       # away from the filters' ends
    assert np.abs(x[inner] - np.sin(2 * np.pi * 10 * tu[inner])).max() < 0.02
    assert S.rms(x[inner]) == pytest.approx(1 / np.sqrt(2), rel=0.01)


def test_downsampling_a_variable_step_run():
    t = np.sort(np.concatenate([np.arange(0, 4.0, 1e-3), np.arange(0, 4.0 - 1e-3, 1e-3) + 0.3e-3]))
    res = Result(t, {"a": sum(_two_lines(t))})
    x, fs, t0 = S.channel(res, "a", fs=200.0)
    inner = slice(len(x) // 8, -len(x) // 8)
    tu = t0 + np.arange(len(x)) / fs
    assert np.abs(x[inner] - np.sin(2 * np.pi * 10 * tu[inner])).max() < 0.05


def test_upsampling_and_native_rate_unchanged():
    t = np.arange(0, 1.0, 1e-3)
    res = Result(t, {"a": np.sin(2 * np.pi * 10 * t)})
    assert np.array_equal(S.channel(res, "a")[0], res["a"])
    x, fs, _ = S.channel(res, "a", fs=2000.0)
    assert np.allclose(x, np.interp(np.arange(len(x)) / 2000.0, t, res["a"]))


def test_components_of_a_body_graph():
    # bodies 0-1-2 joined, 3 alone, 4-5 joined; pairs with ground (index 6) do not join anything
    lab = _components(6, [(0, 1), (2, 1), (4, 5), (3, 6), (0, 6), (5, 6)])
    assert lab[0] == lab[1] == lab[2] and lab[4] == lab[5]
    assert len({lab[0], lab[3], lab[4]}) == 3
    assert len(set(_components(3, []))) == 3
