"""The judder braking maneuver (paper J §3): straight-line braking from 180 to 70 km/h at 0.2 g with
brake torque variation on the front discs.

A sampled-data deceleration controller (100 Hz, as a brake ECU) sets the total mean brake torque:
feed-forward ``m a r`` plus a PI correction on the speed error against ``v_ref(t) = v0 - a t``; the
disc brakes share it through their ``scale`` (paper J: 80 % front, 20 % rear). Order-based BTV
``dM sin(n theta + phase)`` acts on the front brakes, left and right in antiphase, with ``dM`` a
fraction of the nominal front-wheel mean torque (paper J: 13.7 of 140 kgf m).

The run starts from static equilibrium at rest, sets every body to the initial speed and the
wheels to free rolling, then runs a pre-roll (brake torque ramped in, suspension settled) that is
not part of the result: the recorded run starts at 180 km/h with the brakes already applied.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from judder.errors import ModelError
from judder.mbs.compile import CompiledModel, compile_model
from judder.mbs.rotations import quat_matrix
from judder.model.schema import Model

G = 9.80665
KMH = 1 / 3.6


@dataclass
class JudderBraking:
    v_start_kmh: float = 180.0
    v_end_kmh: float = 70.0
    deceleration_g: float = 0.2
    front_share: float = 0.8                  # of the total brake torque (paper J)
    btv_orders: tuple[int, ...] = (1,)
    btv_ratio: float = 13.7 / 140.0           # dM / M0 (paper J: 13.7 and 140 kgf m)
    btv_phase_deg: dict = field(default_factory=lambda: {"left": 0.0, "right": 180.0})
    btv_axle: str = "front"
    step: float = 5e-4
    output_rate: float = 1000.0
    control_dt: float = 0.01
    pre_roll: float = 1.0
    ramp: float = 0.5                         # brake torque ramp-in during the pre-roll
    chassis: str = "body"
    brake_input: str = "brake_demand"
    speed_gain: float = 2.0                   # 1/s: speed error corrected in about 0.5 s
    integral_gain: float = 1.0                # 1/s^2

    @property
    def duration(self) -> float:
        return (self.v_start_kmh - self.v_end_kmh) * KMH / (self.deceleration_g * G)


def _brakes(model: Model) -> list[str]:
    return [n for n, e in model.elements.items() if e.type == "disc_brake"]


def _side(name: str) -> str:
    low = name.lower()
    return "left" if "left" in low or low.endswith("_l") or "_fl" in low or "_rl" in low else "right"


def prepare_model(model: Model, m: JudderBraking, mean_front_torque: float) -> Model:
    """The car with one brake-demand input shared by its disc brakes and BTV on one axle."""
    brakes = _brakes(model)
    if not brakes:
        raise ModelError("the judder maneuver needs disc brakes (elements of type disc_brake)")
    if m.chassis not in model.bodies:
        raise ModelError(f"no chassis body {m.chassis!r}", field="bodies")
    d = model.model_dump(mode="python")
    d["inputs"][m.brake_input] = {"dimension": "torque", "signal": {"type": "constant", "value": 0.0}}
    front = [b for b in brakes if "front" in b.lower()]
    rear = [b for b in brakes if b not in front]
    if not front:
        raise ModelError("cannot tell the front brakes: their names must contain 'front'")
    for b in brakes:
        e = d["elements"][b]
        e["input"] = m.brake_input
        e["scale"] = (m.front_share / len(front)) if b in front else ((1 - m.front_share) / max(len(rear), 1))
        e["value"] = 0.0
        on_axle = (b in front) == (m.btv_axle == "front")
        phase = math.radians(m.btv_phase_deg[_side(b)])
        e["btv"] = ([{"order": n, "amplitude": m.btv_ratio * mean_front_torque, "phase": phase}
                     for n in m.btv_orders] if on_axle else [])
        e["btv_mode"] = "order"
    return Model.model_validate(d)


def nominal_front_torque(model: Model, m: JudderBraking, radius: float = 0.3) -> float:
    """Mean brake torque of one front wheel for the maneuver's deceleration, ``m a r share / 2``
    (the BTV amplitude is a fraction of it; r a nominal rolling radius)."""
    mass = sum(b.mass for b in model.bodies.values())
    return mass * m.deceleration_g * G * radius * m.front_share / 2


def total_mass(cm: CompiledModel) -> float:
    return float(cm.M[1][:cm.nb, 0].sum())


def rolling_start(cm: CompiledModel, y_static: np.ndarray, v0: float) -> np.ndarray:
    """Every body at ``v0`` forward, every tyred wheel spinning at free rolling (v0 / Re)."""
    y = y_static.copy()
    for b in range(cm.nb):
        y[13 * b + 7:13 * b + 10] = (v0, 0.0, 0.0)
        y[13 * b + 10:13 * b + 13] = 0.0
    eo = cm.element_outputs(0.0, y_static)
    for e in cm.elements:
        spec = cm.model.elements[e.name]
        if spec.type not in ("tire",):
            continue
        b = e.bodies[1]
        a = np.asarray(spec.spin_axis, float)
        fwd = np.asarray(spec.forward, float)
        if np.cross(fwd, a)[2] < 0:           # turn the axis to point left of forward
            a = -a
        re = float(eo[e.outputs][e.output_names.index("Re")]) if "Re" in e.output_names else 0.3
        wg = v0 / re * a / np.linalg.norm(a)
        R = quat_matrix(y[13 * b + 3:13 * b + 7])
        y[13 * b + 10:13 * b + 13] = R.T @ wg
    return y


class DecelerationController:
    """Total mean brake torque for a constant deceleration: feed-forward plus PI on speed error."""

    def __init__(self, m: JudderBraking, mass: float, radius: float, chassis_index: int, v0: float,
                 t_start: float = 0.0, ramp: float = 0.0, min_torque: float = 0.0):
        self.dt = m.control_dt
        self.m, self.mass, self.r = m, mass, radius
        self.b = chassis_index
        self.v0, self.t0, self.ramp = v0, t_start, ramp
        self.a = m.deceleration_g * G
        self.integral = 0.0
        # floor on the total torque: the front discs' mean torque stays above their BTV amplitude,
        # so the brake never releases and re-engages every wheel turn while the torque ramps in
        self.min_torque = min_torque
        self.log: list[tuple[float, float, float]] = []

    def v_ref(self, t: float) -> float:
        tau = t - self.t0
        if self.ramp > 0 and tau < self.ramp:       # deceleration ramped in
            return self.v0 - 0.5 * self.a * tau * tau / self.ramp
        return self.v0 - self.a * (tau - 0.5 * self.ramp)

    def __call__(self, t, y, cm):
        v = float(y[13 * self.b + 7])
        tau = t - self.t0
        a_ref = self.a * min(1.0, tau / self.ramp) if self.ramp > 0 else self.a
        err = v - self.v_ref(t)
        self.integral += err * self.dt
        k = self.mass * self.r
        torque = k * (a_ref + self.m.speed_gain * err + self.m.integral_gain * self.integral)
        self.log.append((t, v, torque))
        return {self.m.brake_input: max(self.min_torque, torque)}


def run(model: Model | None = None, maneuver: JudderBraking | None = None, progress: bool | None = None,
        overrides: dict | None = None, statics_start: np.ndarray | None = None):
    """Run the maneuver on ``model`` (default: the shipped car) and return its Result.

    ``statics_start``: a state of the same model layout (e.g. the nominal car's equilibrium, see
    ``nominal_equilibrium``) that static equilibrium starts from by Gauss-Newton alone; when that
    does not converge the equilibrium is found from the model's own start as usual.
    ``metadata["setup_timings"]`` gives the wall seconds of each set-up stage (load, compile,
    statics, pre-roll, ...) so a study can tell set-up from the recorded simulation;
    ``metadata["statics"]`` says how statics started and what it did."""
    from judder.solve.simulate import simulate
    from judder.solve.statics import equilibrium
    lap = _Laps()
    m = maneuver or JudderBraking()
    if model is None:
        from judder.model.load import load_model
        from judder.vehicle.car import default_car_path
        model = load_model(default_car_path(), overrides)
    lap("load_s")
    a = m.deceleration_g * G
    v0 = m.v_start_kmh * KMH
    radius = 0.3
    mean_front = nominal_front_torque(model, m, radius)
    prepared = prepare_model(model, m, mean_front)
    lap("prepare_s")
    cm = compile_model(prepared)
    lap("compile_s")
    st, how = None, "model start"
    if statics_start is not None and len(statics_start) == cm.n:
        st = equilibrium(cm, y0=statics_start, relax=False)
        how = "given start"
        if not st.success:
            st, how = None, "model start (Gauss-Newton from the given start did not converge)"
    st = st or equilibrium(cm)
    lap("statics_s")
    chassis = cm.body_names.index(m.chassis)
    # pre-roll from a slightly higher speed so the recorded run starts at v0
    v_pre = v0 + a * (m.pre_roll - 0.5 * m.ramp)
    y = rolling_start(cm, st.y, v_pre)
    radius = _mean_rolling_radius(cm, st.y) or radius
    floor = 1.5 * m.btv_ratio * mean_front / (m.front_share / 2)    # see DecelerationController
    ctrl = DecelerationController(m, total_mass(cm), radius, chassis, v_pre, t_start=-m.pre_roll, ramp=m.ramp,
                                  min_torque=floor)
    lap("rolling_start_s")
    pre = simulate(cm, t0=-m.pre_roll, t_end=0.0, step=m.step, output_rate=m.output_rate, y0=y,
                   controller=ctrl, progress=False)
    lap("pre_roll_s")
    y0 = np.asarray(pre.metadata["final_state"])
    res = simulate(cm, t0=0.0, t_end=m.duration, step=m.step, output_rate=m.output_rate, y0=y0,
                   controller=ctrl, progress=progress,
                   metadata={"maneuver": {"name": "judder_braking", **asdict(m)},
                             "statics_residual_force_N": st.residual_force,
                             "statics": {"start": how, "message": st.message, "success": bool(st.success)},
                             "pre_roll_wall_s": pre.metadata["wall_time_s"]})
    lap("recorded_s")
    res.metadata["setup_timings"] = lap.laps
    return res, cm


class _Laps:
    """Wall seconds between successive calls, by name, and this process's CPU seconds (``cpu.``
    names; unlike wall time they hardly depend on what else runs on a shared machine)."""

    def __init__(self):
        self.laps: dict[str, float] = {}
        self._t, self._c = time.perf_counter(), time.process_time()

    def __call__(self, name: str) -> None:
        t, c = time.perf_counter(), time.process_time()
        self.laps[name] = t - self._t
        self.laps[f"cpu.{name}"] = c - self._c
        self._t, self._c = t, c


def _mean_rolling_radius(cm: CompiledModel, y) -> float | None:
    eo = cm.element_outputs(0.0, y)
    rs = [float(eo[e.outputs][e.output_names.index("Re")]) for e in cm.elements
          if cm.model.elements[e.name].type == "tire" and "Re" in e.output_names]
    return float(np.mean(rs)) if rs else None


RESPONSES = {"rms_steering_wheel": "steering.steering_wheel_rim.acc_lat",
             "rms_tie_rod": "front_left.tie_rod_outer.acc_lat",
             "rms_rack_housing": "steering.rack_housing.acc_lat"}


def prepared_car_model(m: JudderBraking, overrides: dict | None = None) -> Model:
    """The shipped car (with ``overrides``) prepared for ``m``, as ``run`` prepares it."""
    from judder.model.load import load_model
    from judder.vehicle.car import default_car_path
    model = load_model(default_car_path(), overrides)
    return prepare_model(model, m, nominal_front_torque(model, m))


def _prepared_car(m: JudderBraking, overrides: dict | None = None) -> CompiledModel:
    return compile_model(prepared_car_model(m, overrides))


_NOMINAL: dict = {}     # per process: the nominal car's equilibrium, by what determines it


def nominal_equilibrium(m: JudderBraking) -> tuple[list[str], np.ndarray]:
    """State names and static equilibrium of the shipped car without overrides, prepared for ``m``
    (found from the model's own start, relaxation and Gauss-Newton; kept for the process)."""
    from judder.solve.statics import equilibrium
    from judder.vehicle.car import default_car_path
    path = default_car_path()
    key = (str(path), path.stat().st_mtime_ns,
           tuple((k, repr(v)) for k, v in sorted(asdict(m).items()) if k != "v_end_kmh"))
    if key not in _NOMINAL:
        cm = _prepared_car(m)
        _NOMINAL.clear()
        _NOMINAL[key] = (list(cm.state_names), equilibrium(cm).y)
    return _NOMINAL[key]


def study_evaluator(params: dict[str, float], v_end_kmh: float = 70.0, statics: str = "nominal") -> dict:
    """Design-of-experiments evaluator (``judder study``): the default car with ``params`` as
    overrides (dotted paths, SI values, e.g. ``parameters.dv1_gbush_hardness``), the judder maneuver,
    and the RMS (mean removed) of the path sensors in m/s^2. ``_info`` (not a response): seconds of
    set-up (everything but the recorded simulation loop), of that loop, and of each set-up stage.

    ``statics``: ``"nominal"`` (default) settles each design point by Gauss-Newton from the nominal
    car's equilibrium, so every point starts with the same free coordinates (disc and wheel angles,
    the car's place on the road, the tyres' contact deflections) and the points differ only by their
    factors, whatever run a worker did before; ``"cold"`` finds each point's equilibrium from the
    model's own start (pseudo-transient relaxation first, about 30 times slower)."""
    from judder.analysis.signals import rms_of
    if statics not in ("nominal", "cold"):
        raise ModelError(f"statics must be 'nominal' or 'cold', got {statics!r}", field="evaluator_options.statics")
    t0, c0 = time.perf_counter(), time.process_time()
    m = JudderBraking(v_end_kmh=v_end_kmh)
    start, extra = None, {}
    if statics == "nominal":
        fresh = not _NOMINAL
        names, start = nominal_equilibrium(m)
        if fresh:
            extra["nominal_statics_s"] = time.perf_counter() - t0
    res, cm = run(maneuver=m, progress=False, overrides=dict(params), statics_start=start)
    if start is not None and list(cm.state_names) != names:
        res, cm = run(maneuver=m, progress=False, overrides=dict(params))   # another layout: own start
    out: dict = {k: rms_of(res, ch, detrend="constant") for k, ch in RESPONSES.items()}
    total = time.perf_counter() - t0
    loop = float(res.metadata["stats"]["loop_wall_s"])
    out["_info"] = {"setup_s": total - loop, "loop_s": loop, "simulated_s": float(res.t[-1] - res.t[0]),
                    "cpu_s": time.process_time() - c0,
                    "statics_start": res.metadata["statics"]["start"].replace("given start", "nominal equilibrium"),
                    **extra, **{f"stage.{k}": v for k, v in res.metadata["setup_timings"].items()}}
    return out


def _warm_up() -> None:
    """A study worker's start: everything a run compiles or loads once per process, done before the
    first run is timed: Numba's cached right-hand side and solver loop (a 1 ms simulation of the
    default car), the uncached JIT helpers that statics and the rolling start call from Python, the
    signal-analysis imports of the responses and the nominal car's equilibrium that design points
    start their statics from. Costs no more than the first run would pay."""
    import judder.analysis.signals  # noqa: F401  (scipy.signal)
    from judder.solve.simulate import simulate
    from judder.solve.statics import perturb_pose
    m = JudderBraking()
    cm = _prepared_car(m)
    perturb_pose(cm, cm.y0, np.zeros(6 * cm.nb))
    nominal_equilibrium(m)
    rolling_start(cm, cm.y0, 1.0)
    simulate(cm, t0=0.0, t_end=1.0 / m.output_rate, step=m.step, output_rate=m.output_rate, progress=False)


study_evaluator.warm_up = _warm_up
