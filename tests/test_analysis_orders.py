"""Order analysis on a synthetic judder run-down: wheel from 180 to 70 km/h at 0.2 g, r = 0.3 m."""

import numpy as np
import pytest

from judder.analysis import orders as O
from judder.analysis.signals import peaks
from judder.results import Result

FS = 1000.0
R = 0.3
V0, V1, DEC = 180 / 3.6, 70 / 3.6, 0.2 * 9.81
A1, A2 = 0.8, 0.3


@pytest.fixture(scope="module")
def rundown():
    t = np.arange(int((V0 - V1) / DEC * FS)) / FS
    v = V0 - DEC * t
    omega = v / R
    theta = O.shaft_angle(t, omega)
    return t, v, omega, theta


def _orders12(theta, a1=A1, a2=A2):
    return a1 * np.cos(theta + 0.3) + a2 * np.sin(2 * theta - 1.0)


def test_shaft_angle_integrates_speed(rundown):
    t, v, omega, theta = rundown
    exact = (V0 * t - 0.5 * DEC * t**2) / R  # closed form for a linear run-down
    np.testing.assert_allclose(theta, exact, atol=1e-9)
    assert O.order_frequency(omega[0], 1) == pytest.approx(V0 / R / (2 * np.pi))
    with pytest.raises(ValueError):
        O.order_cuts(t, t, np.sin(t))  # non-monotonic angle


def test_order_spectrum_of_rundown(rundown):
    t, v, omega, theta = rundown
    x = _orders12(theta)
    ang = O.resample_to_angle(t, x, theta, samples_per_rev=64)
    assert np.allclose(np.diff(ang.theta), 2 * np.pi / 64)
    sp = O.order_spectrum(ang, revs_per_block=8, ref_t=t, ref=v * 3.6)
    m = sp.mean()
    tab = peaks(sp.orders, m, n=2, interpolate=False)
    assert sorted(tab["frequency"]) == [1.0, 2.0]  # "frequency" column holds orders here
    i1, i2 = np.searchsorted(sp.orders, [1.0, 2.0])
    np.testing.assert_allclose(sp.amp[:, i1], A1, rtol=0.02)
    np.testing.assert_allclose(sp.amp[:, i2], A2, rtol=0.02)
    # block speeds follow the run-down; the reference is the block mean of km/h
    assert np.all(np.diff(sp.omega) < 0)
    np.testing.assert_allclose(sp.ref, sp.omega * R * 3.6, rtol=2e-3)


def test_order_cuts_flat_for_constant_amplitude(rundown):
    t, v, omega, theta = rundown
    x = _orders12(theta) + 0.05 + 0.4 * t  # offset and drift must not leak into the orders
    c = O.order_cuts(t, x, theta, orders=(1, 2), revs=4, ref=v * 3.6)
    assert c.amplitude.shape[1] == 2 and len(c.t) > 200
    np.testing.assert_allclose(c.cut(1), A1, rtol=0.02)
    np.testing.assert_allclose(c.cut(2), A2, rtol=0.02)
    # phase of x = A cos(n theta + phase)
    np.testing.assert_allclose(c.phase[:, 0], 0.3, atol=1e-3)
    np.testing.assert_allclose(c.phase[:, 1], -1.0 - np.pi / 2, atol=1e-3)
    assert c.ref[0] > 175 and c.ref[-1] < 75
    with pytest.raises(KeyError):
        c.cut(3)


def test_order_cuts_with_noise_and_weighting(rundown):
    t, v, omega, theta = rundown
    rng = np.random.default_rng(0)
    x = _orders12(theta) + rng.normal(0, 0.1, t.size)
    for w in ("boxcar", "hann"):
        c = O.order_cuts(t, x, theta, orders=(1, 2), revs=8, weight=w)
        # noise scatters single windows; the level along the run is unbiased
        assert np.mean(c.cut(1)) == pytest.approx(A1, rel=0.02)
        assert np.mean(c.cut(2)) == pytest.approx(A2, rel=0.02)


def test_order_cuts_follow_amplitude_ramp(rundown):
    t, v, omega, theta = rundown
    kmh = v * 3.6
    a1 = 0.2 + 0.01 * (kmh - 70)  # 0.2 at 70 km/h to 1.3 at 180 km/h
    a2 = 0.5 - 0.002 * (kmh - 70)
    x = a1 * np.cos(theta) + a2 * np.cos(2 * theta + 1)
    c = O.order_cuts(t, x, theta, orders=(1, 2), revs=4, ref=kmh)
    np.testing.assert_allclose(c.cut(1), 0.2 + 0.01 * (c.ref - 70), rtol=0.02)
    np.testing.assert_allclose(c.cut(2), 0.5 - 0.002 * (c.ref - 70), rtol=0.02)
    # and it is a ramp, not flat
    assert c.cut(1)[0] > 5 * c.cut(1)[-1]


def test_waterfall_ridge_follows_order_line(rundown):
    t, v, omega, theta = rundown
    x = _orders12(theta, a1=1.0, a2=0.2)
    wf = O.waterfall(x, FS, omega=omega, ref=v * 3.6, df=1.0, overlap=0.5)
    assert wf.amp.shape == (wf.t.size, wf.f.size)
    df = wf.f[1] - wf.f[0]
    line = wf.order_line(1)
    assert line[0] == pytest.approx(V0 / R / (2 * np.pi), rel=0.02)
    np.testing.assert_array_less(np.abs(wf.ridge(0, 40) - line), df)
    wf2 = O.waterfall(_orders12(theta, a1=0.2, a2=1.0), FS, omega=omega, df=1.0, overlap=0.5)
    np.testing.assert_array_less(np.abs(wf2.ridge(0, 70) - wf2.order_line(2)), df)
    # the ridge is not just a constant: it sweeps from ~26.5 Hz down to ~10 Hz
    assert wf.ridge(0, 40)[0] - wf.ridge(0, 40)[-1] > 14
    with pytest.raises(ValueError):
        O.waterfall(x, FS).order_line(1)


def test_result_wrappers(rundown):
    t, v, omega, theta = rundown
    x = _orders12(theta)
    res = Result(t, {"tierod.acc_y": x, "speed": v, "wheel.angle": np.angle(np.exp(1j * theta))},
                 {"tierod.acc_y": "m/s^2", "speed": "m/s", "wheel.angle": "rad"})
    c = O.order_cuts_of(res, "tierod.acc_y", omega="speed", radius=R, ref="speed")
    np.testing.assert_allclose(c.cut(2), A2, rtol=0.02)
    c2 = O.order_cuts_of(res, "tierod.acc_y", angle="wheel.angle")  # wrapped angle channel
    np.testing.assert_allclose(c2.cut(1), A1, rtol=0.02)
    sp = O.order_spectrum_of(res, "tierod.acc_y", angle="wheel.angle", ref="speed")
    assert sp.mean()[np.searchsorted(sp.orders, 1.0)] == pytest.approx(A1, rel=0.02)
    wf = O.waterfall_of(res, "tierod.acc_y", omega="speed", radius=R, ref="speed", df=1.0)
    assert np.max(np.abs(wf.ridge(0, 40) - wf.order_line(1))) < 1.0
    with pytest.raises(ValueError):
        O.order_cuts_of(res, "tierod.acc_y")
