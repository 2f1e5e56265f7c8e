"""Order analysis with a known shaft angle (e.g. the wheel rotation angle during judder braking).

Brake torque variation is locked to the wheel: its frequency is ``f = n * omega / (2 pi)`` for
order ``n`` and wheel speed ``omega`` (rad/s), so during a run-down it sweeps while a structural
resonance stays put. Three views:

- ``order_spectrum``: resample to uniform angle increments (``resample_to_angle``) and FFT blocks
  of whole revolutions -> amplitude vs order (unit peak), per block and averaged. Order-locked
  content is periodic in angle whatever the speed, so it lands exactly on order bins.
- ``order_cuts``: amplitude and phase of orders 1, 2, ... vs speed by a least-squares fit of
  ``cos(n theta)``, ``sin(n theta)`` (plus mean and linear trend) over short windows of whole
  revolutions of the raw time signal. Chosen over picking bins of the angle-domain FFT because it
  needs no resampling or window correction, fits all orders jointly (no leakage between them) and
  gives phase; the window length in revolutions sets the order resolution (~1/revs) and the
  averaging along speed. Content at non-integer orders (a fixed resonance) leaks in by roughly the
  sidelobes of a rectangular window -- use more revolutions to suppress it.
- ``waterfall``: STFT amplitude vs frequency per time slice with the slice's wheel speed and
  reference (e.g. vehicle speed) -- a Campbell map; ``order_line(n)`` gives ``f = n omega / 2 pi``
  per slice to draw on it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as _sig
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

from judder.analysis.signals import as_signal, channel, spectrogram

TWO_PI = 2.0 * np.pi

__all__ = ["shaft_angle", "order_frequency", "AngleSignal", "resample_to_angle", "OrderSpectrum",
           "order_spectrum", "OrderCuts", "order_cuts", "Waterfall", "waterfall",
           "order_spectrum_of", "order_cuts_of", "waterfall_of"]


def shaft_angle(t, omega, theta0: float = 0.0) -> np.ndarray:
    """Angle (rad) from angular speed (rad/s) by trapezoidal integration; for a wheel rolling at
    speed ``v`` on radius ``r`` pass ``omega = v / r``."""
    t, omega = as_signal(t), as_signal(omega)
    return theta0 + cumulative_trapezoid(omega, t, initial=0.0)


def order_frequency(omega, n: float):
    """Frequency (Hz) of order ``n`` at shaft speed ``omega`` (rad/s)."""
    return n * np.asarray(omega, dtype=float) / TWO_PI


def _monotonic_angle(theta) -> np.ndarray:
    theta = as_signal(theta)
    if theta[-1] < theta[0]:  # a wheel turning backwards in the sign convention: same orders
        theta = -theta
    if np.any(np.diff(theta) <= 0):
        raise ValueError("shaft angle must increase strictly (the shaft may not stop or reverse)")
    return theta


@dataclass
class AngleSignal:
    theta: np.ndarray       # uniform angle grid, rad (relative to the run's first angle)
    t: np.ndarray           # time at each angle sample, s
    x: np.ndarray           # signal at each angle sample
    samples_per_rev: int


def resample_to_angle(t, x, theta, samples_per_rev: int = 64, max_order: float | None = None) -> AngleSignal:
    """Resample ``x(t)`` onto uniform angle increments ``2 pi / samples_per_rev``.

    Anti-aliasing: the angle grid resolves orders up to ``samples_per_rev / 2``. Before resampling,
    ``x`` is low-pass filtered (zero phase) at ``max_order`` (default ``samples_per_rev / 2.56``)
    times the lowest rotation frequency in the run, if that is below the time-domain Nyquist;
    orders above ``max_order`` at the slowest speed are then attenuated."""
    t, x = as_signal(t), as_signal(x)
    theta = _monotonic_angle(theta)
    if not (t.shape == x.shape == theta.shape):
        raise ValueError("t, x and theta must have the same length")
    spr = int(samples_per_rev)
    if spr < 4:
        raise ValueError("samples_per_rev must be at least 4")
    max_order = spr / 2.56 if max_order is None else float(max_order)
    dt = np.diff(t)
    fs = 1.0 / float(np.median(dt))
    f_rot_min = float(np.min(np.diff(theta) / dt)) / TWO_PI
    fc = max_order * f_rot_min
    if fc < 0.8 * fs / 2:
        sos = _sig.butter(8, fc, fs=fs, output="sos")
        x = _sig.sosfiltfilt(sos, x)
    dth = TWO_PI / spr
    th = (theta[0] + np.arange(int(np.floor((theta[-1] - theta[0]) / dth + 1e-9)) + 1) * dth)
    tg = np.interp(th, theta, t)  # theta(t) is smooth and monotonic: invert by interpolation
    xg = CubicSpline(t, x)(tg)
    return AngleSignal(th - theta[0], tg, xg, spr)


@dataclass
class OrderSpectrum:
    orders: np.ndarray   # shape (no,), resolution 1 / revs_per_block
    amp: np.ndarray      # unit peak, shape (nb, no): one row per block
    t: np.ndarray        # block centre time, s, shape (nb,)
    omega: np.ndarray    # mean shaft speed in the block, rad/s
    ref: np.ndarray | None  # mean of the reference signal (e.g. vehicle speed) in the block

    def mean(self) -> np.ndarray:
        """Power-averaged order spectrum (unit peak), shape (no,)."""
        return np.sqrt(np.mean(self.amp ** 2, axis=0))


def order_spectrum(ang: AngleSignal, revs_per_block: int = 8, overlap: float = 0.5, window="hann",
                   ref_t=None, ref=None) -> OrderSpectrum:
    """FFT of blocks of ``revs_per_block`` whole revolutions of an angle-domain signal.

    Amplitude in unit peak (window coherent gain removed; exact for a constant-amplitude integer
    order). ``ref`` sampled at ``ref_t`` (e.g. vehicle speed vs time) is averaged per block."""
    spr = ang.samples_per_rev
    nb = int(revs_per_block) * spr
    if nb > ang.x.size:
        raise ValueError("fewer revolutions in the run than revs_per_block")
    step = max(int(round(nb * (1 - overlap))), 1)
    starts = np.arange(0, ang.x.size - nb + 1, step)
    w = _sig.get_window(window, nb)
    seg = np.stack([ang.x[s:s + nb] for s in starts])
    seg = seg - seg.mean(axis=1, keepdims=True)
    X = np.fft.rfft(seg * w, axis=1)
    amp = 2.0 * np.abs(X) / w.sum()
    amp[:, 0] /= 2.0
    orders = np.arange(X.shape[1]) / revs_per_block
    tb = ang.t[starts + nb // 2]
    omega = (ang.theta[starts + nb - 1] - ang.theta[starts]) / (ang.t[starts + nb - 1] - ang.t[starts])
    refb = None
    if ref is not None:
        ref_t, ref = as_signal(ref_t), as_signal(ref)
        refb = np.array([np.mean(np.interp(ang.t[s:s + nb], ref_t, ref)) for s in starts])
    return OrderSpectrum(orders, amp, tb, omega, refb)


@dataclass
class OrderCuts:
    orders: np.ndarray     # shape (no,)
    amplitude: np.ndarray  # unit peak, shape (nw, no)
    phase: np.ndarray      # rad, x ~ A cos(n theta + phase), shape (nw, no)
    t: np.ndarray          # window centre time, s
    omega: np.ndarray      # mean shaft speed in the window, rad/s
    ref: np.ndarray | None  # mean of the reference signal in the window

    def cut(self, n: float) -> np.ndarray:
        """Amplitude of order ``n`` vs window."""
        k = np.flatnonzero(np.isclose(self.orders, n))
        if k.size == 0:
            raise KeyError(f"order {n} was not fitted (orders: {self.orders.tolist()})")
        return self.amplitude[:, k[0]]


def order_cuts(t, x, theta, orders=(1, 2), revs: float = 4.0, step_revs: float = 1.0,
               ref=None, trend: bool = True, weight: str = "boxcar") -> OrderCuts:
    """Order amplitudes vs speed by least squares on windows of ``revs`` revolutions every
    ``step_revs`` revolutions (see the module notes). ``ref`` (same samples as ``x``, e.g. vehicle
    speed) is averaged per window. ``trend`` adds a linear term so that slow drift (e.g. the
    deceleration offset of an accelerometer) does not leak into the low orders. ``weight="hann"``
    weights the fit by a Hann window over the window's angle: sidelobe leakage from content far
    from the fitted orders drops (-31 dB and falling vs -13 dB), at the price of a main lobe twice
    as wide (content within ~2/revs orders leaks more) and ~1.5x the noise."""
    if weight not in ("boxcar", "hann"):
        raise ValueError("weight must be 'boxcar' or 'hann'")
    t, x = as_signal(t), as_signal(x)
    theta = _monotonic_angle(theta)
    if not (t.shape == x.shape == theta.shape):
        raise ValueError("t, x and theta must have the same length")
    orders = np.atleast_1d(np.asarray(orders, dtype=float))
    if ref is not None:
        ref = as_signal(ref)
    span = revs * TWO_PI
    starts = theta[0] + np.arange(0.0, theta[-1] - theta[0] - span + 1e-12, step_revs * TWO_PI)
    if starts.size == 0:
        raise ValueError("run shorter than one window of revs revolutions")
    ncol = 1 + int(trend) + 2 * orders.size
    rows = []
    for s in starts:
        i0, i1 = np.searchsorted(theta, [s, s + span])
        if i1 - i0 < ncol + 2:
            raise ValueError("too few samples per window: raise revs or the sample rate")
        tt, th, xx = t[i0:i1], theta[i0:i1], x[i0:i1]
        tc = 0.5 * (tt[0] + tt[-1])
        cols = [np.ones_like(tt)] + ([tt - tc] if trend else [])
        for n in orders:
            cols += [np.cos(n * th), np.sin(n * th)]
        M = np.column_stack(cols)
        if weight == "hann":  # sqrt of the weight on rows = weighted least squares
            sw = np.abs(np.sin(np.pi * (th - s) / span))
            M, xx = M * sw[:, None], xx * sw
        c, *_ = np.linalg.lstsq(M, xx, rcond=None)
        a, b = c[1 + int(trend)::2], c[2 + int(trend)::2]
        om = (th[-1] - th[0]) / (tt[-1] - tt[0])
        rows.append((np.hypot(a, b), np.arctan2(-b, a), tc, om,
                     np.mean(ref[i0:i1]) if ref is not None else np.nan))
    amp, ph, tc, om, rm = (np.array(v) for v in zip(*rows, strict=True))
    return OrderCuts(orders, amp, ph, tc, om, rm if ref is not None else None)


@dataclass
class Waterfall:
    f: np.ndarray       # Hz, shape (nf,)
    t: np.ndarray       # slice centre time, s, shape (nt,)
    amp: np.ndarray     # unit peak (or unit^2/Hz), shape (nt, nf)
    omega: np.ndarray | None  # shaft speed at the slice centre, rad/s
    ref: np.ndarray | None    # reference (e.g. vehicle speed) at the slice centre
    scaling: str

    def order_line(self, n: float) -> np.ndarray:
        """``f = n * omega / (2 pi)`` at each slice, to draw over the map."""
        if self.omega is None:
            raise ValueError("waterfall was built without the shaft speed")
        return order_frequency(self.omega, n)

    def ridge(self, fmin: float = 0.0, fmax: float | None = None) -> np.ndarray:
        """Frequency of the largest amplitude in each slice within ``[fmin, fmax]``."""
        m = (self.f >= fmin) & (self.f <= (fmax if fmax is not None else np.inf))
        return self.f[m][np.argmax(self.amp[:, m], axis=1)]


def waterfall(x, fs: float, omega=None, ref=None, t0: float = 0.0, nperseg: int | None = None,
              df: float | None = None, overlap: float = 0.75, window="hann",
              scaling: str = "amplitude") -> Waterfall:
    """Campbell/waterfall map: STFT of ``x`` (uniform, rate ``fs``) with the shaft speed ``omega``
    and a reference (both sampled like ``x``) taken at each slice centre. The slice length
    (``df`` = 1/length) trades frequency resolution against the sweep within one slice."""
    x = as_signal(x)
    sg = spectrogram(x, fs, nperseg=nperseg, df=df, window=window, overlap=overlap,
                     scaling=scaling, t0=t0)
    ts = t0 + np.arange(x.size) / fs
    om = np.interp(sg.t, ts, as_signal(omega)) if omega is not None else None
    rf = np.interp(sg.t, ts, as_signal(ref)) if ref is not None else None
    return Waterfall(sg.f, sg.t, sg.S.T, om, rf, scaling)


# --- Result wrappers -----------------------------------------------------------------------------

def _shaft(res, angle: str | None, omega: str | None, radius: float | None):
    """Shaft angle from an angle channel, or by integrating a speed channel (divided by
    ``radius`` when it is a road speed in m/s)."""
    if (angle is None) == (omega is None):
        raise ValueError("give exactly one of angle= (rad) or omega= (rad/s, or m/s with radius=)")
    if angle is not None:
        return np.unwrap(np.asarray(res[angle], dtype=float))  # a channel may wrap at +-pi
    w = np.asarray(res[omega], dtype=float) / (radius if radius else 1.0)
    return shaft_angle(res.t, w)


def order_spectrum_of(res, name: str, angle: str | None = None, omega: str | None = None,
                      radius: float | None = None, ref: str | None = None, samples_per_rev: int = 64,
                      **kw) -> OrderSpectrum:
    th = _shaft(res, angle, omega, radius)
    ang = resample_to_angle(res.t, res[name], th, samples_per_rev)
    return order_spectrum(ang, ref_t=res.t if ref else None, ref=res[ref] if ref else None, **kw)


def order_cuts_of(res, name: str, angle: str | None = None, omega: str | None = None,
                  radius: float | None = None, ref: str | None = None, **kw) -> OrderCuts:
    th = _shaft(res, angle, omega, radius)
    return order_cuts(res.t, res[name], th, ref=res[ref] if ref else None, **kw)


def waterfall_of(res, name: str, angle: str | None = None, omega: str | None = None,
                 radius: float | None = None, ref: str | None = None, fs: float | None = None,
                 **kw) -> Waterfall:
    x, fs, t0 = channel(res, name, fs)
    ts = t0 + np.arange(x.size) / fs
    w = None
    if angle is not None or omega is not None:
        th = _shaft(res, angle, omega, radius)
        w = np.gradient(th, res.t)  # speed from angle, any sampling
        w = np.interp(ts, res.t, np.abs(w))
    r = np.interp(ts, res.t, res[ref]) if ref else None
    return waterfall(x, fs, omega=w, ref=r, t0=t0, **kw)
