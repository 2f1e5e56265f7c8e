"""``judder demo``: the most complete job the project does so far, end to end, with its report.

Until the full vehicle and the judder braking maneuver exist (issue 6), the demo runs the shipped
quarter-car example: static equilibrium, eigenmodes, the frequency response from road height to
body and wheel acceleration, and a time simulation over a 10 mm road step; it writes the Result
(Parquet), ``summary.json``, PNG figures and ``report.html``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from judder.io import write_text

NOTE = ("Reduced demo: the full-vehicle judder braking maneuver is not built yet; this runs the shipped "
        "quarter-car example through statics, modes, frequency response and a road-step simulation.")


def run_demo(out: str | Path = "demo-output", progress: bool | None = None) -> dict:
    from judder.analysis.linear import frf, modes
    from judder.analysis.signals import peaks_of, rms_of
    from judder.mbs.compile import compile_model
    from judder.model.examples import example_path
    from judder.model.load import load_model
    from judder.report import figures
    from judder.report.html import figure, table, write_report
    from judder.solve.linearize import linearize
    from judder.solve.simulate import simulate
    from judder.solve.statics import equilibrium

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    path = example_path("quarter_car")
    cm = compile_model(load_model(path), file=str(path))
    st = equilibrium(cm)
    lin = linearize(cm, st.y, inputs=["road"], outputs=["body_acc.acc_z", "wheel_acc.acc_z"])
    md = modes(lin, f_max=100.0)
    f = np.linspace(0.3, 30.0, 500)
    H = frf(lin, f)
    res = simulate(cm, t_end=3.0, y0=st.y, progress=progress)
    res.save(out / "result.parquet")
    figs = {
        "time": figures.time_histories(res, ["body_acc.acc_z", "wheel_acc.acc_z", "body_acc.pos_z"],
                                       out / "time_histories.png", title="10 mm road step"),
        "frf": figures.bode(f, H[:, :, 0], out / "frf_road.png", labels=lin.output_names, unit="(m/s^2)/m",
                            title="road height to acceleration"),
    }
    spec = {}
    from judder.analysis.signals import amplitude_spectrum_of
    for ch in ("body_acc.acc_z", "wheel_acc.acc_z"):
        spec[ch] = amplitude_spectrum_of(res, ch)
    figs["spectra"] = figures.spectra({k: (v[0], v[1]) if isinstance(v, tuple) else (v.f, v.a)
                                       for k, v in spec.items()}, out / "spectra.png", ylabel="amplitude [m/s^2]")
    wall = time.perf_counter() - wall0
    summary = {
        "model": cm.model.name, "note": NOTE,
        "statics": {"residual_force_N": st.residual_force,
                    "body_sag_mm": float((st.y[2] - cm.y0[2]) * 1e3)},
        "modes": [{"frequency_hz": m.frequency_hz, "damping_ratio": m.damping_ratio, "mode": m.label} for m in md],
        "frf_peaks": {n: {"peak_hz": float(f[np.argmax(np.abs(H[:, k, 0]))]),
                          "peak": float(np.abs(H[:, k, 0]).max())} for k, n in enumerate(lin.output_names)},
        "rms": {ch: rms_of(res, ch, detrend="constant") for ch in ("body_acc.acc_z", "wheel_acc.acc_z")},
        "peaks": {ch: _peak_list(peaks_of(res, ch, n=3)) for ch in ("body_acc.acc_z", "wheel_acc.acc_z")},
        "simulation": {"t_end": float(res.t[-1]), "wall_time_s": res.metadata["wall_time_s"],
                       "real_time_factor": res.metadata["real_time_factor"], "stats": res.metadata["stats"]},
        "wall_time_total_s": wall,
    }
    write_text(out / "summary.json", json.dumps(summary, indent=2, default=float))
    sections = [
        ("Summary", table([{"quantity": "body sag at equilibrium [mm]", "value": summary["statics"]["body_sag_mm"]},
                           {"quantity": "real-time factor", "value": summary["simulation"]["real_time_factor"]},
                           {"quantity": "RMS body acceleration [m/s^2]", "value": summary["rms"]["body_acc.acc_z"]},
                           {"quantity": "RMS wheel acceleration [m/s^2]",
                            "value": summary["rms"]["wheel_acc.acc_z"]}])),
        ("Modes", table(summary["modes"])),
        ("Frequency response", figure(figs["frf"], "Road height to body and wheel vertical acceleration")),
        ("Time histories", figure(figs["time"], "Response to a 10 mm road step at t = 0.5 s")),
        ("Spectra", figure(figs["spectra"], "Amplitude spectra of the accelerations")),
        ("Model parameters", table([{"parameter": k, "value": v} for k, v in cm.model.parameters.items()])),
    ]
    write_report(out / "report.html", "judder demo: quarter car", sections, note=NOTE)
    summary["output"] = str(out)
    return summary


def _peak_list(p):
    try:
        return [{"frequency_hz": float(r["frequency"]), "amplitude": float(r["amplitude"])} for r in p]
    except Exception:
        return p if isinstance(p, (list, dict)) else str(p)


def register(app) -> None:
    import typer

    from judder.cli import emit

    @app.command("demo")
    def demo_cmd(out: Path = typer.Option(Path("demo-output"), "--out", "-o", help="Output folder."),
                 as_json: bool = typer.Option(False, "--json")):
        """Run the demo job and write its Result, summary.json, figures and report.html."""
        s = run_demo(out)
        emit(s, as_json, f"demo written to {s['output']}/ (report.html, summary.json, result.parquet); "
                         f"real-time factor {s['simulation']['real_time_factor']:.0f}")
