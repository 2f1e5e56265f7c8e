"""The shipped default car (``compact_car``): where it is, how to load it, its static checks.

``default_car_path()`` is the YAML file; ``load_car``/``compile_car`` read it with overrides (the same
``--set`` paths as the command line, e.g. ``{"parameters.dv5_front_spring_rate": "2.75 kgf/mm"}``).
``static_check`` finds the static equilibrium and reports wheel loads, spring forces and ride heights;
``trim`` computes the spring preloads and tyre free lengths that put the equilibrium at the design
pose (their values are written into the model file's ``parameters``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

CORNERS = ("front_left", "front_right", "rear_left", "rear_right")
G = 9.80665


def default_car_path() -> Path:
    """Path of the default car's model file."""
    return Path(__file__).resolve().parent.parent / "data" / "vehicles" / "compact_car" / "compact_car.yaml"


def load_car(overrides: dict[str, Any] | None = None, path: str | Path | None = None):
    from judder.model.load import load_model
    return load_model(path or default_car_path(), overrides)


def compile_car(overrides: dict[str, Any] | None = None, path: str | Path | None = None):
    from judder.mbs.compile import compile_model
    p = path or default_car_path()
    return compile_model(load_car(overrides, p), file=str(p))


def total_mass(model) -> float:
    return float(sum(b.mass for b in model.bodies.values()))


@dataclass
class StaticReport:
    weight_N: float
    wheel_loads_N: dict[str, float]
    spring_forces_N: dict[str, float]
    ride_height_change_mm: dict[str, float]      # wheel centre relative to the body above it, + = rebound
    body_dz_mm: float
    body_pitch_deg: float
    body_roll_deg: float
    residual_force_N: float
    success: bool
    front_share: float = field(init=False)
    load_sum_error: float = field(init=False)

    def __post_init__(self):
        s = sum(self.wheel_loads_N.values())
        self.front_share = (self.wheel_loads_N["front_left"] + self.wheel_loads_N["front_right"]) / s
        self.load_sum_error = s / self.weight_N - 1.0

    def to_dict(self) -> dict:
        return dict(self.__dict__)

    def text(self) -> str:
        lines = [f"equilibrium {'found' if self.success else 'NOT found'} (largest residual force "
                 f"{self.residual_force_N:.2g} N); weight {self.weight_N:.1f} N, wheel loads sum to "
                 f"{sum(self.wheel_loads_N.values()):.1f} N ({self.load_sum_error * 100:+.4f} %), "
                 f"front share {self.front_share * 100:.1f} %",
                 f"body: dz {self.body_dz_mm:+.2f} mm, pitch {self.body_pitch_deg:+.3f} deg, "
                 f"roll {self.body_roll_deg:+.3f} deg",
                 f"{'corner':12s} {'wheel load [N]':>15s} {'spring [N]':>11s} {'ride dz [mm]':>13s}"]
        for c in CORNERS:
            lines.append(f"{c:12s} {self.wheel_loads_N[c]:15.1f} {self.spring_forces_N[c]:11.1f} "
                         f"{self.ride_height_change_mm[c]:13.2f}")
        return "\n".join(lines)


def _outputs(cm, y):
    eo = cm.element_outputs(0.0, y)
    return {e.name: dict(zip(e.output_names, eo[e.outputs])) for e in cm.elements}


def _body_angles(cm, y, name="body"):
    from judder.mbs.rotations import quat_matrix
    o = cm.body_names.index(name) * 13
    R = np.asarray(quat_matrix(y[o + 3:o + 7]))
    # small angles: roll about x, pitch about y (positive nose down in ISO is +pitch)
    return float(np.degrees(np.arctan2(R[2, 1], R[2, 2]))), float(np.degrees(np.arcsin(-R[2, 0])))


def static_check(cm=None, overrides: dict[str, Any] | None = None) -> StaticReport:
    """Static equilibrium of the car at curb weight plus driver, and its wheel loads."""
    cm = cm or compile_car(overrides)
    st = equilibrium(cm)
    out = _outputs(cm, st.y)
    loads = {c: float(out[f"{c}.tyre"]["force"]) for c in CORNERS}
    springs = {c: float(out[f"{c}.spring"]["force"]) for c in CORNERS}
    ride = {}
    for c in CORNERS:
        w = cm.body_names.index(f"{c}.wheel") * 13
        ride[c] = float((st.y[w + 2] - cm.y0[w + 2]) * 1000)
    b = cm.body_names.index("body") * 13
    roll, pitch = _body_angles(cm, st.y)
    weight = total_mass(cm.model) * -cm.model.gravity[2]
    return StaticReport(weight_N=float(weight), wheel_loads_N=loads, spring_forces_N=springs,
                        ride_height_change_mm={c: ride[c] - (st.y[b + 2] - cm.y0[b + 2]) * 1000 for c in ride},
                        body_dz_mm=float((st.y[b + 2] - cm.y0[b + 2]) * 1000), body_pitch_deg=pitch,
                        body_roll_deg=roll, residual_force_N=float(st.residual_force), success=bool(st.success))


def trim(overrides: dict[str, Any] | None = None, iterations: int = 4) -> dict[str, float]:
    """Spring preloads and tyre free lengths (front and rear, left/right averaged) for which the
    static equilibrium is the design pose: iterate equilibrium -> forces at equilibrium -> preloads."""
    ov = dict(overrides or {})
    keys = ("front_spring_preload", "rear_spring_preload", "front_tyre_free_length", "rear_tyre_free_length")
    vals: dict[str, float] = {}
    for _ in range(iterations):
        cm = compile_car(ov)
        st = equilibrium(cm)
        out = _outputs(cm, st.y)
        p = cm.model.parameters
        cur = {k: float(np.asarray(_si(p[k]))) for k in keys}
        for axle in ("front", "rear"):
            sp = np.mean([out[f"{axle}_{s}.spring"]["force"] for s in ("left", "right")])
            tl = np.mean([out[f"{axle}_{s}.tyre"]["force"] for s in ("left", "right")])
            k_t = np.mean([cm.model.elements[f"{axle}_{s}.tyre"].stiffness for s in ("left", "right")])
            z_wc = np.mean([cm.model.bodies[f"{axle}_{s}.wheel"].com[2] for s in ("left", "right")])
            vals[f"{axle}_spring_preload"] = float(sp)
            vals[f"{axle}_tyre_free_length"] = float(z_wc + tl / k_t)
        ov.update({f"parameters.{k}": v for k, v in vals.items()})
        if all(abs(vals[k] - cur[k]) < (0.5 if "preload" in k else 2e-5) for k in keys):
            break
    return vals



def _si(v) -> float:
    """A parameter value (number or quantity string) in SI."""
    if isinstance(v, (int, float)):
        return float(v)
    from judder.units import parse_quantity
    return float(parse_quantity(v).to_base_units().magnitude)


def equilibrium(cm, y0=None, tol_force: float = 1e-3, max_iter: int = 60, du=None):
    """Static equilibrium by Gauss-Newton with minimum-norm steps (``lstsq``), from the design pose.

    Same unknowns and scaled residuals as ``judder.solve.statics.equilibrium`` (body displacements and
    rotation vectors, internal states), but a full Newton step per iteration: the car's free
    directions (position and heading on the road, wheel spin, rack inside the backlash) make the
    Jacobian singular, which ``lstsq`` handles by leaving them unchanged, and the stiff joints make
    the trust-region solver of the core crawl. Internal states that integrate a relative angle (rack
    and pinion, hands, column bearing) are not free unknowns here but follow the bodies' poses, so the
    mesh and the hands carry static loads. ``du`` offsets the model inputs (a rig's road heights)."""
    from judder.mbs.bodies import NBS
    from judder.solve.statics import StaticResult, perturb_pose
    y_ref = (cm.y0 if y0 is None else np.asarray(y0, float)).copy()
    nb = cm.nb
    nz = cm.n - NBS * nb
    for b in range(nb):
        y_ref[NBS * b + 7:NBS * b + 13] = 0.0
    bp = cm.M[1]
    mass = bp[:nb, 0]
    J = bp[:nb, 1:10].reshape(nb, 3, 3)
    W = cm.work()
    fscale = max(1.0, float(np.max(mass)) * G)

    kin = _angle_states(cm)
    free = np.array([k for k in range(nz) if NBS * nb + k not in {s for s, *_ in kin}], dtype=int)
    nz_all, nz = nz, len(free)

    def unpack(x):
        y = perturb_pose(cm, y_ref, x[:6 * nb])
        if nz:
            y[NBS * nb + free] = y_ref[NBS * nb + free] + x[6 * nb:]
        for s, bi, bj, n_i, Q0 in kin:     # angle states follow the bodies (see _angle_states)
            y[s] = y_ref[s] + _relative_angle(y, bi, bj, n_i, Q0)
        return y

    def residual(x):
        yd = cm.f(0.0, unpack(x), du, W=W)
        r = np.empty(6 * nb + nz)
        for b in range(nb):
            o = NBS * b
            r[6 * b:6 * b + 3] = mass[b] * yd[o + 7:o + 10]
            r[6 * b + 3:6 * b + 6] = J[b] @ yd[o + 10:o + 13]
        r[:6 * nb] /= fscale
        if nz:
            r[6 * nb:] = yd[NBS * nb + free]
        return r

    n = 6 * nb + nz
    x = np.zeros(n)
    r = residual(x)
    h = np.concatenate([np.full(6 * nb, 1e-7), np.full(nz, 1e-7)])
    it = 0
    for it in range(1, max_iter + 1):
        if np.abs(r[:6 * nb]).max() * fscale < tol_force and (nz == 0 or np.abs(r[6 * nb:]).max() < 1e-9):
            break
        Jac = np.empty((n, n))
        for k in range(n):
            e = np.zeros(n)
            e[k] = h[k]
            Jac[:, k] = (residual(x + e) - residual(x - e)) / (2 * h[k])
        dx = np.linalg.lstsq(Jac, -r, rcond=1e-12)[0]
        step, r0 = 1.0, float(r @ r)
        while step > 1e-4:   # backtracking keeps Newton on the far side of contact kinks
            rn = residual(x + step * dx)
            if float(rn @ rn) < r0:
                break
            step *= 0.5
        x = x + step * dx
        r = rn
    y = unpack(x)
    rf = float(max(np.abs(r[6 * b:6 * b + 3]).max() for b in range(nb)) * fscale)
    rt = float(max(np.abs(r[6 * b + 3:6 * b + 6]).max() for b in range(nb)) * fscale)
    return StaticResult(y=y, residual_force=rf, residual_torque=rt, iterations=it, success=rf < tol_force,
                        message="gauss-newton")


_ANGLE_FAMILIES = {"rack_pinion": True, "hands": False, "column_bearing": False}   # True: state is i rel. j


def _angle_states(cm):
    """(state index, body i, body j, axis in i's body axes, Q0) for the states integrating a relative
    angle about an element's frame z: the relative rotation since the design pose, projected."""
    from judder.mbs.bodies import NBS
    out = []
    R0 = {}
    for k, b in enumerate(cm.body_names):
        body = cm.model.bodies[b]
        R0[k] = body.orientation.matrix() if body.orientation is not None else np.eye(3)
    for e in cm.elements:
        if e.family not in _ANGLE_FAMILIES or e.states.stop - e.states.start != 1:
            continue
        spec = cm.model.elements[e.name]
        a = spec.orientation.matrix()[:, 2] if spec.orientation is not None else np.array([0.0, 0.0, 1.0])
        bi, bj = e.bodies
        if _ANGLE_FAMILIES[e.family]:
            bi, bj = bj, bi              # the rack_pinion's theta: pinion (i) relative to rack (j)
        Ri0 = R0.get(bi, np.eye(3))
        Rj0 = R0.get(bj, np.eye(3))
        out.append((e.states.start, bi if bi < cm.nb else -1, bj if bj < cm.nb else -1, Ri0.T @ a, Ri0.T @ Rj0))
    return out


def _relative_angle(y, bi, bj, n_i, Q0) -> float:
    from judder.mbs.rotations import quat_matrix
    Ri = quat_matrix(y[13 * bi + 3:13 * bi + 7]) if bi >= 0 else np.eye(3)
    Rj = quat_matrix(y[13 * bj + 3:13 * bj + 7]) if bj >= 0 else np.eye(3)
    D = (Ri.T @ Rj) @ Q0.T
    from scipy.spatial.transform import Rotation
    return float(Rotation.from_matrix(D).as_rotvec() @ n_i)
