"""Frequency responses about a steady running state: straight or in a steady turn (paper S Figs. 9, 10).

The car is trimmed (``judder.vehicle.cornering.car_trim``: steady state by Newton, the steering
wheel held at the trim's angle or free in the hands) and linearised there
(``judder.solve.linearize.linearize``) with the excited corner's road height ``h`` and its rate
``h'`` as inputs. The tyre sees the rate as the road surface's vertical velocity (its damping and
slip velocities), so for a road moving as ``h e^{jwt}`` the response is

    H(jw) = H_h(jw) + jw H_h'(jw),

the two columns of the linear model combined (without the rate the tyre's damping would act as if
the road stood still while its height changed, which is wrong by the damping force ``c jw h``).

The linear model is the Jacobian at the trim's instant in ground axes. In a turn the operating point
rotates at the yaw rate r; the perturbation equations are time-invariant only in the turning frame,
and the ground-axes A neglects the frame's rotation, an error of order ``r / w`` (0.144 rad/s at
4 m/s^2 and 100 km/h: below 0.5 % above 5 Hz). Paper S linearises with friction and play removed:
the trim model does the same for the rack-and-pinion play (``linear_mesh``), see ``running_model``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from judder.errors import ModelError


def held_inputs(cm, du):
    """A copy of ``cm`` whose inputs are held constant at their t = 0 values plus ``du`` (the
    compiled model itself is not changed)."""
    u = np.empty(len(cm.input_names))
    cm.call("eval_inputs", 0.0, cm.M.sig_kind, cm.M.sig_par, cm.M.sig_tab, u)
    M = cm.M._replace(sig_kind=cm.M.sig_kind.copy(), sig_par=cm.M.sig_par.copy())
    M.sig_kind[:, 0] = 0
    M.sig_par[:, 0] = u + np.asarray(du, float)
    return dataclasses.replace(cm, M=M)


@dataclass
class RollingFRF:
    label: str
    frequency_hz: np.ndarray
    H: np.ndarray                    # complex, output unit per input unit (SI)
    input: str                       # the road-height input
    output: str                      # the output channel
    unit: str                        # of H (SI)
    trim: dict = field(default_factory=dict)
    H_height_only: np.ndarray | None = None    # without the rate input (for comparison)
    refined_peak: tuple[float, float] | None = None    # |H| maximum on a fine grid about the grid's
    modes: list = field(default_factory=list)          # the lightly damped modes near the peak

    @property
    def peak(self) -> tuple[float, float]:
        if self.refined_peak is not None:
            return self.refined_peak
        k = int(np.argmax(np.abs(self.H)))
        return float(self.frequency_hz[k]), float(abs(self.H[k]))

    def to_dict(self, scale: float = 1.0, unit: str | None = None) -> dict:
        f, m = self.peak
        return {"label": self.label, "input": self.input, "output": self.output, "unit": unit or self.unit,
                "frequency_hz": self.frequency_hz.tolist(), "re": (self.H.real * scale).tolist(),
                "im": (self.H.imag * scale).tolist(), "magnitude": (np.abs(self.H) * scale).tolist(),
                "phase_deg": np.degrees(np.angle(self.H)).tolist(), "peak_hz": f, "peak_magnitude": m * scale,
                "modes_near_peak": self.modes, "trim": self.trim}


def input_of(view, ref: str) -> str:
    """``ROLE.INPUT`` (``front-left.road``) or a model input name -> the model input."""
    if ref in view.model.inputs:
        return ref
    role, dot, part = ref.rpartition(".")
    if not dot:
        raise ModelError(f"unknown input {ref!r} (give ROLE.INPUT, e.g. front-left.road)", field="input")
    return view.role(role).input(part)


def output_of(view, cm, ref: str) -> str:
    ch = ref if ref in cm.channel_names else view.channel(ref)
    if ch not in cm.channel_names:
        import difflib
        raise ModelError(f"unknown output {ref!r} (close: {difflib.get_close_matches(ch, cm.channel_names, n=3)})",
                         field="output")
    return ch


def spin_of(ct) -> dict:
    """Each tyred wheel's spin angular velocity (body axes) at the trim: its rate about its axle (the
    trim's); a body that spins with a tyre but is not the trim's wheel (a ring tyre's rim) at its rate
    in the trim state (``VehicleView.spin``)."""
    from judder.vehicle.cornering import _spin_axes
    out = ct.view.spin(ct.y)
    out.update({b: ct.trim.spin[b] * np.asarray(a, float) for b, a in _spin_axes(ct.view, ct.cm).items()})
    return out


def frf_about(ct, freqs_hz, input_ref: str = "front-left.road", output_ref: str = "steering.hands.torque",
              label: str = "") -> RollingFRF:
    """The FRF road height -> output about the trim ``ct`` (a ``CarTrim``), the rate included."""
    from judder.analysis.linear import frf
    from judder.solve.linearize import linearize
    from judder.vehicle.cornering import rate_input
    view, cm = ct.view, ct.cm
    h = input_of(view, input_ref)
    hr = rate_input(h)
    if hr not in cm.input_names:
        raise ModelError(f"input {h!r} has no rate input (not a tyre's road height)", field="input")
    out = output_of(view, cm, output_ref)
    lin = linearize(held_inputs(cm, ct.du), ct.y, inputs=[h, hr], outputs=[out], spin=spin_of(ct))
    f = np.asarray(freqs_hz, float)

    def resp(fr):
        Hk = frf(lin, fr)[:, 0, :]
        return Hk[:, 0] + 2j * np.pi * fr * Hk[:, 1], Hk[:, 0]

    H, Hh = resp(f)
    refined = None
    if len(f) > 2:      # a lightly damped peak falls between grid points: refine it
        k = int(np.argmax(np.abs(H)))
        ff = np.linspace(f[max(k - 1, 0)], f[min(k + 1, len(f) - 1)], 201)
        Hf = np.abs(resp(ff)[0])
        refined = (float(ff[int(np.argmax(Hf))]), float(Hf.max()))
    from judder.analysis.linear import modes
    fp = refined[0] if refined else float(f[int(np.argmax(np.abs(H)))])
    near = [m.to_dict() for m in modes(lin, f_min=0.7 * fp, f_max=1.3 * fp) if m.damping_ratio < 0.1]
    for m in near:
        m.pop("participation", None)
    return RollingFRF(label=label, frequency_hz=f, H=H, input=h, output=out, unit=f"{lin.output_units[0]}/m",
                      trim=ct.summary(), H_height_only=Hh, refined_peak=refined, modes=near)


def rolling_frf(speed_kmh: float, lateral_acc: float = 0.0, tire=None, overrides: dict | None = None,
                input_ref: str = "front-left.road", output_ref: str = "steering.hands.torque",
                hands: str = "fixed", freqs_hz=None, label: str | None = None, model=None) -> RollingFRF:
    """Trim (``car_trim``) and FRF (``frf_about``) in one call; ``lateral_acc`` signed, ISO (positive:
    a left turn)."""
    from judder.vehicle.cornering import car_trim, held_at_trim
    if hands not in ("fixed", "held"):
        raise ModelError(f"hands must be 'fixed' or 'held', got {hands!r}", field="hands")
    f = np.linspace(1.0, 40.0, 391) if freqs_hz is None else np.asarray(freqs_hz, float)
    ct = car_trim(speed_kmh / 3.6, lateral_acc, overrides=overrides, tire=tire, hands="fixed", path=model)
    if not ct.trim.success:
        raise ModelError(f"no steady state found at {speed_kmh:g} km/h and {lateral_acc:g} m/s^2 (largest force "
                         f"left {ct.trim.residual_force:.3g} N)", field="lateral_acc")
    if hands == "held":
        from judder.model.load import load_model
        from judder.vehicle.car import default_car_path
        base = load_model(model or default_car_path(), overrides)
        if tire is not None:
            d = base.model_dump(mode="python")
            for e in d["elements"].values():
                if e.get("type") == "tire":
                    e["tir"] = str(__import__("pathlib").Path(tire).resolve())
            from judder.model.schema import Model
            base = Model.model_validate(d)
        ct = held_at_trim(ct, base)
    name = label or (f"{speed_kmh:g} km/h, " + ("straight" if lateral_acc == 0 else f"a_y {lateral_acc:g} m/s^2")
                     + (f", {__import__('pathlib').Path(str(tire)).stem}" if tire else "")
                     + (", hands held" if hands == "held" else ""))
    return frf_about(ct, f, input_ref, output_ref, label=name)


def frf_figure(runs: list[RollingFRF], path, scale: float = 1e-3, unit: str = "N*m/mm", title: str | None = None):
    """|H| (and phase) of several runs overlaid, as paper S Figs. 9 and 10."""
    from judder.report.figures import new_figure, save_figure
    fig = new_figure((7.5, 6.0))
    ax, px = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1.3]})
    for r in runs:
        line, = ax.plot(r.frequency_hz, np.abs(r.H) * scale, label=r.label)
        f0, m0 = r.peak
        ax.plot([f0], [m0 * scale], "o", color=line.get_color(), ms=4)
        px.plot(r.frequency_hz, np.degrees(np.angle(r.H)), color=line.get_color(), lw=0.8)
    ax.set_ylabel(f"gain [{unit}]")
    ax.set_title(title or (f"{runs[0].input} -> {runs[0].output}" if runs else ""), fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, lw=0.3)
    px.set_ylabel("phase [deg]")
    px.set_xlabel("frequency [Hz]")
    px.grid(True, lw=0.3)
    return save_figure(fig, path)


def stability(speeds_kmh, lateral_acc: float = 0.0, overrides: dict | None = None, hands: str = "fixed",
              f_min: float = 2.0, f_max: float = 40.0, model=None) -> dict:
    """Modes of the steady running car against speed (a root locus): per speed the trim, the
    linearisation about the steady motion and its modes between ``f_min`` and ``f_max``; a mode with
    a negative damping ratio is flagged (shimmy: the steady state is unstable there)."""
    from judder.analysis.linear import modes
    from judder.solve.linearize import linearize
    from judder.vehicle.cornering import car_trim, held_at_trim
    rows, unstable = [], []
    cm = ys = None
    for v in speeds_kmh:
        ct = car_trim(v / 3.6, lateral_acc, overrides=overrides, path=model, cm=cm, y_static=ys)
        cm, ys = ct.cm, ct.y_static
        if hands == "held":
            from judder.model.load import load_model
            from judder.vehicle.car import default_car_path
            ct = held_at_trim(ct, load_model(model or default_car_path(), overrides))
        lin = linearize(held_inputs(ct.cm, ct.du), ct.y, inputs=[], outputs=[], spin=spin_of(ct))
        md = [m.to_dict() for m in modes(lin, f_min=f_min, f_max=f_max)]
        for m in md:
            m.pop("participation", None)
            if m["damping_ratio"] < 0:
                unstable.append({"speed_kmh": v, **m})
        rows.append({"speed_kmh": v, "trim_success": ct.trim.success, "modes": md})
    return {"speeds_kmh": list(speeds_kmh), "lateral_acc": lateral_acc, "hands": hands, "runs": rows,
            "unstable": unstable, "stable": not unstable, "crossings": crossings(rows)}


def crossings(rows: list[dict], match: float = 0.2) -> list[dict]:
    """Where a mode's damping ratio changes sign between two neighbouring speeds: the mode followed
    from speed to speed by its dominant body and direction and the nearest frequency (within
    ``match`` relative), the speed of the crossing interpolated linearly in the damping ratio.
    ``becomes``: ``unstable`` when the damping turns negative as the speed rises, else ``stable``."""
    out = []
    for a, b in zip(rows, rows[1:]):
        for mb in b["modes"]:
            cands = [m for m in a["modes"] if (m["body"], m["direction"]) == (mb["body"], mb["direction"])
                     and abs(m["frequency_hz"] / mb["frequency_hz"] - 1) < match]
            if not cands:
                continue
            ma = min(cands, key=lambda m: abs(m["frequency_hz"] - mb["frequency_hz"]))
            za, zb = ma["damping_ratio"], mb["damping_ratio"]
            if (za < 0) == (zb < 0):
                continue
            w = za / (za - zb)
            va, vb = a["speed_kmh"], b["speed_kmh"]
            out.append({"speed_kmh": float(va + w * (vb - va)), "body": mb["body"], "direction": mb["direction"],
                        "frequency_hz": float(ma["frequency_hz"] + w * (mb["frequency_hz"] - ma["frequency_hz"])),
                        "becomes": "unstable" if zb < 0 else "stable", "between_kmh": [va, vb]})
    return out


def stability_figure(st: dict, path):
    """Damping ratio against frequency of every mode at every speed, coloured by speed."""
    from judder.report.figures import new_figure, save_figure
    fig = new_figure((7.5, 5.0))
    ax = fig.subplots()
    import matplotlib.cm as mcm
    v = np.array(st["speeds_kmh"], float)
    norm = (v - v.min()) / max(np.ptp(v), 1e-9)
    for k, run in enumerate(st["runs"]):
        f = [m["frequency_hz"] for m in run["modes"]]
        z = [m["damping_ratio"] for m in run["modes"]]
        ax.plot(f, z, "o", ms=3, color=mcm.viridis(norm[k]), label=f"{run['speed_kmh']:g} km/h")
    ax.axhline(0.0, color="tab:red", lw=0.8)
    ax.set_xlabel("natural frequency [Hz]")
    ax.set_ylabel("damping ratio")
    ax.set_yscale("symlog", linthresh=0.01)
    ax.legend(fontsize=6, ncol=2)
    ax.grid(True, lw=0.3)
    ax.set_title("modes of the steady running car against speed" + ("" if st["stable"] else ": UNSTABLE modes"),
                 fontsize=9)
    return save_figure(fig, path)


def car_occupancy(speed_kmh: float = 0.0, lateral_acc: float = 0.0, overrides: dict | None = None,
                  model=None, tol: float = 0.0):
    """The occupancy of the car's system matrix by subsystem (``judder.analysis.linear.occupancy``)
    at an operating point: standing (``speed_kmh`` 0: static equilibrium of the model as it is) or
    the steady running state at that speed and lateral acceleration (``car_trim``, the model the FRFs
    use: wheel held, rack play linearised). Returns (Occupancy, LinearModel, the trim's summary)."""
    from judder.analysis.linear import occupancy
    from judder.solve.linearize import linearize
    if speed_kmh < 0:
        raise ModelError(f"the speed must not be negative, got {speed_kmh:g} km/h", field="speed")
    if speed_kmh == 0:
        if lateral_acc != 0:
            raise ModelError("a lateral acceleration needs a speed", field="lateral_acc")
        from judder.solve.statics import equilibrium
        from judder.vehicle.car import compile_car
        from judder.vehicle.view import VehicleView
        cm = compile_car(overrides, model)
        y = equilibrium(cm).y
        lin = linearize(cm, y, inputs=[], outputs=[], spin=VehicleView.of(cm).spin(y))
        summary = {"speed_kmh": 0.0, "state": "static equilibrium"}
    else:
        from judder.vehicle.cornering import car_trim
        ct = car_trim(speed_kmh / 3.6, lateral_acc, overrides=overrides, path=model)
        if not ct.trim.success:
            raise ModelError(f"no steady state found at {speed_kmh:g} km/h and {lateral_acc:g} m/s^2",
                             field="lateral_acc")
        cm = ct.cm
        lin = linearize(held_inputs(cm, ct.du), ct.y, inputs=[], outputs=[], spin=spin_of(ct))
        summary = ct.summary()
    return occupancy(lin, cm.model, tol=tol), lin, summary
