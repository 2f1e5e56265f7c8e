"""Comparing a measured run with a simulated one, channel by channel (docs/analysis.md, "Measured runs").

The measured run (already in judder names and SI, ``load``) is brought onto the simulation's time
grid: resampled to its rate (anti-alias filtered when going down), shifted by the alignment
(``align``; a sub-sample shift by a cubic spline) and cut to the common time span. Then, per pair:

- ``time_shift`` (s): the alignment's shift, ``measured(t) = simulated(t - shift)``.
- ``level_ratio``: RMS measured / RMS simulated in the band, each from its Welch PSD (Parseval,
  ``analysis.signals.band_rms``), ``level_db = 20 log10(level_ratio)``.
- ``peak_frequency_error`` (Hz): the frequency of the largest peak of the measured PSD in the band
  minus that of the simulated one (frequencies refined by the power centroid, ``analysis.signals.peaks``).
- ``coherence``: the magnitude-squared coherence (``scipy.signal.coherence``, the PSDs' segments)
  averaged over the band weighted by ``sqrt(P_sim P_measured)`` (so that the bins where the runs
  have power count, not the empty ones between tones), and per octave band in ``coherence_bands``.
- ``order_cut_correlation``: when a wheel-angle channel is in both runs, the correlation coefficient
  of the order-1 and order-2 amplitudes (``analysis.orders.order_cuts``) against speed.
- ``rms_by_speed``: RMS per speed bin (when the speed is in both runs).

PSDs are Welch averages; their confidence band is the chi-square interval for the equivalent
degrees of freedom of the averaging (Welch 1967: ``nu = 2K / (1 + 2 sum_j (1 - j/K) rho_j)`` with
``rho_j`` the squared correlation of the window with itself shifted by ``j`` segment steps).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError
from judder.measurement.align import Alignment

KMH = 3.6


@dataclass
class Welch:
    f: np.ndarray
    P: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    dof: float
    averages: int
    nperseg: int


def welch_dof(nperseg: int, noverlap: int, n: int, window="hann") -> tuple[float, int]:
    """Equivalent degrees of freedom of a Welch average and its number of segments ``K``."""
    from scipy import signal as sig
    step = nperseg - noverlap
    K = 1 + (n - nperseg) // step
    w = sig.get_window(window, nperseg)
    s = 0.0
    for j in range(1, K):
        if j * step >= nperseg:
            break
        rho = (np.dot(w[:nperseg - j * step], w[j * step:]) / np.dot(w, w)) ** 2
        s += (1 - j / K) * rho
    return 2.0 * K / (1.0 + 2.0 * s), int(K)


def welch(x, fs: float, df: float, confidence: float = 0.95, window="hann") -> Welch:
    """Welch PSD (unit^2/Hz, 50 % overlap) with its chi-square confidence band."""
    from scipy import signal as sig
    from scipy.stats import chi2
    x = np.asarray(x, float)
    nper = int(min(max(round(fs / df), 8), x.size))
    nov = nper // 2
    f, P = sig.welch(x, fs, window=window, nperseg=nper, noverlap=nov, detrend="constant")
    nu, K = welch_dof(nper, nov, x.size, window)
    a = 1.0 - confidence
    return Welch(f, P, nu * P / chi2.ppf(1 - a / 2, nu), nu * P / chi2.ppf(a / 2, nu), nu, K, nper)


def largest_peak(f, P, band) -> float:
    from judder.analysis.signals import peaks
    m = (f >= band[0]) & (f <= band[1])
    if m.sum() < 3:
        return float("nan")
    amp = np.sqrt(P[m])
    tab = peaks(f[m], amp, n=1)
    return float(tab.frequency.iloc[0]) if len(tab) else float(f[m][int(np.argmax(amp))])


def octave_bands(band) -> list[tuple[float, float]]:
    lo, hi = band
    out, a = [], lo
    while a < hi * (1 - 1e-9):
        b = min(2 * a, hi)
        out.append((a, b))
        a = b
    return out


@dataclass
class Aligned:
    t: np.ndarray
    fs: float
    sim: dict[str, np.ndarray]
    meas: dict[str, np.ndarray]
    units: dict[str, str]


def on_sim_grid(sim, meas, alignment: Alignment, names: list[str]) -> Aligned:
    """Both runs' ``names`` on the simulation's samples in the common time span (shift applied)."""
    from judder.analysis.signals import sample_rate
    from judder.measurement.load import resample
    try:
        fs = sample_rate(sim.t, rtol=1e-6)
    except ValueError:
        raise ModelError("the simulated run is not uniformly sampled", field="SIM") from None
    tm = meas.t - alignment.shift                    # measured samples in simulated time
    k0 = max(0, int(np.ceil((tm[0] - sim.t[0]) * fs - 1e-6)))
    k1 = min(sim.t.size - 1, int(np.floor((tm[-1] - sim.t[0]) * fs + 1e-6)))
    if k1 - k0 < 16:
        raise ModelError(f"after the shift of {alignment.shift:.4g} s the runs overlap by less than 16 samples",
                         field="--align")
    t = sim.t[k0:k1 + 1]
    out_s, out_m = {}, {}
    for n in names:
        out_s[n] = np.asarray(sim[n], float)[k0:k1 + 1]
        x = np.asarray(meas[n], float)
        if meas.unit(n) == "rad":
            x = np.unwrap(x)
        out_m[n], _ = resample(tm, x, fs, t)
    return Aligned(t, fs, out_s, out_m, {n: sim.unit(n) for n in names})


def _corr(a, b) -> float:
    m = np.isfinite(a) & np.isfinite(b)
    if m.sum() < 3 or np.std(a[m]) == 0 or np.std(b[m]) == 0:
        return float("nan")
    return float(np.corrcoef(a[m], b[m])[0, 1])


@dataclass
class PairComparison:
    sim: str
    measured: str
    unit: str
    scores: dict
    psd_sim: Welch
    psd_meas: Welch
    coherence: tuple[np.ndarray, np.ndarray]
    cuts: tuple | None = None        # (OrderCuts sim, OrderCuts meas)
    bins: tuple | None = None        # (BinnedRMS sim, BinnedRMS meas)


def compare_pair(a: Aligned, name: str, band, df: float, speed: str | None, wheel_angle: str | None,
                 shift: float, measured: str | None = None) -> PairComparison:
    from scipy import signal as sig

    from judder.analysis.orders import order_cuts
    from judder.analysis.signals import band_rms, rms_in_bins
    xs, xm, fs = a.sim[name], a.meas[name], a.fs
    ps, pm = welch(xs, fs, df), welch(xm, fs, df)
    # band RMS from the PSD (Parseval), not from a band-passed history: a band-pass's start-up
    # transient at the run's ends would make the level hang on the exact first and last sample
    rs, rm = band_rms(ps.f, ps.P, band), band_rms(pm.f, pm.P, band)
    ratio = rm / rs if rs > 0 else float("nan")
    fp_s, fp_m = largest_peak(ps.f, ps.P, band), largest_peak(pm.f, pm.P, band)
    fc, C = sig.coherence(xs, xm, fs, window="hann", nperseg=ps.nperseg, noverlap=ps.nperseg // 2)
    inb = (fc >= band[0]) & (fc <= band[1])
    # weighted by where both runs have power: a plain mean over a band of tonal content would count
    # the empty bins between the tones, whose coherence is that of noise
    w = np.sqrt(ps.P * pm.P) if ps.P.size == C.size else np.ones_like(C)

    def wmean(m):
        return float(np.sum(C[m] * w[m]) / np.sum(w[m])) if m.any() and np.sum(w[m]) > 0 else float("nan")
    cbands = []
    for lo, hi in octave_bands(band):
        m = (fc >= lo) & (fc < hi)
        if m.any():
            cbands.append({"f0": lo, "f1": hi, "coherence": wmean(m)})
    scores = {"measured": measured or name, "unit": a.units[name], "time_shift": shift, "level_ratio": ratio,
              "level_db": float(20 * np.log10(ratio)) if ratio > 0 else float("nan"),
              "rms_sim": rs, "rms_measured": rm,
              "peak_frequency_sim": fp_s, "peak_frequency_measured": fp_m, "peak_frequency_error": fp_m - fp_s,
              "resolution_hz": float(ps.f[1] - ps.f[0]),
              "coherence": wmean(inb), "coherence_bands": cbands}
    cuts = bins = None
    if wheel_angle and wheel_angle in a.sim and name not in (wheel_angle, speed):
        ref_s = a.sim.get(speed) if speed else None
        ref_m = a.meas.get(speed) if speed else None
        try:
            cs = order_cuts(a.t, xs, np.unwrap(a.sim[wheel_angle]), orders=(1, 2), revs=8, weight="hann", ref=ref_s)
            cm = order_cuts(a.t, xm, np.unwrap(a.meas[wheel_angle]), orders=(1, 2), revs=8, weight="hann", ref=ref_m)
        except ValueError:
            cs = cm = None
        if cs is not None:
            xs_ax = cs.ref if cs.ref is not None else cs.t
            xm_ax = cm.ref if cm.ref is not None else cm.t
            occ = {}
            for k, n in enumerate(cs.orders):
                o = np.argsort(xm_ax)
                am = np.interp(xs_ax, xm_ax[o], cm.amplitude[o, k], left=np.nan, right=np.nan)
                occ[f"{n:g}"] = _corr(cs.amplitude[:, k], am)
            scores["order_cut_correlation"] = occ
            cuts = (cs, cm)
    if speed and speed in a.sim and name != speed:
        vs, vm = a.sim[speed] * KMH, a.meas[speed] * KMH
        lo, hi = max(vs.min(), vm.min()), min(vs.max(), vm.max())
        edges = np.arange(np.ceil(lo / 5) * 5, np.floor(hi / 5) * 5 + 1e-9, 5.0)
        if edges.size >= 2:
            bs = rms_in_bins(xs, vs, edges, fs, detrend="constant", band=band)
            bm = rms_in_bins(xm, vm, edges, fs, detrend="constant", band=band)
            scores["rms_by_speed"] = [{"speed_kmh": float(c), "sim": float(s), "measured": float(m)}
                                      for c, s, m in zip(bs.centres, bs.rms, bm.rms, strict=True)]
            bins = (bs, bm)
    return PairComparison(name, measured or name, a.units[name], scores, ps, pm, (fc, C), cuts, bins)


@dataclass
class Comparison:
    alignment: Alignment
    band: tuple[float, float]
    aligned: Aligned
    pairs: list[PairComparison] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"alignment": self.alignment.to_dict(), "band_hz": list(self.band),
                "overlap_s": [float(self.aligned.t[0]), float(self.aligned.t[-1])],
                "channels": {p.sim: p.scores for p in self.pairs}}


def compare(sim, meas, names: list[str], alignment: Alignment, band=None, df: float = 1.0,
            speed: str | None = "body.vel_x", wheel_angle: str | None = "front_left.brake.theta",
            measured_names: dict[str, str] | None = None) -> Comparison:
    """Scores of each channel in ``names`` (judder names in both runs); see the module notes."""
    from judder.model.errors import did_you_mean
    for n in names:
        for res, what in ((sim, "simulated"), (meas, "measured")):
            if n not in res.channels:
                raise ModelError(f"the {what} run has no channel {n!r}" + did_you_mean(n, res.channels), field=n)
        _same_unit(sim.unit(n), meas.unit(n), n)
    speed = speed if speed and speed in sim.channels and speed in meas.channels else None
    wheel_angle = wheel_angle if wheel_angle and wheel_angle in sim.channels and wheel_angle in meas.channels else None
    refs = [r for r in (speed, wheel_angle) if r and r not in names]
    a = on_sim_grid(sim, meas, alignment, list(names) + refs)
    nyq = a.fs / 2
    band = (1.0, 0.4 * a.fs) if band is None else (float(band[0]), float(band[1]))
    if not 0 <= band[0] < band[1] <= nyq:
        raise ModelError(f"band {band[0]:g}-{band[1]:g} Hz is not inside 0-{nyq:g} Hz (increasing)", field="--band")
    if df <= 0 or df * 8 > a.fs or a.t.size < a.fs / df:
        raise ModelError(f"resolution {df:g} Hz needs at least {1 / df:g} s of overlap (there are "
                         f"{a.t[-1] - a.t[0]:.3g} s)", field="--df")
    cmp = Comparison(alignment, band, a)
    for n in names:
        cmp.pairs.append(compare_pair(a, n, band, df, speed, wheel_angle, alignment.shift,
                                      (measured_names or {}).get(n)))
    return cmp


def _same_unit(us: str, um: str, name: str) -> None:
    if us == um:
        return
    from judder.measurement.load import si_conversion
    try:
        a, b = si_conversion(us), si_conversion(um)
    except ModelError:
        a = b = None
    if a is None or a[2] != b[2] or abs(a[0] - b[0]) > 1e-12 * abs(a[0]) or a[1] != b[1]:
        raise ModelError(f"simulated unit {us!r} and measured unit {um!r} differ (give the measured unit in the "
                         "channel map)", field=name)
