"""Sine sweep: a linear chirp on one model input (a corner's road height, a brake or steering torque),
simulated with every nonlinearity from static equilibrium, and the frequency responses it measures.

The input's signal is replaced by ``amplitude * sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)))`` for
``tau`` in [0, T] after a settling time; the recorded sensors over the sweep give per output the H1
estimate ``H = S_uy / S_uu`` (Welch averages, Hann windows, half overlap) and the coherence
``|S_uy|^2 / (S_uu S_yy)``, which falls where the response is not linear in the input or not driven
by it. Beside it the linear model's FRF about the same equilibrium (``judder.analysis.linear.frf``)
at the same frequencies: where the two differ with a high coherence, the amplitude matters
(bushing curves, backlash, friction) or the sweep is too fast for the resonance (T / (f1 - f0)
seconds per Hz against a mode's decay time).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError


@dataclass
class Sweep:
    input: str
    amplitude: float | str                # SI value of the input's dimension, or a string with units
    outputs: list[str]
    f0: float = 1.0                       # Hz
    f1: float = 50.0
    duration: float = 20.0                # s of sweep
    settle: float = 0.5                   # s at rest before it
    tail: float = 0.5                     # s after it (the response rings out)
    step: float = 5e-4
    output_rate: float | None = None      # default: 20 samples per period of f1, at least 500 Hz
    segment: float | None = None          # Welch segment [s]; default duration / 8 (resolution 8 / T)


@dataclass
class SweepResult:
    result: object                        # judder.results.Result of the run (the input as a channel)
    frequency_hz: np.ndarray
    H: dict[str, np.ndarray]              # output -> H1 (complex)
    coherence: dict[str, np.ndarray]
    H_linear: dict[str, np.ndarray]
    units: dict[str, str]                 # output -> "unit/input unit"
    summary: dict = field(default_factory=dict)


def _band(f, s: Sweep):
    return (f >= s.f0) & (f <= s.f1)


def run_sweep(model, sweep: Sweep, overrides: dict | None = None, file: str | None = None) -> SweepResult:
    """Run ``sweep`` on ``model`` (a Model, or a path to a model file) and estimate its FRFs."""
    from scipy import signal as sps

    from judder.analysis.linear import frf
    from judder.mbs.compile import compile_model
    from judder.model.load import load_model
    from judder.model.schema import Model
    from judder.solve.linearize import linearize
    from judder.solve.simulate import simulate
    from judder.solve.statics import equilibrium
    from judder.units import SI_UNITS, to_si

    if not isinstance(model, Model):
        file = str(model)
        model = load_model(model, overrides)
    if sweep.input not in model.inputs:
        raise ModelError(f"unknown input {sweep.input!r}; the model has {sorted(model.inputs)}", file=file,
                         field="input")
    if not (0 < sweep.f0 < sweep.f1) or sweep.duration <= 0:
        raise ModelError(f"a sweep needs 0 < f0 < f1 and a positive duration (got f0 {sweep.f0}, f1 {sweep.f1}, "
                         f"duration {sweep.duration})", file=file, field="sweep")
    dim = model.inputs[sweep.input].dimension
    amp = to_si(sweep.amplitude, dim, field="amplitude", file=file)
    if amp == 0:
        raise ModelError("the sweep amplitude must not be zero", file=file, field="amplitude")
    d = model.model_dump(mode="python")
    d["inputs"][sweep.input]["signal"] = {"type": "chirp", "amplitude": amp, "f0": sweep.f0, "f1": sweep.f1,
                                         "duration": sweep.duration, "start": sweep.settle}
    cm = compile_model(Model.model_validate(d), file=file)
    bad = [o for o in sweep.outputs if o not in cm.channel_names]
    if bad or not sweep.outputs:
        import difflib
        near = {o: difflib.get_close_matches(o, cm.channel_names, n=3) for o in bad}
        raise ModelError(f"unknown outputs {bad} (close: {near})" if bad else "no outputs given", file=file,
                         field="outputs")
    st = equilibrium(cm)
    if not st.success:
        raise ModelError(f"no static equilibrium to start the sweep from (largest force left "
                         f"{st.residual_force:.3g} N)", file=file)
    fs = sweep.output_rate or max(500.0, 20.0 * sweep.f1)
    t_end = sweep.settle + sweep.duration + sweep.tail
    res = simulate(cm, t_end=t_end, step=sweep.step, output_rate=fs, y0=st.y, progress=False,
                   metadata={"sweep": {**sweep.__dict__, "amplitude_si": amp}})
    u = np.empty(len(cm.input_names))
    ui = cm.input_names.index(sweep.input)
    uin = np.empty(len(res.t))
    for k, tk in enumerate(res.t):
        cm.code.eval_inputs(float(tk), cm.M[7], cm.M[8], cm.M[9], u)
        uin[k] = u[ui]
    res.channels[f"input.{sweep.input}"] = uin          # the chirp itself, as recorded
    res.units[f"input.{sweep.input}"] = SI_UNITS[dim]
    win = (res.t >= sweep.settle) & (res.t <= sweep.settle + sweep.duration + sweep.tail)
    nper = int(round((sweep.segment or sweep.duration / 8) * fs))
    x = uin[win]
    f, Suu = sps.welch(x, fs=fs, nperseg=nper)
    lin = linearize(cm, st.y, inputs=[sweep.input], outputs=list(sweep.outputs))
    keep = _band(f, sweep)
    Hl = frf(lin, f[keep])
    H, coh, HL, units = {}, {}, {}, {}
    for j, o in enumerate(sweep.outputs):
        y = res[o][win] - np.mean(res[o][win])
        _, Suy = sps.csd(x, y, fs=fs, nperseg=nper)
        _, Syy = sps.welch(y, fs=fs, nperseg=nper)
        H[o] = (Suy / Suu)[keep]
        coh[o] = (np.abs(Suy) ** 2 / np.maximum(Suu * Syy, 1e-300))[keep]
        HL[o] = Hl[:, j, 0]
        units[o] = f"{lin.output_units[j]}/{SI_UNITS[dim]}"
    fk = f[keep]
    summary = {"input": sweep.input, "amplitude": amp, "band_hz": [sweep.f0, sweep.f1],
               "resolution_hz": float(fs / nper), "wall_time_s": res.metadata["wall_time_s"],
               "real_time_factor": res.metadata["real_time_factor"], "outputs": {}}
    # Welch segments reach the band's ends only partly: compare inside by two resolution widths
    inner = (fk >= sweep.f0 + 2 * fs / nper) & (fk <= sweep.f1 - 2 * fs / nper)
    for o in sweep.outputs:
        good = (coh[o] > 0.95) & inner
        rel = np.abs(np.abs(H[o]) / np.maximum(np.abs(HL[o]), 1e-300) - 1)
        ks, kl = int(np.argmax(np.abs(H[o]))), int(np.argmax(np.abs(HL[o])))
        summary["outputs"][o] = {
            "unit": units[o], "peak_hz": float(fk[ks]), "peak": float(abs(H[o][ks])),
            "linear_peak_hz": float(fk[kl]), "linear_peak": float(abs(HL[o][kl])),
            "coherent_share": float(good.sum() / max(inner.sum(), 1)),
            "median_magnitude_difference": float(np.median(rel[good])) if good.any() else None}
    return SweepResult(result=res, frequency_hz=fk, H=H, coherence=coh, H_linear=HL, units=units, summary=summary)


def sweep_figure(sr: SweepResult, path):
    """Per output: |H| from the sweep against the linear FRF, and the coherence."""
    from judder.report.figures import new_figure, save_figure
    outs = list(sr.H)
    fig = new_figure((8.0, 2.2 + 2.6 * len(outs)))
    axes = fig.subplots(2 * len(outs), 1, gridspec_kw={"height_ratios": [3, 1] * len(outs)}, squeeze=False)[:, 0]
    f = sr.frequency_hz
    for k, o in enumerate(outs):
        ax, cx = axes[2 * k], axes[2 * k + 1]
        ax.semilogy(f, np.abs(sr.H[o]), label="sweep (nonlinear model), H1")
        ax.semilogy(f, np.abs(sr.H_linear[o]), "k--", lw=1, label="linear model about equilibrium")
        ax.set_ylabel(f"[{sr.units[o]}]", fontsize=8)
        ax.set_title(o, fontsize=9)
        ax.legend(fontsize=7)
        ax.grid(True, which="both", lw=0.3)
        cx.plot(f, sr.coherence[o], color="tab:green")
        cx.set_ylim(0, 1.05)
        cx.set_ylabel("coherence", fontsize=8)
        cx.grid(True, lw=0.3)
    axes[-1].set_xlabel("frequency [Hz]")
    return save_figure(fig, path)
