"""Steady-state tyre test rig: characteristic curves, their summary and plots.

``tire_curves`` and ``tire_eval`` are the Python functions behind ``judder tire curves`` and
``judder tire eval``. All SI (angles rad); forces in the ISO W axis system of the file.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from judder.errors import ModelError
from judder.io import atomic_write
from judder.tire.mf import evaluate
from judder.tire.params import TireParameters, load_tir


def _as_params(tire) -> TireParameters:
    return tire if isinstance(tire, TireParameters) else load_tir(tire)


def steady_curves(tire, loads=None, cambers=None, vx: float | None = None, n: int = 241,
                  pressure: float = 0.0) -> dict:
    """Pure-slip curves Fx(kappa), Fy(alpha), Mz(alpha) per load and camber, and combined Fx-Fy.

    Defaults: loads 0.5, 1, 1.5 x FNOMIN (below FZMAX), cambers 0, 2, 4 deg (inside CAMMIN/MAX),
    vx = LONGVL. Returns arrays keyed by curve kind and ``(load, camber)``.
    """
    P = _as_params(tire)
    fz0 = P["FNOMIN"]
    if loads is None:
        loads = [f * fz0 for f in (0.5, 1.0, 1.5) if f * fz0 <= P["FZMAX"]] or [fz0]
    if cambers is None:
        cambers = [g for g in (0.0, math.radians(2), math.radians(4)) if P["CAMMIN"] <= g <= P["CAMMAX"]]
    vx = P["LONGVL"] if vx is None else float(vx)
    kappa = np.linspace(max(-1.0, P["KPUMIN"]), min(1.0, P["KPUMAX"]), n)
    amax = min(math.radians(20), P["ALPMAX"], -P["ALPMIN"])
    alpha = np.linspace(-amax, amax, n)
    out = {"loads": list(map(float, loads)), "cambers": list(map(float, cambers)), "vx": vx,
           "kappa": kappa, "alpha": alpha, "fx": {}, "fy": {}, "mz": {}, "combined": {}, "at_zero": {}}
    for fz in loads:
        for g in cambers:
            rk = evaluate(P, fz, kappa=kappa, gamma=g, vx=vx, pressure=pressure)
            ra = evaluate(P, fz, alpha=alpha, gamma=g, vx=vx, pressure=pressure)
            out["fx"][(fz, g)] = rk["Fx"]
            out["fy"][(fz, g)] = ra["Fy"]
            out["mz"][(fz, g)] = ra["Mz"]
        z = evaluate(P, fz, vx=vx, pressure=pressure)
        out["at_zero"][fz] = {k: float(v) for k, v in z.items()}
        # combined: sweep kappa at a few slip angles (camber 0) -> friction "ellipse"
        comb = {}
        for a in np.radians([1.0, 2.0, 4.0, 8.0]):
            if a <= amax:
                r = evaluate(P, fz, kappa=kappa, alpha=a, vx=vx, pressure=pressure)
                comb[float(a)] = (r["Fx"], r["Fy"])
        out["combined"][fz] = comb
    return out


def curve_summary(P: TireParameters, curves: dict) -> dict:
    """Per load (camber 0 if present): peak Fx and its kappa, peak |Fy| and its alpha, mu, slip
    stiffnesses (kernel value and finite-difference slope at zero slip)."""
    g0 = min(curves["cambers"], key=abs)
    k, a = curves["kappa"], curves["alpha"]
    rows = []
    for fz in curves["loads"]:
        fx, fy = curves["fx"][(fz, g0)], curves["fy"][(fz, g0)]
        ik_pos = int(np.argmax(fx))
        ia = int(np.argmax(np.abs(fy)))
        h = 1e-5
        fxd = evaluate(P, fz, kappa=np.array([-h, h]), vx=curves["vx"])["Fx"]
        fyd = evaluate(P, fz, alpha=np.array([-h, h]), vx=curves["vx"])["Fy"]
        z = curves["at_zero"][fz]
        rows.append({"fz": fz, "camber": g0, "fx_peak": float(fx[ik_pos]),
                     "kappa_at_fx_peak": float(k[ik_pos]), "fx_min": float(fx.min()),
                     "fy_peak": float(abs(fy[ia])), "alpha_at_fy_peak": float(a[ia]),
                     "mu_x": float(fx[ik_pos] / fz), "mu_y": float(abs(fy[ia]) / fz),
                     "Kxk": z["Kxk"], "Kya": z["Kya"],
                     "Kxk_fd": float((fxd[1] - fxd[0]) / (2 * h)),
                     "Kya_fd": float((fyd[1] - fyd[0]) / (2 * h)),
                     "Re": z["Re"], "Rl": z["Rl"], "sigma_x": z["sigma_x"], "sigma_y": z["sigma_y"]})
    return {"file": P.source, "version": P.version, "fnomin": P["FNOMIN"], "r0": P["UNLOADED_RADIUS"],
            "vx": curves["vx"], "per_load": rows}


def _save_atomic(fig, path: Path) -> None:
    """Write a figure through ``judder.io.atomic_write`` (fsync, rename, clean-up on failure)."""
    with atomic_write(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)


def plot_curves(P: TireParameters, curves: dict, out_dir, stem: str = "tire") -> list[str]:
    """PNG plots Fx(kappa), Fy(alpha), Mz(alpha), combined Fx-Fy in ``out_dir`` (Agg, no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ModelError(f"cannot create output directory: {exc.strerror}", file=str(out)) from exc
    paths = []
    specs = [("fx", "kappa", "slip ratio kappa [-]", "Fx [N]", 1.0),
             ("fy", "alpha", "slip angle alpha [deg]", "Fy [N]", 180 / math.pi),
             ("mz", "alpha", "slip angle alpha [deg]", "Mz [N m]", 180 / math.pi)]
    for kind, xname, xl, yl, xs in specs:
        fig = Figure(figsize=(7, 4.5))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        for (fz, g), y in curves[kind].items():
            ax.plot(curves[xname] * xs, y, label=f"Fz {fz:.0f} N, camber {math.degrees(g):.1f} deg")
        ax.set(xlabel=xl, ylabel=yl, title=f"{P.version}: {Path(P.source or stem).name}")
        ax.grid(True)
        ax.legend(fontsize=7)
        path = out / f"{stem}_{kind}.png"
        _save_atomic(fig, path)
        paths.append(str(path))
    fig = Figure(figsize=(6, 6))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for fz, comb in curves["combined"].items():
        for a, (fx, fy) in comb.items():
            ax.plot(fx, fy, label=f"Fz {fz:.0f} N, alpha {math.degrees(a):.0f} deg")
    ax.set(xlabel="Fx [N]", ylabel="Fy [N]", title="combined slip (kappa sweep at fixed alpha)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    ax.legend(fontsize=6)
    path = out / f"{stem}_combined.png"
    _save_atomic(fig, path)
    paths.append(str(path))
    return paths


def tire_curves(path, out_dir=None, loads=None, cambers=None) -> dict:
    """Curves of a ``.tir`` file: summary dict; PNGs written to ``out_dir`` when given."""
    P = load_tir(path)
    curves = steady_curves(P, loads=loads, cambers=cambers)
    summary = curve_summary(P, curves)
    summary["plots"] = plot_curves(P, curves, out_dir, stem=Path(path).stem) if out_dir is not None else []
    summary["warnings"] = P.warnings
    return summary


def tire_eval(path, fz: float, kappa: float = 0.0, alpha: float = 0.0, gamma: float = 0.0,
              vx: float | None = None, pressure: float = 0.0, omega: float = math.nan) -> dict:
    """One steady-state operating point of a ``.tir`` file: forces, moments and radii (SI)."""
    P = _as_params(path)
    if not math.isfinite(fz) or fz < 0:
        raise ModelError(f"Fz must be a finite load >= 0 N, got {fz}", field="fz")
    vx = P["LONGVL"] if vx is None else vx
    r = evaluate(P, fz, kappa=kappa, alpha=alpha, gamma=gamma, vx=vx, pressure=pressure, omega=omega)
    res = {k: float(v) for k, v in r.items()}
    res["loaded_radius"] = res["Rl"]
    res["inputs"] = {"fz": fz, "kappa": kappa, "alpha": alpha, "gamma": gamma, "vx": vx,
                     "pressure": pressure if pressure > 0 else P["INFLPRES"]}
    return res
