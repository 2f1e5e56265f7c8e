"""Synthetic one-axis rig data for the default car's three nonlinear bushes, and their identification.

    python tools/bushing_rig_data.py generate    # SYNTHETIC rig CSVs -> compact_car/bushings/rig/
    python tools/bushing_rig_data.py identify    # fits -> compact_car/bushings/*.csv, identification.json,
                                                 #         docs/figures/bushing_*.png, a report on stdout

The data are NOT measurements. ``generate`` evaluates a stated reference law (below) on the test plan
of paper J Table 1 and adds mild load-cell noise with a fixed seed, so a real rig's files (same
columns) can replace them and ``identify`` runs unchanged. Sources of the magnitudes:
docs/data-sources.md, "Default car bushings".

Reference law (one axis of each bush, deflection x, SI): the sum of an elastic, a friction and a
viscoelastic force, the separable structure used for filled-rubber components by Berg (1998):

    F = k_e x (1 + (x/x_p)^2)                 progressive elastic backbone
      + friction: Masing rule on the backbone F_s tanh(u/x_s) (virgin curve F_s tanh(x/x_s); a
        branch from the reversal point (x_r, F_r) is F_r + 2 F_s tanh((x - x_r)/(2 x_s)))
      + sum_i Maxwell branch (k_i, tau_i): K_i(jw) = k_i jw tau_i / (1 + jw tau_i)

The friction term gives the amplitude dependence (stiffer and less lossy at 0.1 mm than at 2 mm,
the Fletcher-Gent effect of carbon-black-filled rubber), the two Maxwell branches the rise of
stiffness with frequency and a loss angle that changes slowly over 1-50 Hz. The law is deliberately
outside the model classes the car uses (Bouc-Wen + first-order K(s); PCHIP curve + viscous damping),
so ``identify`` is a real fit and its errors are reported.

Tests per bush (all at the bush's nominal hardness, the car's ``reference_hardness``):
- quasi-static loops: sine at 0.05 Hz (peak rate 0.63 mm/s at 2 mm), amplitudes 0.1, 1.0, 2.0 mm,
  one steady cycle of 200 samples;
- static loading curve: slow ramps (0.5 mm/s) from zero to +3 mm and, recentred, to -3 mm;
- dynamic: paper J Table 1, sines at 1, 10, 20, 30, 40, 50 Hz and 0.1, 1.0, 2.0 mm, 4 steady cycles
  of 256 samples, |K| and loss angle of the fundamental, energy per cycle (loop area).
Noise: force samples + N(0, (0.3 % of reading + 1 N)^2), numpy default_rng(seed of the bush).

Identification (``identify``; judder.elements.identify, judder.rigs.bushing):
- G-bush (soft radial axis): Bouc-Wen by ``fit_bouc_wen_csv`` on the 1.0 mm loop (it spans the
  yield region, so both the reversal stiffness and the post-yield slope are in it; the 0.1 and 2.0 mm
  loops are checks). Then the rate-dependent rest: K(s) with a0 = 0 (the static stiffness belongs to
  Bouc-Wen) so that Bouc-Wen's describing function at each amplitude (the rig, sine_test) plus
  K(jw) matches all 18 Table 1 rows in log|K| and phase; started from ``fit_dynamic_stiffness`` on the
  measured K minus Bouc-Wen's.
- A-bush and rack-housing mount (radial): the static loading curve as PCHIP knots, made odd
  (f(x) = (f(x) - f(-x))/2: radial bushes are symmetric; f(0) = 0 and left/right mirror-exact), and a
  viscous damping c by least squares of Im K = c w over the 10-50 Hz rows (paper J gives these bushes
  a nonlinear static stiffness only; the 1 Hz rows are friction, which no viscous term represents).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
CAR = ROOT / "src" / "judder" / "data" / "vehicles" / "compact_car"
OUT = CAR / "bushings"
RIG = OUT / "rig"
FIG = ROOT / "docs" / "figures"
MM = 1e-3
QS_FREQ = 0.05
AMPLITUDES = (0.1 * MM, 1.0 * MM, 2.0 * MM)
FREQUENCIES = (1.0, 10.0, 20.0, 30.0, 40.0, 50.0)
STATIC_X = np.array([0.05, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0]) * MM
RAMP_RATE = 0.5 * MM
NOISE_REL, NOISE_ABS = 0.003, 1.0
BW_KEYS = ("k", "alpha", "A", "beta", "gamma", "n")

# Reference law per bush; the quasi-static secant stiffness at 1 mm equals the car's former linear
# radial value (1500, 7000, 4000 N/mm) to within 2 %.
BUSHES = {
    "gbush": dict(title="G-bush (front lower arm, rear bush), soft radial axis", hardness=65, seed=6501,
                  ke=1.17e6, xp=6.0 * MM, Fs=300.0, xs=0.35 * MM, maxwell=[(2.5e5, 0.040), (3.5e5, 0.004)]),
    "abush": dict(title="A-bush (front lower arm, front bush), radial", hardness=70, seed=7001,
                  ke=5.10e6, xp=3.5 * MM, Fs=1500.0, xs=0.40 * MM, maxwell=[(1.2e6, 0.040), (1.6e6, 0.004)]),
    "rack_mount": dict(title="rack-housing mounting bush, radial", hardness=80, seed=8001,
                       ke=2.80e6, xp=3.0 * MM, Fs=900.0, xs=0.40 * MM, maxwell=[(0.8e6, 0.040), (1.1e6, 0.004)]),
}


# --- reference law ------------------------------------------------------------------------------------
def _elastic(p, x):
    return p["ke"] * x * (1.0 + (x / p["xp"]) ** 2)


def _backbone(p, u):
    return p["Fs"] * np.tanh(u / p["xs"])


def steady_sine(p, a, f, samples, cycles):
    """Time, deflection, rate and force of the steady response to x = a sin(2 pi f t)."""
    w = 2 * math.pi * f
    t = np.arange(samples * cycles) / (samples * f)
    x = a * np.sin(w * t)
    xd = a * w * np.cos(w * t)
    g = _backbone
    # Masing: rising branch from (-a, -g(a)), falling branch from (a, g(a))
    ff = np.where(xd > 0, -g(p, a) + 2 * g(p, (x + a) / 2), g(p, a) - 2 * g(p, (a - x) / 2))
    Kv = sum(k * 1j * w * tau / (1 + 1j * w * tau) for k, tau in p["maxwell"])
    fv = np.imag(Kv * a * np.exp(1j * w * t))
    return t, x, xd, _elastic(p, x) + ff + fv


def static_ramp(p, x_end):
    """Force on a slow ramp from rest at zero (virgin friction curve, Maxwell at constant rate)."""
    v = math.copysign(RAMP_RATE, x_end)
    t = x_end / v
    fv = sum(k * tau * v * (1 - math.exp(-t / tau)) for k, tau in p["maxwell"])
    return float(_elastic(p, x_end) + _backbone(p, x_end) + fv)


def _noisy(rng, f):
    return f + (NOISE_REL * np.abs(f) + NOISE_ABS) * rng.standard_normal(np.shape(f))


def fundamental(t, x, f, freq):
    """Complex stiffness of the fundamental: force over deflection at the test frequency."""
    ph = np.exp(-2j * math.pi * freq * t)
    return complex(np.sum(f * ph) / np.sum(x * ph))


# --- generate ----------------------------------------------------------------------------------------
def _header(name, p, test):
    return (f"# SYNTHETIC rig data, not a measurement: tools/bushing_rig_data.py from a stated reference law\n"
            f"# (docs/data-sources.md, 'Default car bushings'). Bush: {p['title']}, {p['hardness']} Shore A.\n"
            f"# Test: {test}. Noise: 0.3 % of reading + 1 N (force), seed {p['seed']}.\n")


def generate() -> list[Path]:
    RIG.mkdir(parents=True, exist_ok=True)
    written = []
    for name, p in BUSHES.items():
        rng = np.random.default_rng(p["seed"])
        for a in AMPLITUDES:
            t, x, _, f = steady_sine(p, a, QS_FREQ, 200, 1)
            f = _noisy(rng, f)
            path = RIG / f"{name}_loop_{a / MM:.1f}mm.csv"
            with open(path, "w") as fh:
                fh.write(_header(name, p, f"quasi-static sine {a / MM:.1f} mm at {QS_FREQ} Hz, one steady cycle"))
                fh.write("time [s],deflection [mm],force [N]\n")
                fh.writelines(f"{ti:.4f},{xi / MM:.6f},{fi:.2f}\n" for ti, xi, fi in zip(t, x, f, strict=True))
            written.append(path)
        xs = np.concatenate([-STATIC_X[::-1], [0.0], STATIC_X])
        fs = _noisy(rng, np.array([static_ramp(p, xi) if xi else 0.0 for xi in xs]))
        fs[len(STATIC_X)] = 0.0          # the rig zeroes its load cell at rest
        path = RIG / f"{name}_static.csv"
        with open(path, "w") as fh:
            fh.write(_header(name, p, "static loading curve, ramps at 0.5 mm/s from rest at zero to +-3 mm"))
            fh.write("deflection [mm],force [N]\n")
            fh.writelines(f"{xi / MM:.3f},{fi:.1f}\n" for xi, fi in zip(xs, fs, strict=True))
        written.append(path)
        path = RIG / f"{name}_dynamic.csv"
        with open(path, "w") as fh:
            fh.write(_header(name, p, "paper J Table 1 sines, 4 steady cycles of 256 samples, fundamental"))
            fh.write("frequency [Hz],amplitude [mm],stiffness [N/mm],loss_angle [deg],energy [J]\n")
            for a in AMPLITUDES:
                for fr in FREQUENCIES:
                    t, x, xd, f = steady_sine(p, a, fr, 256, 4)
                    f = _noisy(rng, f)
                    K = fundamental(t, x, f, fr)
                    energy = float(np.sum(f * xd) / (256 * fr) / 4)
                    fh.write(f"{fr:g},{a / MM:.1f},{abs(K) / 1e3:.2f},{math.degrees(np.angle(K)):.3f},"
                             f"{energy:.5f}\n")
        written.append(path)
    return written


# --- identify ----------------------------------------------------------------------------------------
def _spec(directions=None, **kw):
    from judder.elements.bushing_nonlinear import NonlinearBushingSpec
    return NonlinearBushingSpec.model_validate({"type": "nonlinear_bushing", "i": "ground", "j": "rig",
                                                "position": [0, 0, 0], "directions": directions or {}, **kw})


def _dynamic_rows(name):
    from judder.model.properties import read_table
    t = read_table(RIG / f"{name}_dynamic.csv")
    return t["frequency"], t["amplitude"], t["stiffness"] * np.exp(1j * t["loss_angle"])


def _rigK(spec, amplitudes, freqs):
    from judder.rigs.bushing import sine_test
    return np.array([sine_test(spec, "x", a, f).K for a, f in zip(amplitudes, freqs, strict=True)])


def identify_gbush():
    from scipy.optimize import least_squares

    from judder.rigs.bushing import sine_test
    from judder.elements.identify import K_first_order, fit_bouc_wen_csv, fit_dynamic_stiffness
    rep = fit_bouc_wen_csv(RIG / "gbush_loop_1.0mm.csv")
    bw = {k: float(rep.params[k]) for k in BW_KEYS}
    fr, am, Km = _dynamic_rows("gbush")
    # Bouc-Wen is rate independent: its describing function per amplitude, from the rig at 1 Hz
    kbw = {a: sine_test(_spec({"x": {"bouc_wen": bw}}), "x", a, 1.0).K for a in np.unique(am)}
    Kb = np.array([kbw[a] for a in am])
    start = fit_dynamic_stiffness(fr, np.abs(Km - Kb), np.angle(Km - Kb)).params

    def res(q):
        a1, b1 = np.exp(q)
        K = Kb + K_first_order(fr, 0.0, a1, 1.0, b1)
        return np.concatenate([np.log(np.abs(K) / np.abs(Km)), np.angle(K) - np.angle(Km)])
    sol = least_squares(res, np.log([start["a1"], start["b1"]]), xtol=1e-14, ftol=1e-14)
    a1, b1 = map(float, np.exp(sol.x))
    dyn = {"a0": 0.0, "a1": a1, "b0": 1.0, "b1": b1}
    return {"bouc_wen": bw, "dynamic": dyn, "bouc_wen_fit": {"rms_N": rep.rms["force"], "r2": rep.r2["force"]},
            "spec": _spec({"x": {"bouc_wen": bw, "dynamic": dyn}})}


def identify_curve_bush(name):
    from judder.model.properties import read_table
    t = read_table(RIG / f"{name}_static.csv")
    x, f = t["deflection"], t["force"]
    if not np.allclose(x, -x[::-1]):
        raise SystemExit(f"{name}: the static curve must be sampled symmetrically about zero")
    f = 0.5 * (f - f[::-1])
    if not np.all(np.diff(f) > 0):
        raise SystemExit(f"{name}: the static curve is not increasing; smooth the data first")
    fr, am, Km = _dynamic_rows(name)
    sel = fr >= 10.0
    w = 2 * math.pi * fr[sel]
    c = float(np.sum(w * Km.imag[sel]) / np.sum(w * w))
    curve = {"x": x.tolist(), "f": f.tolist()}
    return {"curve": curve, "damping": c, "spec": _spec({"x": {"curve": curve}}, damping=[c, 0.0, 0.0])}


def check(name, spec):
    """Re-simulate the rig with ``spec``: errors against the shipped loops and Table 1 rows."""
    from judder.rigs.bushing import sine_test
    from judder.model.properties import read_table
    fr, am, Km = _dynamic_rows(name)
    K = _rigK(spec, am, fr)
    out = {"stiffness_err_pct": (np.abs(K) / np.abs(Km) - 1) * 100,
           "loss_err_deg": np.degrees(np.angle(K) - np.angle(Km)), "frequency": fr, "amplitude": am,
           "K_meas": Km, "K_model": K, "loops": {}}
    for a in AMPLITUDES:
        t = read_table(RIG / f"{name}_loop_{a / MM:.1f}mm.csv")
        r = sine_test(spec, "x", a, QS_FREQ, samples=200)
        f = t["force"]
        out["loops"][a] = {"x": t["deflection"], "f": f, "f_model": r.force,
                           "rms_pct_of_peak": float(np.sqrt(np.mean((r.force - f) ** 2)) / np.max(np.abs(f)) * 100),
                           "secant_err_pct": float((np.ptp(r.force) / np.ptp(f) - 1) * 100)}
    return out


def _figure(name, title, chk, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 3.4))
    ax = fig.add_subplot(131)
    for a, lp in chk["loops"].items():
        ax.plot(lp["x"] * 1e3, lp["f"] * 1e-3, ".", ms=2, label=f"{a / MM:.1f} mm data")
        ax.plot(lp["x"] * 1e3, lp["f_model"] * 1e-3, "-", lw=1)
    ax.set_xlabel("deflection [mm]")
    ax.set_ylabel("force [kN]")
    ax.set_title("0.05 Hz loops: data (dots), model")
    ax.legend(fontsize=7)
    a1, a2 = fig.add_subplot(132), fig.add_subplot(133)
    for a in AMPLITUDES:
        s = np.isclose(chk["amplitude"], a)
        fr = chk["frequency"][s]
        ln, = a1.plot(fr, np.abs(chk["K_meas"][s]) * 1e-3, "o", ms=3, label=f"{a / MM:.1f} mm")
        a1.plot(fr, np.abs(chk["K_model"][s]) * 1e-3, "-", color=ln.get_color())
        a2.plot(fr, np.degrees(np.angle(chk["K_meas"][s])), "o", ms=3, color=ln.get_color())
        a2.plot(fr, np.degrees(np.angle(chk["K_model"][s])), "-", color=ln.get_color())
    a1.set_xlabel("frequency [Hz]")
    a1.set_ylabel("|K| [N/mm]")
    a1.set_title("Table 1: data (o), model (-)")
    a1.legend(fontsize=7)
    a2.set_xlabel("frequency [Hz]")
    a2.set_ylabel("loss angle [deg]")
    fig.suptitle(f"{title} - SYNTHETIC data, identified model", fontsize=9)
    fig.tight_layout()
    FigureCanvasAgg(fig)
    fig.savefig(path, format="png", dpi=80)


def _write_row(path, comment, header, values):
    with open(path, "w") as fh:
        fh.write(comment)
        fh.write(",".join(header) + "\n")
        fh.write(",".join(f"{v:.8g}" for v in values) + "\n")


def identify() -> dict:
    note = "# Identified by tools/bushing_rig_data.py identify from the SYNTHETIC rig data in rig/ ({}).\n"
    g = identify_gbush()
    bw, dyn = g["bouc_wen"], g["dynamic"]
    _write_row(OUT / "gbush_x_bouc_wen.csv", note.format("gbush_loop_1.0mm.csv") +
               "# Bouc-Wen (paper J Eq. 2-3) of the soft radial axis at 65 Shore A; beta, gamma in 1/m^n.\n",
               ["k [N/m]", "alpha", "A", "beta", "gamma", "n"], [bw[k] for k in BW_KEYS])
    _write_row(OUT / "gbush_x_dynamic.csv", note.format("gbush_dynamic.csv") +
               "# K(s) = (a0 + a1 s)/(b0 + b1 s) (paper J Eq. 7), the rate-dependent rest beside Bouc-Wen.\n",
               ["a0 [N/m]", "a1 [N*s/m]", "b0", "b1 [s]"], [dyn["a0"], dyn["a1"], dyn["b0"], dyn["b1"]])
    result = {"gbush": {"bouc_wen": bw, "dynamic": dyn, "bouc_wen_fit_1mm_loop": g["bouc_wen_fit"]}}
    specs = {"gbush": g["spec"]}
    for name in ("abush", "rack_mount"):
        r = identify_curve_bush(name)
        with open(OUT / f"{name}_radial_curve.csv", "w") as fh:
            fh.write(note.format(f"{name}_static.csv") +
                     f"# Static radial curve at {BUSHES[name]['hardness']} Shore A, odd part of the loading curve.\n")
            fh.write("deflection [mm],force [N]\n")
            fh.writelines(f"{xi / MM:.3f},{fi:.1f}\n" for xi, fi in zip(r["curve"]["x"], r["curve"]["f"], strict=True))
        result[name] = {"damping_N_s_per_m": r["damping"]}
        specs[name] = r["spec"]
    for name, spec in specs.items():
        chk = check(name, spec)
        _figure(name, BUSHES[name]["title"], chk, FIG / f"bushing_{name}_fit.png")
        result[name]["check"] = {
            "stiffness_err_pct_max": float(np.abs(chk["stiffness_err_pct"]).max()),
            "loss_err_deg_max": float(np.abs(chk["loss_err_deg"]).max()),
            "loops": {f"{a / MM:.1f}mm": {k: v for k, v in lp.items() if not k.startswith(("x", "f"))}
                      for a, lp in chk["loops"].items()},
            "rows": [{"frequency": float(f), "amplitude_mm": float(a / MM), "stiffness_err_pct": float(e),
                      "loss_err_deg": float(d)} for f, a, e, d in
                     zip(chk["frequency"], chk["amplitude"], chk["stiffness_err_pct"], chk["loss_err_deg"],
                         strict=True)]}
    with open(OUT / "identification.json", "w") as fh:
        json.dump(result, fh, indent=1)
        fh.write("\n")
    return result


def main(argv):
    if argv[1:] == ["generate"]:
        for p in generate():
            print(p.relative_to(ROOT))
    elif argv[1:] == ["identify"]:
        r = identify()
        for name, v in r.items():
            print(name, json.dumps({k: x for k, x in v.items() if k != "check"}))
            c = v["check"]
            print(f"  |K| error max {c['stiffness_err_pct_max']:.1f} %, loss angle error max "
                  f"{c['loss_err_deg_max']:.1f} deg; loops: " +
                  ", ".join(f"{a}: rms {lp['rms_pct_of_peak']:.1f} % of peak, p-p {lp['secant_err_pct']:+.1f} %"
                            for a, lp in c["loops"].items()))
    else:
        print(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
