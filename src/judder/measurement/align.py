"""Lining a measured run up with a simulated one: the time shift between them.

Convention: ``measured(t) = simulated(t - shift)``; a measured run whose clock started 0.5 s before
the simulated event has ``shift = +0.5 s``. Three ways to find it:

- ``by_trigger``: the first crossing of a threshold in a measured channel (linear interpolation
  between the two samples around it), against the same crossing in a simulated channel or the
  simulation's start.
- ``by_speed`` (coast-down and braking runs): the shift that minimises the mean square difference of
  the two speed traces over their overlap. A first guess inverts the simulated speed (monotonic in a
  braking run) at each measured speed; a bounded scalar minimisation then refines it below a sample.
  Time does not matter here, speed does: a run that starts 5 km/h faster is shifted by the time the
  car takes to lose those 5 km/h. The reported ``speed_offset`` is the measured minus the simulated
  speed at their first common instant before the shift.
- ``by_xcorr``: the peak of the cross-correlation of one channel (mean removed, optionally
  band-passed), refined by a parabola through the three samples around it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError

METHODS = ("speed", "trigger", "xcorr", "none")


@dataclass
class Alignment:
    method: str
    shift: float                 # s: measured(t) = simulated(t - shift)
    channel: str | None = None
    details: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"method": self.method, "shift_s": self.shift, "channel": self.channel, **self.details}


def _need(res, name: str, what: str) -> np.ndarray:
    if name not in res.channels:
        from judder.model.errors import did_you_mean
        raise ModelError(f"the {what} run has no channel {name!r}" + did_you_mean(name, res.channels),
                         field=name)
    return np.asarray(res[name], float)


def crossing(t, x, threshold: float, edge: str = "rising") -> float:
    """Time of the first crossing of ``threshold`` (interpolated between samples)."""
    s = np.sign(np.asarray(x, float) - threshold)
    idx = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0) if edge == "rising" else (s[:-1] > 0) & (s[1:] <= 0))
    if idx.size == 0:
        raise ValueError(f"no {edge} crossing of {threshold:g}")
    i = int(idx[0])
    x0, x1 = x[i] - threshold, x[i + 1] - threshold
    return float(t[i] + (t[i + 1] - t[i]) * (-x0 / (x1 - x0) if x1 != x0 else 0.0))


def by_trigger(sim, meas, channel: str, threshold: float, edge: str = "rising",
               sim_channel: str | None = None) -> Alignment:
    xm = _need(meas, channel, "measured")
    try:
        tm = crossing(meas.t, xm, threshold, edge)
        ts = crossing(sim.t, _need(sim, sim_channel, "simulated"), threshold, edge) if sim_channel else float(sim.t[0])
    except ValueError as exc:
        raise ModelError(f"{exc} in the trigger channel", field="align.trigger") from None
    return Alignment("trigger", tm - ts, channel, {"threshold": threshold, "edge": edge, "measured_event_s": tm,
                                                   "simulated_event_s": ts})


def _speed_cost(ts, vs, tm, vm, s: float) -> float:
    t = tm - s
    m = (t >= ts[0]) & (t <= ts[-1])
    if m.sum() < 10:
        return np.inf
    return float(np.mean((vm[m] - np.interp(t[m], ts, vs)) ** 2))


def by_speed(sim, meas, speed: str = "body.vel_x", max_shift: float | None = None) -> Alignment:
    from scipy.optimize import minimize_scalar
    vs, vm = _need(sim, speed, "simulated"), _need(meas, speed, "measured")
    ts, tm = sim.t, meas.t
    dt = float(np.median(np.diff(ts)))
    dv = np.diff(vs)
    if np.all(dv <= 0) or np.all(dv >= 0):           # monotonic: invert v(t) at each measured speed
        order = np.argsort(vs)
        inside = (vm >= vs.min()) & (vm <= vs.max())
        if inside.sum() < 10:
            raise ModelError("the measured speed never reaches the simulated speed range", field=speed)
        guess = float(np.median(tm[inside] - np.interp(vm[inside], vs[order], ts[order])))
    else:                                            # otherwise a search on the sample grid
        span = max_shift if max_shift is not None else (tm[-1] - tm[0]) + (ts[-1] - ts[0])
        cands = np.arange(-span, span + dt, dt) + (tm[0] - ts[0])
        guess = float(cands[int(np.argmin([_speed_cost(ts, vs, tm, vm, s) for s in cands]))])
    lo, hi = guess - 5 * dt, guess + 5 * dt
    r = minimize_scalar(lambda s: _speed_cost(ts, vs, tm, vm, s), bounds=(lo, hi), method="bounded",
                        options={"xatol": 1e-3 * dt})
    shift = float(r.x)
    if max_shift is not None and abs(shift) > max_shift:
        raise ModelError(f"the speed traces match at a shift of {shift:.4g} s, beyond max_shift {max_shift:g} s",
                         field="align.max_shift")
    t0 = max(ts[0], tm[0])
    offset = float(np.interp(t0, tm, vm) - np.interp(t0, ts, vs))
    return Alignment("speed", shift, speed, {"speed_offset_m_s": offset, "rms_speed_error_m_s": float(np.sqrt(r.fun))})


def _on_phase_grid(res, name: str, fs: float, t_ref: float):
    """A channel resampled to rate ``fs`` on a grid in phase with ``t_ref + k / fs``."""
    from judder.measurement.load import resample
    t = res.t
    k0 = int(np.ceil((t[0] - t_ref) * fs - 1e-9))
    k1 = int(np.floor((t[-1] - t_ref) * fs + 1e-9))
    grid = t_ref + np.arange(k0, k1 + 1) / fs
    x, _ = resample(t, np.asarray(res[name], float), fs, grid)
    return grid, x


def by_xcorr(sim, meas, channel: str, sim_channel: str | None = None, max_shift: float | None = None,
             band: tuple[float, float] | None = None) -> Alignment:
    from scipy import signal as sig

    from judder.analysis.signals import bandpass, sample_rate
    _need(meas, channel, "measured")
    xs = _need(sim, sim_channel or channel, "simulated")
    fs = sample_rate(sim.t, rtol=1e-6)
    tm, xm = _on_phase_grid(meas, channel, fs, float(sim.t[0]))
    xs, xm = xs - xs.mean(), xm - xm.mean()
    if band is not None:
        xs, xm = bandpass(xs, fs, band), bandpass(xm, fs, band)
    c = sig.correlate(xm, xs, mode="full", method="fft")
    lags = sig.correlation_lags(xm.size, xs.size, mode="full") + int(round((tm[0] - sim.t[0]) * fs))
    if max_shift is not None:
        keep = np.abs(lags / fs) <= max_shift
        c, lags = c[keep], lags[keep]
    k = int(np.argmax(c))
    frac = 0.0
    if 0 < k < c.size - 1:
        y0, y1, y2 = c[k - 1], c[k], c[k + 1]
        den = y0 - 2 * y1 + y2
        frac = 0.5 * (y0 - y2) / den if den != 0 else 0.0
    norm = float(np.sqrt(np.sum(xs ** 2) * np.sum(xm ** 2))) or 1.0
    return Alignment("xcorr", float((lags[k] + frac) / fs), channel, {"correlation": float(c[k] / norm)})


def align(sim, meas, method: str = "none", *, speed: str = "body.vel_x", channel: str | None = None,
          trigger=None, max_shift: float | None = None, band=None) -> Alignment:
    """The alignment by ``method`` (``METHODS``); ``trigger`` is a channel_map.Trigger."""
    if method == "none":
        return Alignment("none", 0.0)
    if method == "speed":
        return by_speed(sim, meas, speed, max_shift)
    if method == "trigger":
        if trigger is None:
            raise ModelError("trigger alignment needs align.trigger (channel, threshold) in the map", field="align")
        return by_trigger(sim, meas, trigger.channel, trigger.threshold, trigger.edge, trigger.sim_channel)
    if method == "xcorr":
        if channel is None:
            raise ModelError("xcorr alignment needs a channel (align.channel in the map)", field="align.channel")
        return by_xcorr(sim, meas, channel, max_shift=max_shift, band=band)
    raise ModelError(f"unknown alignment {method!r}; one of {', '.join(METHODS)}", field="--align")
