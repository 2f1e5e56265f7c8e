"""Signal analysis of simulated (or measured) channels: RMS, spectra, spectrogram, peaks.

Every function takes a 1-D array and its sample rate ``fs`` in Hz; the ``*_of`` wrappers take a
:class:`judder.results.Result` and a channel name. Scaling conventions (one-sided spectra):

- ``psd``: power spectral density in unit^2/Hz; ``sum(P) * df`` is the mean square of the
  (detrended) signal, i.e. its variance with the default ``detrend="constant"`` (Parseval).
- ``amplitude_spectrum``: amplitude in unit **peak** -- a sine ``A sin(2 pi f t)`` reads ``A`` at
  ``f``. The default flat-top window keeps that true (to ~0.1 %) when ``f`` falls between bins;
  with Hann the reading can be up to 15 % low (scalloping).
- ``spectrogram``: the same two scalings per time slice (``scaling="psd"`` or ``"amplitude"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as _sig

__all__ = [
    "as_signal", "sample_rate", "bandpass", "rms", "rms_in_bins", "running_rms", "psd",
    "amplitude_spectrum", "spectrogram", "Spectrogram", "peaks", "band_rms", "BinnedRMS",
    "rms_of", "rms_in_bins_of", "running_rms_of", "psd_of", "amplitude_spectrum_of",
    "spectrogram_of", "peaks_of", "channel",
]


def as_signal(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ValueError(f"expected a 1-D signal, got shape {a.shape}")
    if a.size < 2:
        raise ValueError("signal needs at least 2 samples")
    if not np.all(np.isfinite(a)):
        raise ValueError("signal contains NaN or inf")
    return a


def sample_rate(t, rtol: float = 1e-6) -> float:
    """Sample rate of a uniformly sampled time vector; raises if the steps differ by more than rtol."""
    t = as_signal(t)
    dt = np.diff(t)
    h = float(np.median(dt))
    if h <= 0 or np.max(np.abs(dt - h)) > rtol * h:
        raise ValueError("time vector is not uniformly sampled; resample first (see channel())")
    return 1.0 / h


def _nperseg(n: int, fs: float, nperseg: int | None, df: float | None) -> int:
    # A frequency resolution in Hz is the engineer's way to choose a segment length.
    if df is not None:
        nperseg = int(round(fs / df))
    if nperseg is None:
        nperseg = min(n, 1 << max(int(np.log2(n / 8)), 4))  # ~8 segments (Welch) by default
    return int(min(max(nperseg, 4), n))


# --- filtering and RMS ---------------------------------------------------------------------------

def bandpass(x, fs: float, band: tuple[float | None, float | None], order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth (``sosfiltfilt``): ``band=(lo, hi)`` in Hz, either may be None
    (high-pass / low-pass). Zero phase so that filtered and raw histories line up in time; the
    forward-backward pass squares the magnitude, so an edge is at -6 dB (not -3 dB) and the
    roll-off is twice as steep as ``order`` alone."""
    x = as_signal(x)
    lo, hi = band
    nyq = fs / 2
    if lo is not None and lo <= 0:
        lo = None
    if hi is not None and hi >= nyq:
        hi = None
    if lo is None and hi is None:
        return x.copy()
    if lo is not None and hi is not None:
        if not lo < hi:
            raise ValueError(f"band lower edge {lo} must be below the upper edge {hi}")
        sos = _sig.butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
    elif lo is not None:
        sos = _sig.butter(order, lo, btype="highpass", fs=fs, output="sos")
    else:
        sos = _sig.butter(order, hi, btype="lowpass", fs=fs, output="sos")
    return _sig.sosfiltfilt(sos, x)


def _prepare(x, fs, detrend, band, order):
    x = as_signal(x)
    if detrend:
        x = _sig.detrend(x, type=detrend)
    if band is not None:
        if fs is None:
            raise ValueError("a band needs the sample rate fs")
        x = bandpass(x, fs, band, order)
    return x


def rms(x, fs: float | None = None, detrend: str | None = None,
        band: tuple[float | None, float | None] | None = None, order: int = 4) -> float:
    """RMS of the whole signal, optionally after ``detrend`` ("constant" removes the mean,
    "linear" a straight line) and a zero-phase Butterworth ``band`` (needs ``fs``)."""
    x = _prepare(x, fs, detrend, band, order)
    return float(np.sqrt(np.mean(x * x)))


@dataclass
class BinnedRMS:
    """RMS of a signal in bins of a reference signal (e.g. vehicle speed)."""
    edges: np.ndarray    # bin edges of the reference, shape (m+1,)
    centres: np.ndarray  # bin centres, shape (m,)
    rms: np.ndarray      # RMS per bin, NaN where the bin holds fewer than min_count samples
    count: np.ndarray    # samples per bin


def rms_in_bins(x, ref, edges, fs: float | None = None, detrend: str | None = None,
                band=None, order: int = 4, min_count: int = 1) -> BinnedRMS:
    """RMS of ``x`` over the samples whose ``ref`` value falls in each bin ``[e_i, e_i+1)``.

    Detrending and filtering act on the whole run first (filtering short pieces would ring)."""
    x = _prepare(x, fs, detrend, band, order)
    ref = as_signal(ref)
    if ref.shape != x.shape:
        raise ValueError("x and ref must have the same length")
    edges = np.asarray(edges, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError("edges must be increasing, at least 2 values")
    idx = np.digitize(ref, edges) - 1
    idx[ref == edges[-1]] = edges.size - 2  # include the last edge in the last bin
    m = edges.size - 1
    ok = (idx >= 0) & (idx < m)
    count = np.bincount(idx[ok], minlength=m)
    ss = np.bincount(idx[ok], weights=x[ok] ** 2, minlength=m)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.sqrt(ss / count)
    r[count < max(min_count, 1)] = np.nan
    return BinnedRMS(edges, 0.5 * (edges[1:] + edges[:-1]), r, count)


def running_rms(x, fs: float, window: float, step: float | None = None, ref=None,
                detrend: str | None = None, band=None, order: int = 4):
    """RMS over sliding windows of ``window`` seconds every ``step`` seconds (default window/2).

    Returns ``(t_centre, rms, ref_mean)``; ``ref_mean`` is the mean of ``ref`` (e.g. speed) in each
    window, or None -- plot rms against it for "RMS vs speed" with a fixed time window."""
    x = _prepare(x, fs, detrend, band, order)
    w = max(int(round(window * fs)), 1)
    s = max(int(round((step if step is not None else window / 2) * fs)), 1)
    if w > x.size:
        raise ValueError("window longer than the signal")
    starts = np.arange(0, x.size - w + 1, s)
    c = np.concatenate([[0.0], np.cumsum(x * x)])  # O(n) window sums
    r = np.sqrt((c[starts + w] - c[starts]) / w)
    tc = (starts + (w - 1) / 2) / fs
    refm = None
    if ref is not None:
        ref = as_signal(ref)
        cr = np.concatenate([[0.0], np.cumsum(ref)])
        refm = (cr[starts + w] - cr[starts]) / w
    return tc, r, refm


# --- spectra -------------------------------------------------------------------------------------

def psd(x, fs: float, nperseg: int | None = None, df: float | None = None, window="hann",
        overlap: float = 0.5, detrend: str | bool = "constant"):
    """Welch PSD, one-sided, unit^2/Hz. Returns ``(f, P)``. Choose the resolution by ``df`` (Hz) or
    ``nperseg`` (samples)."""
    x = as_signal(x)
    n = _nperseg(x.size, fs, nperseg, df)
    return _sig.welch(x, fs, window=window, nperseg=n, noverlap=int(overlap * n), detrend=detrend,
                      scaling="density", return_onesided=True)


def _peak_from_power(f, p, n):
    # scipy's one-sided "spectrum" scaling gives A^2/2 for a sine (doubled bins); peak = sqrt(2 P).
    a = np.sqrt(2.0 * p)
    a[..., 0] = np.sqrt(p[..., 0])  # DC is not doubled
    if n % 2 == 0:
        a[..., -1] = np.sqrt(p[..., -1])  # nor is the Nyquist bin
    return a


def amplitude_spectrum(x, fs: float, nperseg: int | None = None, df: float | None = None,
                       window="flattop", overlap: float = 0.5, detrend: str | bool = "constant"):
    """Averaged amplitude spectrum in unit peak (power-averaged over Welch segments). Returns
    ``(f, A)``. Flat-top by default for correct amplitudes; note its main lobe is ~4 bins wide."""
    x = as_signal(x)
    n = _nperseg(x.size, fs, nperseg, df)
    f, p = _sig.welch(x, fs, window=window, nperseg=n, noverlap=int(overlap * n), detrend=detrend,
                      scaling="spectrum", return_onesided=True)
    return f, _peak_from_power(f, p, n)


@dataclass
class Spectrogram:
    f: np.ndarray       # Hz, shape (nf,)
    t: np.ndarray       # segment centre times, s, shape (nt,)
    S: np.ndarray       # shape (nf, nt): unit^2/Hz ("psd") or unit peak ("amplitude")
    scaling: str


def spectrogram(x, fs: float, nperseg: int | None = None, df: float | None = None, window="hann",
                overlap: float = 0.75, scaling: str = "amplitude", detrend="constant",
                t0: float = 0.0) -> Spectrogram:
    """Short-time spectrum (STFT magnitude) of ``x``; ``t0`` is the time of the first sample."""
    x = as_signal(x)
    n = _nperseg(x.size, fs, nperseg, df) if (nperseg or df) else min(x.size, 256)
    if scaling not in ("psd", "amplitude"):
        raise ValueError("scaling must be 'psd' or 'amplitude'")
    f, t, s = _sig.spectrogram(x, fs, window=window, nperseg=n, noverlap=int(overlap * n),
                               detrend=detrend, scaling="density" if scaling == "psd" else "spectrum",
                               mode="psd")
    if scaling == "amplitude":
        s = _peak_from_power(f, s.T, n).T
    return Spectrogram(f, t + t0, s, scaling)


def peaks(f, a, n: int | None = 10, min_distance: float | None = None,
          prominence: float | None = None, height: float | None = None, interpolate: bool = True):
    """Table of spectral peaks, largest first: DataFrame with ``frequency``, ``amplitude``,
    ``prominence``. ``min_distance`` in Hz, ``prominence``/``height`` in the units of ``a``.

    ``interpolate`` refines frequency by the power centroid of the 7 bins around the maximum:
    for an isolated sine under a symmetric window (Hann, flat-top) it is within ~0.01 bin, where a
    parabola through the flat top of a flat-top lobe errs by ~0.15 bin. Peaks closer than 3 bins
    pull each other's centroid (so does the mirror image for a peak within 3 bins of 0 Hz).
    The amplitude is left at the bin value, which the flat-top window makes correct."""
    import pandas as pd
    f = as_signal(f)
    a = np.asarray(a, dtype=float)
    if a.shape != f.shape:
        raise ValueError("f and a must have the same shape")
    df = f[1] - f[0]
    dist = None if not min_distance else max(int(round(min_distance / df)), 1)
    idx, props = _sig.find_peaks(a, distance=dist, prominence=prominence if prominence is not None else 0,
                                 height=height)
    order = np.argsort(a[idx])[::-1]
    if n is not None:
        order = order[:n]
    idx = idx[order]
    freq = f[idx].astype(float)
    if interpolate:
        for k, i in enumerate(idx):
            s = slice(max(i - 3, 0), min(i + 4, a.size))
            w = a[s] ** 2
            if w.sum() > 0:
                freq[k] = float(np.sum(f[s] * w) / w.sum())
    return pd.DataFrame({"frequency": freq, "amplitude": a[idx], "prominence": props["prominences"][order]})


def band_rms(f, P, band: tuple[float | None, float | None] = (None, None)) -> float:
    """RMS in a frequency band from a one-sided PSD: ``sqrt(sum(P) * df)`` over the bins whose
    centre lies in ``[lo, hi]``. Welch bins stand for ``df``-wide strips, so the rectangle sum (not
    the trapezoid) is what makes the whole band equal the signal's mean square (Parseval)."""
    f = as_signal(f)
    P = np.asarray(P, dtype=float)
    lo, hi = band
    m = np.ones(f.shape, bool)
    if lo is not None:
        m &= f >= lo
    if hi is not None:
        m &= f <= hi
    return float(np.sqrt(np.sum(P[m]) * (f[1] - f[0])))


# --- Result wrappers -----------------------------------------------------------------------------

def channel(res, name: str, fs: float | None = None):
    """``(x, fs, t0)`` of a Result's channel. A uniformly sampled run is used as is; otherwise (or
    when ``fs`` differs from the run's rate) it is linearly interpolated onto a uniform grid at
    ``fs`` (default: 1 / median step) -- spectra need uniform samples. Below the run's rate the
    channel is low-passed first, so content above the new Nyquist frequency does not fold back:
    ``resample_poly`` for a rational rate ratio, else a zero-phase Butterworth low-pass at 0.8
    times the new Nyquist frequency, then the interpolation."""
    t = as_signal(res.t)
    x = as_signal(res[name])
    try:
        fs0 = sample_rate(t)
    except ValueError:
        fs0 = None
    if fs0 is not None and (fs is None or abs(fs - fs0) <= 1e-9 * fs0):
        return x, fs0, float(t[0])
    fs_native = fs0 or 1.0 / float(np.median(np.diff(t)))
    fs = fs or fs_native
    tu = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fs + 1e-9)) + 1) / fs
    if fs >= fs_native * (1 - 1e-9):
        return np.interp(tu, t, x), float(fs), float(t[0])
    return _downsample(t, x, fs0, fs_native, fs, tu), float(fs), float(t[0])


def _downsample(t, x, fs0, fs_native, fs, tu) -> np.ndarray:
    from fractions import Fraction

    ratio = Fraction(fs / fs_native).limit_denominator(1000)
    if fs0 is not None and abs(float(ratio) * fs_native - fs) <= 1e-9 * fs:
        return _sig.resample_poly(x, ratio.numerator, ratio.denominator)[:len(tu)]
    if fs0 is None:  # non-uniform steps: onto a uniform grid at the native rate first
        tn = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * fs_native + 1e-9)) + 1) / fs_native
        xn = np.interp(tn, t, x)
    else:
        tn, xn = t, x
    sos = _sig.butter(8, 0.8 * fs / 2, fs=fs_native, output="sos")
    return np.interp(tu, tn, _sig.sosfiltfilt(sos, xn))


def rms_of(res, name: str, fs: float | None = None, **kw) -> float:
    x, fs, _ = channel(res, name, fs)
    return rms(x, fs, **kw)


def rms_in_bins_of(res, name: str, ref: str, edges, fs: float | None = None, **kw) -> BinnedRMS:
    x, fs, _ = channel(res, name, fs)
    r, _, _ = channel(res, ref, fs)
    return rms_in_bins(x, r, edges, fs, **kw)


def running_rms_of(res, name: str, window: float, ref: str | None = None, fs: float | None = None, **kw):
    x, fs, t0 = channel(res, name, fs)
    r = channel(res, ref, fs)[0] if ref is not None else None
    tc, v, rm = running_rms(x, fs, window, ref=r, **kw)
    return tc + t0, v, rm


def psd_of(res, name: str, fs: float | None = None, **kw):
    x, fs, _ = channel(res, name, fs)
    return psd(x, fs, **kw)


def amplitude_spectrum_of(res, name: str, fs: float | None = None, **kw):
    x, fs, _ = channel(res, name, fs)
    return amplitude_spectrum(x, fs, **kw)


def spectrogram_of(res, name: str, fs: float | None = None, **kw) -> Spectrogram:
    x, fs, t0 = channel(res, name, fs)
    return spectrogram(x, fs, t0=t0, **kw)


def peaks_of(res, name: str, fs: float | None = None, spectrum: dict | None = None, **kw):
    """Peaks table of a channel's amplitude spectrum (``spectrum`` = its keyword arguments)."""
    f, a = amplitude_spectrum_of(res, name, fs, **(spectrum or {}))
    return peaks(f, a, **kw)
