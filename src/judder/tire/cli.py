"""``judder tire ...``: the tyre test rigs from the command line (``.tir`` Magic Formula files and
``type: brush_ring`` YAML files, told apart by the suffix), and ``judder tire fit``."""

from __future__ import annotations

import math
from pathlib import Path

import typer

tire_app = typer.Typer(no_args_is_help=True,
                       help="Tyres (.tir Magic Formula, .yaml brush-ring): curves, single points, fitting.")


@tire_app.command("curves")
def curves_cmd(file: Path = typer.Argument(..., help=".tir property file or brush-ring .yaml"),
               out: Path = typer.Option(Path("."), "--out", help="directory for the PNG plots"),
               as_json: bool = typer.Option(False, "--json", help="machine-readable output")) -> None:
    """Fx(kappa), Fy(alpha), Mz(alpha), combined Fx-Fy at several loads and cambers (PNGs)."""
    from judder.console import emit
    from judder.tire.brush_file import is_brush_file
    if is_brush_file(file):
        from judder.tire.brush_rig import brush_curves as tire_curves
    else:
        from judder.tire.rig import tire_curves
    s = tire_curves(file, out_dir=out)
    lines = [f"{s['version']} {file} (Fz0 {s['fnomin']:.0f} N, R0 {s['r0']:.4f} m, vx {s['vx']:.1f} m/s)"]
    for r in s["per_load"]:
        lines.append(f"  Fz {r['fz']:8.0f} N: Fx peak {r['fx_peak']:8.0f} N"
                     f" at kappa {r['kappa_at_fx_peak']:+.3f}, |Fy| peak {r['fy_peak']:8.0f} N"
                     f" at alpha {math.degrees(r['alpha_at_fy_peak']):+.1f} deg"
                     f", Kxk {r['Kxk']:.4g} N, Kya {r['Kya']:.4g} N/rad")
    lines += [f"  wrote {p}" for p in s["plots"]]
    emit(s, as_json, "\n".join(lines))


@tire_app.command("eval")
def eval_cmd(file: Path = typer.Argument(..., help=".tir property file or brush-ring .yaml"),
             fz: float = typer.Option(..., "--fz", help="vertical load [N]"),
             kappa: float = typer.Option(0.0, "--kappa", help="longitudinal slip [-]"),
             alpha: float = typer.Option(0.0, "--alpha", help="slip angle [rad]"),
             gamma: float = typer.Option(0.0, "--gamma", help="inclination angle [rad]"),
             vx: float = typer.Option(None, "--vx", help="forward speed [m/s] (default LONGVL)"),
             pressure: float = typer.Option(0.0, "--pressure",
                                            help="inflation pressure [Pa] (default INFLPRES; .tir only)"),
             profile: Path = typer.Option(None, "--profile",
                                          help="brush-ring only: PNG of the elements along the patch"),
             as_json: bool = typer.Option(False, "--json", help="machine-readable output")) -> None:
    """Forces, moments and radii at one steady-state operating point (SI, ISO W axes)."""
    from judder.console import emit
    from judder.errors import ModelError
    from judder.tire.brush_file import is_brush_file
    keys = ("Fx", "Fy", "Fz", "Mx", "My", "Mz", "Re", "loaded_radius")
    units = ("N", "N", "N", "N m", "N m", "N m", "m", "m")
    if is_brush_file(file):
        from judder.tire.brush_rig import brush_eval
        if pressure != 0.0:
            raise ModelError("a brush-ring file has no inflation-pressure law", field="--pressure")
        r = brush_eval(file, fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, vx=vx, profile_png=profile)
        keys += ("half_length", "half_width", "adhesion", "deflection", "non_unique")
        units += ("m", "m", "", "m", "element steps")
        text = "\n".join(f"{k:>13} = {r[k]: .6g} {u}" for k, u in zip(keys, units, strict=True))
        text += f"\n  wrote {r['profile']}" if "profile" in r else ""
        emit({k: r[k] for k in keys} | {"inputs": r["inputs"]} | ({"profile": r["profile"]} if "profile" in r
                                                                  else {}), as_json, text)
        return
    if profile is not None:
        raise ModelError("--profile is for brush-ring files (a .tir Magic Formula has no elements)",
                         field="--profile")
    from judder.tire.rig import tire_eval
    r = tire_eval(file, fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, vx=vx, pressure=pressure)
    text = "\n".join(f"{k:>13} = {r[k]: .6g} {u}" for k, u in zip(keys, units, strict=True))
    emit({k: r[k] for k in keys} | {"inputs": r["inputs"]}, as_json, text)


@tire_app.command("rig")
def rig_cmd(file: Path = typer.Argument(..., help=".tir property file or brush-ring .yaml"),
            test: str = typer.Option("slip-step", "--test", help="slip-step, vertical-sine or cleat"),
            speed: float = typer.Option(20.0, "--speed", help="belt speed [m/s]"),
            fz: float = typer.Option(4000.0, "--fz", help="vertical load [N]"),
            alpha: float = typer.Option(1.0, "--alpha-deg", help="slip-step: slip angle [deg]"),
            amplitude: float = typer.Option(0.002, "--amplitude", help="vertical-sine: hub amplitude [m]"),
            frequency: float = typer.Option(10.0, "--frequency", help="vertical-sine: frequency [Hz]"),
            height: float = typer.Option(0.01, "--height", help="cleat: height [m]"),
            length: float = typer.Option(0.02, "--length", help="cleat: length at mid height [m]"),
            flank: float = typer.Option(0.1, "--flank", help="cleat: each edge's ramp [m], the single "
                                        "contact point's stand-in for envelopment (about the contact length)"),
            ring: bool = typer.Option(False, "--ring", help="a rigid-ring tyre (belt body on the sidewall, "
                                      "the file's BELT_*, FREQ_*, DAMP_* or brush-ring ring block)"),
            profile: Path = typer.Option(None, "--profile", help="brush-ring files: a PNG of the tread "
                                         "elements along the patch at the end of the run"),
            as_json: bool = typer.Option(False, "--json", help="machine-readable output")) -> None:
    """Dynamic rig: the tyre element on a flat track (multibody simulation), transient response."""
    from judder.console import emit
    from judder.errors import ModelError
    from judder.rigs.tire_dynamic import run
    if not file.is_file():
        raise ModelError("tyre property file not found", file=str(file))
    from judder.tire.brush_file import is_brush_file, load_brush
    brush = load_brush(file) if is_brush_file(file) else None    # validated before any run
    if brush is not None and ring and brush.ring is None:
        raise ModelError("--ring: the brush file has ring: rigid (no ring block)", file=str(file), field="ring")
    if not 0.0 < speed <= 100.0:       # every test rolls the wheel over the belt
        raise ModelError(f"must be positive and at most 100 m/s, got {speed:g}", field="--speed")
    if not 0.0 <= fz <= 1e5:
        raise ModelError(f"must be in [0, 1e5] N, got {fz:g}", field="--fz")
    extra = {}
    if profile is not None:
        if brush is None:
            raise ModelError("--profile is for brush-ring files (a .tir Magic Formula has no elements)",
                             field="--profile")
        from judder.io import check_writable
        check_writable(profile, "--profile")
        extra["tire"] = {"node_outputs": True}
    if test == "slip-step":
        r = run(file, test, speed=speed, fz=fz, alpha=math.radians(alpha), ring=ring, **extra)
        text = (f"slip step {alpha:g} deg at {speed:g} m/s, Fz {r['fz_mean']:.0f} N: Fy {r['fy_before']:.1f}"
                f" -> {r['fy_after']:.1f} N\n  lag time constant {r['tau_fit'] * 1e3:.3f} ms (fit),"
                f" {r['tau_63'] * 1e3:.3f} ms (63 %); sigma_y/V = {r['tau_expected'] * 1e3:.3f} ms"
                f" (sigma_y {r['sigma_y']:.4f} m)")
    elif test == "vertical-sine":
        r = run(file, test, speed=speed, fz=fz, amplitude=amplitude, frequency=frequency, ring=ring, **extra)
        text = (f"vertical sine {amplitude * 1e3:g} mm at {frequency:g} Hz, {speed:g} m/s, mean Fz"
                f" {r['fz_mean']:.0f} N:\n  dynamic stiffness {r['dynamic_stiffness']:.5g} N/m"
                f" (expected {r['dynamic_stiffness_expected']:.5g}), phase {math.degrees(r['phase']):.3f} deg"
                f" (expected {math.degrees(r['phase_expected']):.3f}), lag {r['lag_time'] * 1e3:.3f} ms")
    elif test == "cleat":
        from judder.tire import load_tir
        r0 = brush.spec.unloaded_radius if brush is not None else float(load_tir(file)["UNLOADED_RADIUS"])
        # a cleat the single contact point can ride over, at road speeds, in a run of bounded length
        for name, v, hi, what in (("--height", height, 0.5 * r0, "half the tyre's unloaded radius"),
                                  ("--length", length, 10.0, "10 m"), ("--flank", flank, 1.0, "1 m"),
                                  ("--speed", speed, 100.0, "100 m/s")):
            if not 0 < v <= hi:
                raise ModelError(f"must be positive and at most {what} ({hi:g}), got {v:g}", field=name)
        if speed < 0.5:
            raise ModelError(f"must be at least 0.5 m/s (slower, one passage is minutes of simulation at the "
                             f"rig's 0.1 ms step), got {speed:g}", field="--speed")
        r = run(file, test, speed=speed, fz=fz, height=height, length=length, flank=flank, ring=ring, **extra)
        text = (f"cleat {height * 1e3:g} x {length * 1e3:g} mm (flanks {flank * 1e3:g} mm) at {speed:g} m/s,"
                f" rolling Fz {r['fz_rolling']:.0f} N:\n  contact Fz rise {r['contact_fz_rise']:.0f} N"
                f" (point follower {r['point_follower_rise']:.0f} N), spindle Fz {r['spindle_fz_range'][0]:.0f}"
                f" .. {r['spindle_fz_range'][1]:.0f} N, spindle Fx {r['spindle_fx_range'][0]:.0f}"
                f" .. {r['spindle_fx_range'][1]:.0f} N")
    else:
        raise ModelError(f"unknown rig test {test!r}; one of slip-step, vertical-sine, cleat", field="--test")
    res = r.pop("result")
    if profile is not None:
        from judder.rigs.tire_dynamic import tread_profile
        from judder.tire.brst import plot_profile
        r["profile"] = plot_profile(tread_profile(res), profile, f"{file.name}: {test} on the rig, t = {res.t[-1]:.3f} s "
                                    "(red ticks: sliding)")
        text += f"\n  wrote {r['profile']}"
    emit(r, as_json, text)


@tire_app.command("fit")
def fit_cmd(file: Path = typer.Argument(..., help=".tir file (targets and kept data) or a brush-ring .yaml base"),
            model: str = typer.Option("brush_ring", "--model", help="the model to fit: brush_ring"),
            out: Path = typer.Option(..., "--out", help="the brush-ring YAML to write"),
            from_csv: Path = typer.Option(None, "--from-csv",
                                          help="measured steady-state points (name [unit] headers)"),
            figure: Path = typer.Option(None, "--figure", help="overlay PNG (default OUT with .fit.png)"),
            max_evaluations: int = typer.Option(None, "--max-evaluations", min=1,
                                                help="cap on least-squares function evaluations"),
            as_json: bool = typer.Option(False, "--json", help="machine-readable output")) -> None:
    """Fit a brush-ring tyre to a .tir file's steady-state curves (or to CSV points); write it and a report."""
    from judder.console import emit
    from judder.errors import ModelError
    from judder.tire.brush_fit import fit_brush
    if model != "brush_ring":
        raise ModelError(f"unknown model {model!r}; one of brush_ring", field="--model")
    r = fit_brush(file, out, csv=from_csv, figure=figure, max_nfev=max_evaluations)
    lines = [f"fitted {file} -> {out} ({r['points']} points, {r['evaluations']} evaluations)",
             "  RMS error, % of each curve's peak (mean / worst over loads and cambers):"]
    lines += [f"    {k:<12} {v['mean_percent']:6.2f} / {v['max_percent']:6.2f}" for k, v in r["per_kind"].items()]
    lines += [f"  overall {r['overall_percent']:.2f} %; element steps with a non-unique slide speed:"
              f" {r['non_unique_steps']}", f"  wrote {r['out']}", f"  wrote {r['figure']}"]
    emit(r, as_json, "\n".join(lines))


def register(app: typer.Typer) -> None:
    """Add the ``tire`` sub-app to the root app."""
    app.add_typer(tire_app, name="tire")
