"""``judder demo``: the main job: the judder braking maneuver (180 to 70 km/h at 0.2 g, order-1 BTV
on the front discs in antiphase) on the shipped default car, with its report: the Result (Parquet),
``summary.json`` (RMS and peak frequencies per sensor, static loads, main modes, wall time, real-time
factor), PNG figures (time histories, spectra, waterfall with order lines, order cuts) and
``report.html``.
"""

from __future__ import annotations

import time
from pathlib import Path

NOTE = ("The default car is a model built for this project from public geometry ranges, not the car of "
        "paper J: compare patterns (where spectra concentrate, how RMS changes with design), not absolute levels. "
        "See docs/validation.md.")


def run_demo(out: str | Path = "demo-output", progress: bool | None = None, maneuver=None) -> dict:
    """The judder braking maneuver on the default car with its report (see module docstring)."""
    from judder.analysis.linear import modes
    from judder.maneuvers import judder_report
    from judder.maneuvers.judder_braking import JudderBraking, run
    from judder.solve.linearize import linearize
    from judder.solve.statics import equilibrium
    from judder.vehicle.car import CORNERS, _outputs, compile_car, tyre_load

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    wall0 = time.perf_counter()
    m = maneuver or JudderBraking()
    res, cm = run(maneuver=m, progress=progress)
    # the standing car: static loads and main modes
    car = compile_car()
    st = equilibrium(car)
    loads = {c: tyre_load(_outputs(car, st.y)[f"{c}.tyre"]) for c in CORNERS}
    md = modes(linearize(car, st.y, inputs=[], outputs=[]), f_max=60.0, f_min=0.05)
    extra = {"static_loads": loads,
             "modes": [{"frequency_hz": x.frequency_hz, "damping_ratio": x.damping_ratio, "mode": x.label,
                        "share": x.share} for x in md],
             "maneuver": res.metadata.get("maneuver")}
    extra["pathway"] = _pathway(res, out)
    params = {k: v for k, v in car.model.parameters.items()}
    summary = judder_report.write(res, out, extra=extra, parameters=params, note=NOTE)
    summary["wall_time_total_s"] = time.perf_counter() - wall0
    summary["output"] = str(out)
    return summary


def _pathway(res, out: Path) -> dict:
    """Transfer paths of the front brakes' torque variation to the steering wheel, about the run's
    state at the speed where the steering wheel's order-1 response is largest (paper J's pathway)."""
    import numpy as np

    from judder.analysis.paths import paths_figure
    from judder.maneuvers import judder_report
    from judder.maneuvers.btv_paths import btv_paths
    ps = judder_report.PathSensors()
    target = judder_report.analyse(res, ps)["sensors"].get(ps.target, {})
    speed = float(np.clip(target.get("order1_max", {}).get("speed_kmh", 100.0), 75.0, 175.0))
    pa, info = btv_paths(speed, ps.sensors[ps.target])
    fig = paths_figure(pa, out / "pathway.png")
    ko = int(np.argmin(np.abs(pa.frequency_hz - info["wheel_order1_hz"])))
    return {"speed_kmh": info["speed_kmh"], "order1_hz": float(pa.frequency_hz[ko]), "closure": pa.closure,
            "unit": f"{pa.output_unit}/{pa.input_unit}", "total_at_order1": float(abs(pa.total[ko])),
            "paths": [{"path": p, "at order 1": float(abs(pa.contributions[p][ko])), "RMS over 2-50 Hz": v}
                      for p, v in pa.ranking()], "figure": str(fig)}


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
        sw = s["analysis"]["sensors"].get("steering wheel rim (12 o'clock), tangential", {})
        emit(s, as_json, f"demo written to {s['output']}/ (report.html, summary.json, result.parquet); "
                         f"steering-wheel RMS {sw.get('rms', float('nan')):.3f} m/s^2; "
                         f"real-time factor {s['simulation']['real_time_factor']:.1f}")
