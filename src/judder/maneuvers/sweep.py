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
from pydantic import Field

from judder.errors import ModelError
from judder.maneuvers.base import Maneuver, Phase, run_maneuver
from judder.model.quantity import Q
from judder.model.schema import Strict


class Sweep(Strict):
    """Settings of a sweep. ``input``: a model input, or ``ROLE.INPUT`` (``front-left.road``);
    ``outputs``: result channels or ``ROLE.SENSOR.QUANTITY`` references; ``amplitude``: in the input's
    dimension (a number is SI, a string may carry units)."""
    input: str
    amplitude: float | str
    outputs: list[str] = Field(min_length=1)
    f0: Q("frequency") = Field(1.0, gt=0)
    f1: Q("frequency") = Field(50.0, gt=0)
    duration: Q("time") = Field(20.0, gt=0)             # s of sweep
    settle: Q("time") = Field(0.5, ge=0)                # s at rest before it
    tail: Q("time") = Field(0.5, ge=0)                  # s after it (the response rings out)
    step: Q("time") = Field(5e-4, gt=0)
    output_rate: Q("frequency") | None = None           # default: 20 samples per period of f1, at least 500 Hz
    segment: Q("time") | None = None                    # Welch segment; default duration / 8 (resolution 8 / T)

    def model_post_init(self, _):
        if not self.f0 < self.f1:
            raise ValueError(f"a sweep needs f0 < f1 (got f0 {self.f0:g}, f1 {self.f1:g} Hz)")


def sweep_settings(**settings) -> Sweep:
    """``Sweep(**settings)``, with a bad value refused as a ModelError naming the field."""
    from pydantic import ValidationError
    try:
        return Sweep(**settings)
    except ValidationError as exc:
        from judder.model.errors import from_validation_error
        from judder.model.yamlio import SourceMap
        raise from_validation_error(exc, settings, SourceMap(), None) from None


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


def _input_name(model, ref: str) -> str:
    if ref in model.inputs:
        return ref
    role, dot, part = ref.rpartition(".")
    if dot and model.roles:
        from judder.vehicle.view import VehicleView
        return VehicleView(model).role(role).input(part)
    raise ModelError(f"unknown input {ref!r}; the model has {sorted(model.inputs)}", field="input")


class SweepManeuver(Maneuver):
    """A chirp on one input from static equilibrium (see the module docstring)."""
    type = "sweep"
    Settings = Sweep
    require_statics = True
    quick = {"f1": "10 Hz", "duration": "1 s", "settle": "0.1 s", "tail": "0.1 s"}

    @property
    def output_rate(self) -> float:
        return self.settings.output_rate or max(500.0, 20.0 * self.settings.f1)

    def prepare(self, model, view):
        from judder.model.schema import Model
        from judder.units import to_si
        s = self.settings
        name = _input_name(model, s.input)
        amp = to_si(s.amplitude, model.inputs[name].dimension, field="amplitude", file=self.file)
        if amp == 0:
            raise ModelError("the sweep amplitude must not be zero", file=self.file, field="amplitude")
        d = model.model_dump(mode="python")
        d["inputs"][name]["signal"] = {"type": "chirp", "amplitude": amp, "f0": s.f0, "f1": s.f1,
                                       "duration": s.duration, "start": s.settle}
        return Model.model_validate(d)

    def phases(self, cm, view):
        s = self.settings
        return [Phase("recorded", 0.0, s.settle + s.duration + s.tail)]

    def outputs(self, cm, view) -> list[str]:
        """The output channels (references resolved through the roles)."""
        out = []
        for o in self.settings.outputs:
            ch = o if o in cm.channel_names else (view.channel(o) if cm.model.roles and o.count(".") >= 2 else o)
            out.append(ch)
        bad = [o for o in out if o not in cm.channel_names]
        if bad:
            import difflib
            near = {o: difflib.get_close_matches(o, cm.channel_names, n=3) for o in bad}
            raise ModelError(f"unknown outputs {bad} (close: {near})", file=self.file, field="outputs")
        return out

    def responses(self, result, view) -> dict:
        return super().responses(result, view) if self.response_specs else {}

    def report(self, run, out, note: str | None = None) -> dict:
        """The Result, ``summary.json`` (per output: peak, linear peak, coherent share, median
        difference) and ``sweep.png`` (|H| against the linear FRF, coherence) in the folder ``out``."""
        import json
        from pathlib import Path

        from judder.io import write_text
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        sr = analyse_sweep(run)
        sr.result.save(out / "result.parquet")
        summary = {"maneuver": self.describe(), **sr.summary, "figure": str(sweep_figure(sr, out / "sweep.png"))}
        write_text(out / "summary.json", json.dumps(summary, indent=2, default=float))
        return summary


def run_sweep(model, sweep: Sweep, overrides: dict | None = None, file: str | None = None) -> SweepResult:
    """Run ``sweep`` on ``model`` (a Model, or a path to a model file) and estimate its FRFs."""
    return analyse_sweep(run_maneuver(SweepManeuver(sweep, file=file), model, overrides, progress=False))


def analyse_sweep(run) -> SweepResult:
    """H1 and coherence per output of a sweep run, against the linear FRF about its equilibrium."""
    from scipy import signal as sps

    from judder.analysis.linear import frf
    from judder.solve.linearize import linearize
    from judder.units import SI_UNITS

    man, cm, res = run.maneuver, run.cm, run.result
    sweep = man.settings
    outputs = man.outputs(cm, run.view)
    name = _input_name(cm.model, sweep.input)
    dim = cm.model.inputs[name].dimension
    amp = float(cm.model.inputs[name].signal.amplitude)
    fs = man.output_rate
    u = np.empty(len(cm.input_names))
    ui = cm.input_names.index(name)
    uin = np.empty(len(res.t))
    for k, tk in enumerate(res.t):
        cm.call("eval_inputs", float(tk), cm.M.sig_kind, cm.M.sig_par, cm.M.sig_tab, u)
        uin[k] = u[ui]
    res.channels[f"input.{name}"] = uin          # the chirp itself, as recorded
    res.units[f"input.{name}"] = SI_UNITS[dim]
    win = (res.t >= sweep.settle) & (res.t <= sweep.settle + sweep.duration + sweep.tail)
    nper = int(round((sweep.segment or sweep.duration / 8) * fs))
    x = uin[win]
    f, Suu = sps.welch(x, fs=fs, nperseg=nper)
    lin = linearize(cm, run.statics.y, inputs=[name], outputs=list(outputs))
    keep = _band(f, sweep)
    Hl = frf(lin, f[keep])
    H, coh, HL, units = {}, {}, {}, {}
    for j, o in enumerate(outputs):
        y = res[o][win] - np.mean(res[o][win])
        _, Suy = sps.csd(x, y, fs=fs, nperseg=nper)
        H[o] = (Suy / Suu)[keep]
        coh[o] = sps.coherence(x, y, fs=fs, nperseg=nper)[1][keep]
        HL[o] = Hl[:, j, 0]
        units[o] = f"{lin.output_units[j]}/{SI_UNITS[dim]}"
    fk = f[keep]
    summary = {"input": name, "amplitude": amp, "band_hz": [sweep.f0, sweep.f1],
               "resolution_hz": float(fs / nper), "wall_time_s": res.metadata["wall_time_s"],
               "real_time_factor": res.metadata["real_time_factor"], "outputs": {}}
    # Welch segments reach the band's ends only partly: compare inside by two resolution widths
    inner = (fk >= sweep.f0 + 2 * fs / nper) & (fk <= sweep.f1 - 2 * fs / nper)
    for o in outputs:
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
