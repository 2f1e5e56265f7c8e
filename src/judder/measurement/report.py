"""The comparison report: a folder with ``report.html`` (self-contained), ``scores.json`` and PNG
figures per channel (time histories, PSD with confidence bands, coherence, order cuts, RMS by speed).

Everything is drawn into a temporary folder next to the target and moved in file by file
(``os.replace``), so a failure half-way leaves the target as it was.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from pathlib import Path

from judder.measurement.compare import KMH, Comparison, PairComparison


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")


def _fig_pair(p: PairComparison, cmp: Comparison, out: Path) -> dict[str, Path]:
    from judder.report.figures import new_figure, save_figure
    a, s = cmp.aligned, _slug(p.sim)
    figs = {}
    fig = new_figure((8.0, 3.2))
    ax = fig.add_subplot()
    ax.plot(a.t, a.meas[p.sim], lw=0.6, label=f"measured ({p.measured})", color="C1")
    ax.plot(a.t, a.sim[p.sim], lw=0.6, label="simulated", color="C0")
    ax.set_xlabel("simulated time [s]")
    ax.set_ylabel(f"{p.sim} [{p.unit}]" if p.unit else p.sim, fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    figs["time"] = save_figure(fig, out / f"{s}_time.png")

    fig = new_figure()
    ax, ac = fig.subplots(2, 1, sharex=True, height_ratios=(3, 1))
    for w, lab, col in ((p.psd_sim, "simulated", "C0"), (p.psd_meas, "measured", "C1")):
        m = w.f > 0
        ax.fill_between(w.f[m], w.lo[m], w.hi[m], color=col, alpha=0.2, lw=0)
        ax.plot(w.f[m], w.P[m], color=col, lw=0.9, label=f"{lab} ({w.averages} averages, {w.dof:.0f} dof)")
    ax.set_yscale("log")
    ax.set_xlim(0, min(cmp.band[1] * 1.25, a.fs / 2))
    for f0 in cmp.band:
        ax.axvline(f0, color="0.5", lw=0.6, ls=":")
    ax.set_ylabel(f"PSD [{p.unit}^2/Hz]" if p.unit else "PSD")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, title="95 % confidence bands", title_fontsize=8)
    fc, C = p.coherence
    ac.plot(fc, C, lw=0.8, color="k")
    ac.set_ylim(0, 1.02)
    ac.set_ylabel("coherence")
    ac.set_xlabel("frequency [Hz]")
    ac.grid(True, alpha=0.3)
    figs["psd"] = save_figure(fig, out / f"{s}_psd.png")

    if p.cuts is not None:
        cs, cm = p.cuts
        fig = new_figure((8.0, 3.6))
        ax = fig.add_subplot()
        xs = cs.ref * KMH if cs.ref is not None else cs.t
        xm = cm.ref * KMH if cm.ref is not None else cm.t
        for k, n in enumerate(cs.orders):
            ax.plot(xs, cs.amplitude[:, k], color=f"C{k}", lw=1, label=f"order {n:g} simulated")
            ax.plot(xm, cm.amplitude[:, k], color=f"C{k}", lw=1, ls="--", label=f"order {n:g} measured")
        ax.set_xlabel("vehicle speed [km/h]" if cs.ref is not None else "time [s]")
        ax.set_ylabel(f"amplitude [{p.unit} peak]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        figs["orders"] = save_figure(fig, out / f"{s}_orders.png")
    if p.bins is not None:
        bs, bm = p.bins
        fig = new_figure((8.0, 3.2))
        ax = fig.add_subplot()
        ax.plot(bs.centres, bs.rms, "o-", label="simulated")
        ax.plot(bm.centres, bm.rms, "s--", label="measured")
        ax.set_xlabel("vehicle speed [km/h]")
        ax.set_ylabel(f"RMS in band [{p.unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        figs["speed_bins"] = save_figure(fig, out / f"{s}_rms_by_speed.png")
    return figs


_CAPTIONS = {"time": "time histories (measured shifted onto simulated time)",
             "psd": "Welch PSD with chi-square 95 % confidence bands; below: coherence",
             "orders": "order cuts against vehicle speed", "speed_bins": "RMS in the band per 5 km/h speed bin"}


def write_report(cmp: Comparison, out: str | Path, summary: dict, note: str | None = None) -> Path:
    """``out``/report.html, scores.json and the figures; returns the report's path."""
    from judder.io import write_text
    from judder.report.html import figure, table
    from judder.report.html import write_report as html_report
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        rows, sections = [], []
        for p in cmp.pairs:
            sc = p.scores
            occ = sc.get("order_cut_correlation", {})
            rows.append({"channel": p.sim, "measured": p.measured, "level ratio": sc["level_ratio"],
                         "level [dB]": sc["level_db"], "peak sim [Hz]": sc["peak_frequency_sim"],
                         "peak error [Hz]": sc["peak_frequency_error"], "coherence": sc["coherence"],
                         "order 1 cut r": occ.get("1", float("nan"))})
        al = cmp.alignment.to_dict()
        head = table(rows) + table([{"quantity": k, "value": v if not isinstance(v, float) else float(v)}
                                    for k, v in al.items()] +
                                   [{"quantity": "band [Hz]", "value": f"{cmp.band[0]:g}-{cmp.band[1]:g}"},
                                    {"quantity": "common span (simulated time) [s]",
                                     "value": f"{cmp.aligned.t[0]:.4g}-{cmp.aligned.t[-1]:.4g}"}])
        sections.append(("Scores and alignment", head))
        for p in cmp.pairs:
            figs = _fig_pair(p, cmp, tmp)
            sections.append((p.sim, "".join(figure(f, f"{p.sim}: {_CAPTIONS[k]}") for k, f in figs.items())))
        prov = summary.get("provenance") or {}
        sections.append(("Provenance", "<pre>" + _esc(json.dumps(prov, indent=1, default=float)) + "</pre>"))
        write_text(tmp / "scores.json", json.dumps(summary, indent=2, default=float))
        html_report(tmp / "report.html", "judder: measured against simulated", sections, note=note)
        for f in sorted(tmp.iterdir()):        # the figures first, report.html last
            if f.name != "report.html":
                os.replace(f, out / f.name)
        os.replace(tmp / "report.html", out / "report.html")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out / "report.html"


def _esc(s: str) -> str:
    import html
    return html.escape(s)


def summary_of(cmp: Comparison, sim_path, meas_path, meas) -> dict:
    d = cmp.to_dict()
    prov = dict(meas.metadata.get("measurement") or {})
    return {"simulation": str(sim_path), "measurement": str(meas_path),
            "synthetic": bool(prov.get("synthetic")), **d, "provenance": prov}
