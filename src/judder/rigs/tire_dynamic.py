"""Dynamic tyre rig: a wheel on a flat track (a moving belt) at constant speed, in the multibody core.

The wheel spins on a stiff revolute joint in a hub; the hub slides vertically on a translational joint
to ground and its height is held by a stiff actuator (a ``road_spring`` of 1e8 N/m following the
input ``hub_z``). The belt moves at ``-speed`` along x (so the wheel rolls forward at ``speed``
relative to it) and its lateral velocity is the input ``belt_vy``: a step of it is a slip-angle
step, ``tan(alpha) = -belt_vy / speed``. Gravity is off, so the vertical load is set by the hub
height alone (found from the file's loaded radius at ``fz``).

- ``slip_step``: alpha steps from 0 to ``alpha`` at ``t_step``; the lateral force lags with the time
  constant ``sigma_y / V`` of the transient slip model (measured by a log-linear fit of the
  normalised response between 10 % and 90 %, and by the 63.2 % crossing);
- ``vertical_sine``: hub height ``z0 + A sin(2 pi f t)``; Fz amplitude and phase against the
  measured hub motion (dynamic vertical stiffness, damping phase);
- ``cleat``: a cleat on the track runs under the held wheel; contact and spindle forces.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from judder.model.schema import Model
from judder.tire import brst, load_tir
from judder.tire.brush_file import is_brush_file, load_brush
from judder.tire.mf import evaluate, relaxation_lengths

ACT_K = 1e8          # hub actuator stiffness [N/m]: 40 um under a 4 kN load
ACT_C = 2e4          # its damping: hub mode (~500 Hz) damped, < 1 deg phase at 10 Hz
HUB_MASS = 1.0
# a brush-ring file holds no wheel data: the rim of the rig (kg, Ixx, Iyy kg m^2), a 15" steel wheel
# and hub; a ring tyre's belt (the file's ring block) is added on it
BRUSH_RIM = (10.0, 0.25, 0.40)


def rig_model(tir: str | Path, *, speed: float, fz: float, hub_z=None, belt_vy=None,
              slip: str = "transient", mass: float | None = None, hub: str = "position",
              bearing: str = "revolute", drive_torque: float = 0.0, road: dict | None = None,
              spin_axis=(0.0, 1.0, 0.0), gravity: bool = False, tire: dict | None = None,
              ring: bool = False) -> tuple[Model, dict]:
    """The rig as a Model and its operating point (z0, Re, omega0, params).

    ``hub_z``/``belt_vy``: signal dicts for the inputs (default constant 0). ``hub``: ``position``
    (stiff actuator, Fz set by the height) or ``load`` (the hub slides freely, a constant force
    ``fz`` pushes it down). ``bearing``: ``revolute`` or ``fixed`` (a locked wheel).
    ``drive_torque`` acts on the wheel against the hub. ``road`` replaces the flat belt (its
    ``velocity`` defaults to the belt's); ``tire`` adds fields to the tyre element. ``ring``: a
    rigid-ring tyre (judder.tire.ring): the belt a body of its own (the file's BELT_*, taken off the
    wheel's mass) on the wheel through a ``tire_ring`` sidewall, the contact on the belt."""
    brush = is_brush_file(tir)
    if brush:
        B = load_brush(tir)
        P = B
        op = brst.evaluate(B, fz=max(fz, 1.0), vx=max(speed, 1.0))     # Rl, Re: no speed law
        m = mass if mass is not None else BRUSH_RIM[0] + (B.ring["mass"] if B.ring and ring else 0.0)
        iyy = BRUSH_RIM[2] + (B.ring["inertia"][1] if B.ring and ring else 0.0)
        ixx = BRUSH_RIM[1] + (B.ring["inertia"][0] if B.ring and ring else 0.0)
    else:
        P = load_tir(tir)
        op = evaluate(P, fz=max(fz, 1.0), vx=speed)
        m = mass if mass is not None else (P["MASS"] if P["MASS"] > 0 else 10.0)
        iyy = P["IYY"] if P["IYY"] > 0 else 0.5 * m * P["UNLOADED_RADIUS"] ** 2
        ixx = P["IXX"] if P["IXX"] > 0 else 0.6 * iyy
    z0 = float(op["Rl"])
    re = float(op["Re"])
    w0 = speed / re if bearing == "revolute" else 0.0
    from judder.elements.tire_mf import side_of
    try:        # spin about the tyre's own axis (a toed or cambered wheel)
        a_left = side_of((tire or {}).get("spin_axis", spin_axis), (1.0, 0.0, 0.0))[0]
    except ValueError:      # left for the element's pack to report
        a_left = np.array([0.0, 1.0, 0.0])
    inputs = {"hub_z": {"dimension": "length", "signal": hub_z or {"type": "constant", "value": 0.0}},
              "belt_vy": {"dimension": "velocity", "signal": belt_vy or {"type": "constant", "value": 0.0}}}
    rd = {"type": "flat", "velocity": [-speed, 0, 0], "velocity_inputs": [None, "belt_vy"]}
    rd.update(road or {})
    elements = {
        "slide": {"type": "joint", "kind": "translational", "i": "ground", "j": "hub",
                  "position": [0, 0, z0], "orientation": {"z_axis": [0, 0, 1]}},
        "bearing": {"type": "joint", "kind": bearing, "i": "hub", "j": "wheel",
                    "position": [0, 0, z0], "orientation": {"z_axis": list(a_left)}},
        "tire": ({"type": "tire_brush", "wheel": "wheel", "file": str(tir)} if brush else
                 {"type": "tire", "wheel": "wheel", "tir": str(tir), "slip": slip})
        | {"center": [0, 0, z0], "spin_axis": list(spin_axis), "road": rd, **(tire or {})}}
    if brush:   # the tread is 20x stiffer than the MF's relaxation spring: the rig's joints must not yield
        for name in ("slide", "bearing"):
            elements[name].update(stiffness=1e10, rot_stiffness=1e9, damping=1e4, rot_damping=1e3)
    if hub == "position":
        elements["actuator"] = {"type": "road_spring", "body": "hub", "point": [0, 0, z0],
                                "stiffness": ACT_K, "damping": ACT_C, "free_length": z0 - fz / ACT_K,
                                "input": "hub_z", "lift_off": False}
    elif fz:
        elements["load"] = {"type": "force", "body": "hub", "point": [0, 0, z0], "direction": [0, 0, -1],
                            "value": fz}
    if drive_torque:
        elements["drive"] = {"type": "torque", "body": "wheel", "direction": [0, 1, 0], "value": drive_torque,
                             "reaction": "hub"}
    bodies = {"hub": {"mass": HUB_MASS, "inertia": [0.01, 0.01, 0.01], "com": [0, 0, z0]},
              "wheel": {"mass": m, "inertia": [ixx, iyy, ixx], "com": [0, 0, z0],
                        "angular_velocity": list(w0 * a_left)}}
    if ring:
        _add_ring(tir, bodies, elements, z0, w0 * a_left, spin_axis, tire)
    model = Model.model_validate({
        "name": "tire_dynamic_rig", "gravity": [0, 0, -9.80665 if gravity else 0.0],
        "bodies": bodies,
        "inputs": inputs, "elements": elements,
        "sensors": {"tire": {"type": "element", "element": "tire"},
                    "hub": {"type": "marker", "body": "hub", "point": [0, 0, z0], "quantities": ["pos"]}},
    })
    return model, {"z0": z0, "Re": re, "omega0": w0, "params": P}


def _add_ring(tir, bodies, elements, z0, w_spin, spin_axis, tire) -> None:
    """The belt of a rigid-ring tyre (in place): its mass and inertia off the wheel's, the sidewall
    between wheel and belt, the contact moved onto the belt with the residual stiffnesses."""
    from judder.errors import ModelError
    from judder.tire.ring import ring_from_spec
    r = ring_from_spec(str(tir), (tire or {}).get("parameters"))
    w = bodies["wheel"]
    rest = [w["mass"] - r.mass] + [a - b for a, b in zip(w["inertia"], r.inertia)]
    if min(rest) <= 0:
        raise ModelError(f"the tyre's MASS/IXX/IYY ({w['mass']} kg, {w['inertia']}) are not above the belt's "
                         f"({r.mass} kg, {list(r.inertia)}): no rim left for a ring tyre", file=str(tir), field="MASS")
    # the file's IXX - BELT_IXX may leave no body (book file: 0.051 < 0.136 / 2 kg m^2); the rim's
    # tilts are held by the bearing, so its diametral moment is raised to half its polar one there
    ix = max(rest[1], 0.5 * rest[2])
    w["mass"], w["inertia"] = rest[0], [ix, rest[2], ix]
    bodies["belt"] = {"mass": r.mass, "inertia": list(r.inertia), "com": [0, 0, z0], "angular_velocity": list(w_spin)}
    axis = elements["tire"]["spin_axis"]
    elements["sidewall"] = {"type": "tire_ring", "i": "wheel", "j": "belt", "tir": str(tir), "center": [0, 0, z0],
                            "spin_axis": axis, "belt_inertia": "as_declared",
                            "parameters": (tire or {}).get("parameters", {})}
    elements["tire"].update(wheel="belt", ring_residual=True)


def _settle(cm):
    """Start from the steady rolling pose (joints and actuator at rest, slip states converged)."""
    from judder.solve.statics import equilibrium
    return equilibrium(cm, keep_velocity=True).y


def slip_step(tir, *, speed: float = 20.0, fz: float = 4000.0, alpha: float = math.radians(1.0),
              t_step: float = 0.02, n_tau: float = 8.0, step: float = 1e-4, ring: bool = False,
              tire: dict | None = None) -> dict:
    """Slip-angle step on the rig; returns the measured and expected lag and the Result."""
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import simulate
    sx, sy = relaxation(tir, fz)
    tau_exp = sy / speed
    vy = -speed * math.tan(alpha)
    model, op = rig_model(tir, speed=speed, fz=fz, ring=ring, tire=tire,
                          belt_vy={"type": "step", "time": t_step, "before": 0.0, "after": vy})
    cm = compile_model(model)
    t_end = t_step + n_tau * tau_exp
    res = simulate(cm, t_end=t_end, step=step, output_rate=min(1.0 / step, 20000.0), y0=_settle(cm))
    t, fy = res.t, res["tire.Fy"]
    tau_fit, tau63 = lag_time_constant(t, fy, t_step)
    return {"test": "slip-step", "speed": speed, "fz": fz, "alpha": alpha, "sigma_y": sy, "sigma_x": sx,
            "tau_expected": tau_exp, "tau_fit": tau_fit, "tau_63": tau63,
            "fy_before": float(fy[t <= t_step][-1]), "fy_after": float(fy[-1]),
            "fz_mean": float(np.mean(res["tire.Fz"])), "result": res}


def relaxation(tir, fz: float) -> tuple[float, float]:
    """The relaxation lengths (sigma_x, sigma_y) [m] the file implies at ``fz``: the MF's
    (``relaxation_lengths``), or for a brush tyre on a rigid ring the half patch length ``a``, the
    brush's ``F_ss / (dF/ds)`` at the start of a step (Pacejka ch. 7: its response is not
    exponential, ``F/F_ss = s/a - s^2/(4 a^2)`` for ``s < 2a`` in adhesion)."""
    if is_brush_file(tir):
        r = brst.evaluate(load_brush(tir), fz=max(fz, 1.0))
        return float(r["half_length"]), float(r["half_length"])
    return relaxation_lengths(load_tir(tir).p, fz, 0.0, 0.0)


def lag_time_constant(t, x, t0) -> tuple[float, float]:
    """Time constant of a first-order step response starting at t0: (log-linear fit over 10-90 %,
    the 63.2 % crossing)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    x0 = x[t <= t0][-1]
    r = (x - x0) / (x[-1] - x0)
    sel = (t > t0) & (r > 0.1) & (r < 0.9)
    slope = np.polyfit(t[sel] - t0, np.log(1.0 - r[sel]), 1)[0]
    k = np.flatnonzero((t > t0) & (r >= 1.0 - math.exp(-1.0)))[0]
    t63 = t[k - 1] + (t[k] - t[k - 1]) * (1.0 - math.exp(-1.0) - r[k - 1]) / (r[k] - r[k - 1])
    return float(-1.0 / slope), float(t63 - t0)


def _fit_sine(t, x, f):
    """Amplitude and phase of the f-component of x (least squares with an offset)."""
    w = 2 * math.pi * f
    A = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    a, b, _ = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(math.hypot(a, b)), float(math.atan2(b, a))


def vertical_sine(tir, *, speed: float = 20.0, fz: float = 4000.0, amplitude: float = 0.002,
                  frequency: float = 10.0, periods: int = 4, step: float = 1e-4, ring: bool = False,
                  tire: dict | None = None) -> dict:
    """Sine of the hub height on the rig: Fz amplitude/phase against the hub motion."""
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import simulate
    model, op = rig_model(tir, speed=speed, fz=fz, ring=ring, tire=tire,
                          hub_z={"type": "sine", "amplitude": amplitude, "frequency": frequency})
    cm = compile_model(model)
    t_end = (periods + 1) / frequency
    res = simulate(cm, t_end=t_end, step=step, output_rate=min(1.0 / step, 20000.0), y0=_settle(cm))
    sel = res.t >= 1.0 / frequency            # skip the first period (start transient)
    t = res.t[sel]
    az, pz = _fit_sine(t, res["hub.pos_z"][sel], frequency)
    af, pf = _fit_sine(t, res["tire.Fz"][sel], frequency)
    # the load falls as the hub rises: Fz leads -z by the damping phase
    phase = (pf - (pz + math.pi) + math.pi) % (2 * math.pi) - math.pi
    P = op["params"]
    c = P.spec.vertical.damping if is_brush_file(tir) else P["VERTICAL_DAMPING"]
    w = 2 * math.pi * frequency
    kz = _vertical_slope(P, op["z0"], 1e-5)
    return {"test": "vertical-sine", "speed": speed, "fz": fz, "frequency": frequency,
            "hub_amplitude": az, "fz_amplitude": af, "dynamic_stiffness": af / az, "phase": phase,
            "lag_time": phase / w, "stiffness_expected": kz, "damping": c,
            "dynamic_stiffness_expected": math.hypot(kz, c * w), "phase_expected": math.atan2(c * w, kz),
            "fz_mean": float(np.mean(res["tire.Fz"][sel])), "result": res}


def _vertical_slope(P, rl, h):
    """dFz/drho of the element's elastic load at the loaded radius rl (finite difference; a brush
    file: its vertical law's slope ``C_z + 2 C_z2 rho``)."""
    if hasattr(P, "bp"):
        return float(P.bp[brst.CZ] + 2.0 * P.bp[brst.CZ2] * (P.bp[brst.R0] - rl))
    from judder.elements.tire_mf import vertical_force
    p = P.p
    dpi = (P["INFLPRES"] - P["NOMPRES"]) / P["NOMPRES"]
    rw = P["UNLOADED_RADIUS"] * P["Q_RE0"]

    def fz(r):
        return vertical_force(p, rw - r, 0.0, r, rw, 0.0, 0.0, dpi, 0.0)
    return (fz(rl - h) - fz(rl + h)) / (2 * h)


def cleat(tir, *, speed: float = 10.0, fz: float = 4000.0, height: float = 0.01, length: float = 0.02,
          flank: float = 0.1, lead: float = 0.3, after: float = 1.0, step: float = 1e-4,
          ring: bool = False, tire: dict | None = None) -> dict:
    """A cleat (``height`` x ``length`` at mid height) on the moving track reaches the wheel, whose
    hub is held (a fixed axle, as on a cleat drum): the contact and spindle forces against time.

    The tyre has a single contact point, so ``flank`` stands in for envelopment: the cleat's edges
    ramp over about the contact length (default 0.1 m; docs/tyres.md). A point follower with the
    hub held would see ``kz * height``; the flanks, the wheel's and (``ring``) the belt's dynamics
    filter it. Returns peaks of the rises over the rolling values and the Result."""
    from judder.mbs.compile import compile_model
    from judder.solve.simulate import simulate
    if not (height > 0 and length > 0 and flank > 0 and speed > 0):
        raise ValueError("cleat height, length, flank and speed must be positive")
    road = {"type": "obstacles", "obstacles": [{"kind": "cleat", "position": lead, "height": height,
                                                "length": length, "flank": flank}]}
    model, op = rig_model(tir, speed=speed, fz=fz, ring=ring, road=road, tire=tire)
    d = model.model_dump()
    d["sensors"]["actuator"] = {"type": "element", "element": "actuator"}
    d["sensors"]["slide"] = {"type": "element", "element": "slide"}
    cm = compile_model(Model.model_validate(d))
    t_end = (lead + length + 2 * flank + after) / speed
    res = simulate(cm, t_end=t_end, step=step, output_rate=min(1.0 / step, 20000.0), y0=_settle(cm))
    t = res.t
    t_hit = (lead - flank) / speed                # the leading flank reaches the contact point
    before = t < t_hit
    fz_c, fx_c = res["tire.Fz"], res["tire.Fx"]
    fz_s, fx_s = res["actuator.force"], res["slide.fx"]
    kz = _vertical_slope(op["params"], op["z0"], 1e-5)

    def rise(x):
        x0 = float(np.mean(x[before]))
        return x0, float(np.max(x - x0)), float(np.min(x - x0))
    fz0, dfz_max, dfz_min = rise(fz_c)
    fx0, dfx_max, dfx_min = rise(fx_c)
    _, dfs_max, dfs_min = rise(fz_s)
    _, dxs_max, dxs_min = rise(fx_s)
    tail = t > t_end - 0.2 * after / speed
    return {"test": "cleat", "speed": speed, "fz": fz, "height": height, "length": length, "flank": flank,
            "ring": ring, "fz_rolling": fz0, "fx_rolling": fx0, "point_follower_rise": kz * height,
            "contact_fz_rise": dfz_max, "contact_fz_drop": dfz_min, "contact_fx_range": [dfx_min, dfx_max],
            "spindle_fz_range": [dfs_min, dfs_max], "spindle_fx_range": [dxs_min, dxs_max],
            "fz_after": float(np.mean(fz_c[tail])), "result": res}


def run(tir, test: str, **kw) -> dict:
    """``judder tire rig`` back end: ``test`` is ``slip-step``, ``vertical-sine`` or ``cleat``."""
    fn = {"slip-step": slip_step, "vertical-sine": vertical_sine, "cleat": cleat}.get(test)
    if fn is None:
        raise ValueError(f"unknown rig test {test!r}; one of slip-step, vertical-sine, cleat")
    return fn(tir, **kw)


def tread_profile(res, k: int = -1) -> dict:
    """The brush tyre's per-element view at output sample ``k`` of a rig run whose ``tire`` element
    had ``node_outputs``: ``brst.PROF_NAMES`` arrays of shape (rows, elements), as ``brst.profile``
    gives them for the steady state (so ``brst.plot_profile`` draws either)."""
    names = [c for c in res.channels if c.startswith("tire.r") and c.endswith("_x") and "_n" in c
             and c.count("_") == 2]
    if not names:
        raise ValueError("the run's tyre has no node outputs (a brush tyre with node_outputs: true)")
    rows = 1 + max(int(c.split("_")[0][len("tire.r"):]) for c in names)
    nx = 1 + max(int(c.split("_")[1][1:]) for c in names)
    return {q: np.array([[res[f"tire.r{j}_n{i}_{q}"][k] for i in range(nx)] for j in range(rows)])
            for q in brst.PROF_NAMES}
