"""Figures of simulation results for the HTML report (matplotlib Agg, no pyplot global state).

Every function draws one figure, writes it atomically (``judder.io.atomic_write``: a reader, e.g.
the report server, never sees half a PNG) and returns the path written. The format follows the
suffix (png, svg, pdf). Default size 8 x 4.5 in at 110 dpi: 880 px wide, fits a report column.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from judder.io import atomic_write

SIZE = (8.0, 4.5)
DPI = 110

__all__ = ["new_figure", "save_figure", "time_histories", "spectra", "waterfall", "order_cuts", "bode"]


def new_figure(size: tuple[float, float] = SIZE, dpi: int = DPI) -> Figure:
    fig = Figure(figsize=size, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)  # attach a canvas: Figure.savefig needs one, and pyplot is not involved
    return fig


def save_figure(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    with atomic_write(path) as tmp:
        fig.savefig(tmp, format=fmt)
    return path


def _label(name: str, unit: str | None) -> str:
    return f"{name} [{unit}]" if unit else name


def time_histories(res, names: Sequence[str], path, t_range: tuple[float, float] | None = None,
                   title: str | None = None, size: tuple[float, float] | None = None) -> Path:
    """One panel per channel of a Result, shared time axis, units in the labels."""
    names = list(names)
    if not names:
        raise ValueError("no channels to plot")
    fig = new_figure(size or (SIZE[0], max(2.0, 1.6 * len(names) + 0.8)))
    axs = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    t = res.t
    m = np.ones(t.shape, bool) if t_range is None else (t >= t_range[0]) & (t <= t_range[1])
    for ax, n in zip(axs, names, strict=True):
        ax.plot(t[m], res[n][m], lw=0.7)
        ax.set_ylabel(_label(n, res.unit(n)), fontsize=8)
        ax.grid(True, alpha=0.3)
    axs[-1].set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    return save_figure(fig, path)


def spectra(curves: Mapping[str, tuple[np.ndarray, np.ndarray]], path, ylabel: str = "amplitude",
            logy: bool = True, logx: bool = False, xlim: tuple[float, float] | None = None,
            peaks: Mapping[str, Iterable[float]] | None = None, title: str | None = None) -> Path:
    """Overlay of spectra ``{label: (f, y)}``; ``peaks`` = {label: frequencies} marks peaks."""
    fig = new_figure()
    ax = fig.add_subplot()
    for lab, (f, y) in curves.items():
        f, y = np.asarray(f), np.asarray(y)
        if logy:
            y = np.where(y > 0, y, np.nan)  # log axes cannot show zeros
        line, = ax.plot(f, y, lw=0.9, label=lab)
        for fp in (peaks or {}).get(lab, ()):
            ax.plot([fp], [np.interp(fp, f, np.nan_to_num(y))], "v", color=line.get_color(), ms=5)
    if logy:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    if xlim:
        ax.set_xlim(*xlim)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    if len(curves) > 1:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def waterfall(wf, path, orders: Sequence[float] = (1, 2), y: str = "ref", ylabel: str | None = None,
              fmax: float | None = None, db: bool = True, unit: str = "", title: str | None = None) -> Path:
    """Campbell map of a :class:`judder.analysis.orders.Waterfall`: frequency on x, ``y="ref"``
    (e.g. vehicle speed), ``"omega"`` or ``"t"`` on y, colour = amplitude (dB re 1 unit if ``db``);
    dashed order lines ``f = n omega / 2 pi`` when the shaft speed is known."""
    yv = {"ref": wf.ref, "omega": wf.omega, "t": wf.t}[y]
    if yv is None:
        raise ValueError(f"waterfall has no {y!r} axis")
    fig = new_figure()
    ax = fig.add_subplot()
    a = wf.amp
    z = 20 * np.log10(np.maximum(a, np.max(a) * 1e-6 if np.max(a) > 0 else 1e-30)) if db else a
    if db and wf.scaling == "psd":
        z = z / 2  # power quantity: 10 log10
    order = np.argsort(yv)  # a run-down has decreasing speed; pcolormesh wants monotonic rows
    pm = ax.pcolormesh(wf.f, yv[order], z[order], shading="nearest", cmap="viridis")
    what = "dB" if db else (unit or "amplitude")
    fig.colorbar(pm, ax=ax, label=f"{what}" + (f" re 1 {unit}" if db and unit else ""))
    if wf.omega is not None:
        for n in orders:
            fl = wf.order_line(n)
            ax.plot(fl[order], yv[order], "w--", lw=1)
            k = int(np.argmax(yv[order]))
            ax.annotate(f"{n:g}", (fl[order][k], yv[order][k]), color="w", fontsize=8,
                        xytext=(2, -10), textcoords="offset points")
    ax.set_xlim(wf.f[0], fmax if fmax is not None else wf.f[-1])
    ax.set_ylim(yv.min(), yv.max())
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel or {"ref": "speed", "omega": "shaft speed [rad/s]", "t": "time [s]"}[y])
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def order_cuts(cuts, path, x: str = "ref", xlabel: str | None = None, unit: str = "",
               logy: bool = False, title: str | None = None) -> Path:
    """Amplitude of each fitted order vs ``x`` (``"ref"``, ``"omega"`` or ``"t"``) from
    :class:`judder.analysis.orders.OrderCuts` or ``OrderSpectrum`` (all orders would be too many:
    an OrderSpectrum is cut at orders 1 and 2)."""
    xv = {"ref": cuts.ref, "omega": cuts.omega, "t": cuts.t}[x]
    if xv is None:
        raise ValueError(f"order cuts have no {x!r} axis")
    fig = new_figure()
    ax = fig.add_subplot()
    if hasattr(cuts, "amplitude"):
        series = [(n, cuts.amplitude[:, k]) for k, n in enumerate(cuts.orders)]
    else:
        series = [(n, cuts.amp[:, int(np.argmin(np.abs(cuts.orders - n)))]) for n in (1, 2)]
    for n, a in series:
        ax.plot(xv, a, lw=1, label=f"order {n:g}")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel or {"ref": "speed", "omega": "shaft speed [rad/s]", "t": "time [s]"}[x])
    ax.set_ylabel(f"amplitude [{unit} peak]" if unit else "amplitude (peak)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return save_figure(fig, path)


def bode(f, H, path, labels: Sequence[str] | None = None, unit: str = "", db: bool = False,
         unwrap: bool = True, logx: bool = True, title: str | None = None) -> Path:
    """Magnitude (log, or dB) and phase (deg) of complex FRFs ``H`` vs frequency ``f`` in Hz;
    ``H`` of shape (nf,) or (nf, k) for k curves."""
    f = np.asarray(f, dtype=float)
    H = np.asarray(H, dtype=complex)
    if H.ndim == 1:
        H = H[:, None]
    if H.shape[0] != f.size:
        raise ValueError("H must have one row per frequency")
    fig = new_figure((SIZE[0], 5.5))
    am, ap = fig.subplots(2, 1, sharex=True, height_ratios=(3, 2))
    for k in range(H.shape[1]):
        lab = labels[k] if labels else None
        mag = np.abs(H[:, k])
        if db:
            am.plot(f, 20 * np.log10(np.maximum(mag, 1e-300)), lw=1, label=lab)
        else:
            am.plot(f, np.where(mag > 0, mag, np.nan), lw=1, label=lab)
        ph = np.angle(H[:, k])
        ap.plot(f, np.degrees(np.unwrap(ph) if unwrap else ph), lw=1)
    if not db:
        am.set_yscale("log")
    if logx:
        am.set_xscale("log")
    am.set_ylabel("|H| [dB]" if db else (f"|H| [{unit}]" if unit else "|H|"))
    ap.set_ylabel("phase [deg]")
    ap.set_xlabel("frequency [Hz]")
    for ax in (am, ap):
        ax.grid(True, which="both", alpha=0.3)
    if labels:
        am.legend(fontsize=8)
    if title:
        am.set_title(title)
    return save_figure(fig, path)
