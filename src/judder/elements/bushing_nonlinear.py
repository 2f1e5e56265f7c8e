"""Nonlinear 6-DOF bushing: per-direction static curve, Bouc-Wen hysteresis, dynamic stiffness K(s).

Same geometry as the linear ``bushing`` (deflection ``x = [dx; theta]`` in the bushing frame on i,
force on j ``-g``, torques by the SO(3) tangent map; reused from ``judder.elements.bushing``), but the
directions are uncoupled and each direction ``d`` (x y z rx ry rz) has the generalised force

    g_d = k_d x + c_d x' - preload_d                       (linear part, as the linear bushing)
        + f_d(x)                                           (``curve``: PCHIP spline, paper J static test)
        + alpha k_bw x + (1 - alpha) k_bw z                (``bouc_wen``, paper J Eq. 2)
        + K(s) x,  K(s) = (a0 + a1 s) / (b0 + b1 s)        (``dynamic``, paper J Eq. 7)

all optional and summed. Bouc-Wen (Eq. 3): ``z' = A x' - beta |x'| |z|^(n-1) z - gamma x' |z|^n``, one
state per direction; ``|z|^(n-1) z`` is evaluated as ``sign(z) |z|^n`` so it stays finite at z = 0 for
any n > 0. ``beta``/``gamma`` are in SI (1/m^n, or 1/rad^n for rotations); z saturates at
``z_u = (A / (beta + gamma))^(1/n)``. Accepted: A > 0, beta > 0, |gamma| <= beta (bounded z for any
input, Ikhouane et al. 2007). Tested for n in [1, 3]; 0 < n < 1 is allowed but z' is not Lipschitz at
z = 0 (the Newton iteration of implicit steps may need smaller steps there).

Dynamic stiffness realisation (one state v per direction): with ``K0 = a0/b0``, ``C = a1/b0``,
``tau = b1/b0``, ``tau v' + v = x`` and ``g = K0 v + C v'``. Then ``V = X/(1 + tau s)`` and
``G = (K0 + C s) V = K(s) X`` exactly; v is the deflection low-passed at 1/tau, same units as x.
Equivalently a spring ``C/tau`` in parallel with a Maxwell branch (spring ``K0 - C/tau``, dashpot).
Needs b0 > 0, b1 > 0 (stable pole); passive (loss angle >= 0) when a1/b1 >= a0/b0.

``hardness``/``reference_hardness`` (Shore A) scale every stiffness and damping (k, c, curve forces,
k_bw, a0, a1) by Gent's ``E(S)/E(S_ref)`` (``judder.materials``); preloads are not scaled. ``angle``
rotates the bushing frame about its own ``angle_axis`` after ``orientation`` (the G-bush mounting
angle, paper J DV2). Coupled 6x6 matrices are not offered here: use the linear ``bushing``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any, Literal

import numpy as np
from pydantic import field_validator, model_validator

from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.bushing import N_WORK, W_G, W_X, W_XD, apply_generalised, deflection, frame_fp
from judder.elements.bushing_spline import curve_arrays, pack_curve, spline_eval
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Angle, Damp3, Force3, Number, RotDamp3, RotStiff3, Stiff3, Torque3
from judder.model.schema import Orientation, PointRef, Strict

DIRS = ("x", "y", "z", "rx", "ry", "rz")
OUTPUTS = ["fx", "fy", "fz", "tx", "ty", "tz", "dx", "dy", "dz", "rx", "ry", "rz"]
UNITS = ["N"] * 3 + ["N*m"] * 3 + ["m"] * 3 + ["rad"] * 3
NFD = 12    # fp floats per direction
NID = 4     # ip ints per direction: curve offset, Bouc-Wen state, dynamic state (-1: none), exponent code
# |z|^n by products and square roots for these n (code > 0), else by a power (code 0)
_POW_CODES = {1.0: 1, 2.0: 2, 1.5: 3, 3.0: 4, 0.5: 5, 2.5: 6}
N_FP = 24 + 6 * NFD
N_IP = 6 * NID


def _dims(d: str) -> dict[str, str]:
    r = d.startswith("r")
    return {"x": "angle" if r else "length", "f": "torque" if r else "force",
            "k": "rot_stiffness" if r else "stiffness", "c": "rot_damping" if r else "damping"}


class Curve(Strict):
    x: list[float]
    f: list[float]


class BoucWen(Strict):
    k: float
    alpha: float
    A: float = 1.0
    beta: float
    gamma: float
    n: float = 1.0

    @model_validator(mode="after")
    def _check(self):
        if self.k < 0 or not 0.0 <= self.alpha <= 1.0:
            raise ValueError("bouc_wen needs k >= 0 and 0 <= alpha <= 1")
        if self.A <= 0 or self.beta <= 0 or abs(self.gamma) > self.beta:
            raise ValueError("bouc_wen needs A > 0, beta > 0 and |gamma| <= beta (bounded hysteresis)")
        if not 0.0 < self.n <= 6.0:
            raise ValueError("bouc_wen exponent n must lie in (0, 6]; the model is tested for 1..3")
        return self


class Dynamic(Strict):
    a0: float
    a1: float
    b0: float = 1.0
    b1: float

    @model_validator(mode="after")
    def _check(self):
        if self.b0 <= 0 or self.b1 <= 0:
            raise ValueError("dynamic stiffness needs b0 > 0 and b1 > 0 (a stable first-order pole)")
        return self

    def K(self, s):
        return (self.a0 + self.a1 * s) / (self.b0 + self.b1 * s)


class Direction(Strict):
    curve: Curve | str | None = None
    bouc_wen: BoucWen | None = None
    dynamic: Dynamic | None = None

    @field_validator("bouc_wen", "dynamic", mode="before")
    @classmethod
    def _from_file(cls, v):
        # a property file (``{file: ...}``, resolved to a path by the loader): one row, SI via its header
        return _parameter_row(v) if isinstance(v, str) else v


def _parameter_row(path: str, dimensions: dict[str, str] | None = None) -> dict[str, float]:
    from judder.errors import ModelError
    from judder.model.properties import read_table
    try:
        t = read_table(path, dimensions)
    except ModelError as exc:
        raise ValueError(f"{path}: {exc.reason}") from None
    n = len(t.columns[t.names[0]])
    if n != 1:
        raise ValueError(f"{path}: a parameter file has one header row and one row of values, found {n} rows")
    return {k: float(t[k][0]) for k in t.names}


def _to_si_direction(d: str, raw: Any) -> Any:
    """Convert the unit-bearing values of one direction block to SI (dimension depends on d)."""
    from judder.errors import ModelError
    from judder.units import to_si as _to_si

    def to_si(v, dim, field):
        try:
            return _to_si(v, dim)
        except ModelError as exc:   # pydantic reports ValueErrors with the field path
            raise ValueError(f"{field}: {exc.reason}") from None
    if not isinstance(raw, dict):
        return raw
    dm = _dims(d)
    out = dict(raw)
    cv = out.get("curve")
    if isinstance(cv, dict) and isinstance(cv.get("x"), list) and isinstance(cv.get("f"), list):
        out["curve"] = {**cv, "x": [to_si(v, dm["x"], field=f"directions.{d}.curve.x") for v in cv["x"]],
                        "f": [to_si(v, dm["f"], field=f"directions.{d}.curve.f") for v in cv["f"]]}
    # a parameter file's header units must have the direction's dimensions (k [N/m] or [N*m/rad])
    if isinstance(out.get("bouc_wen"), str):
        out["bouc_wen"] = _parameter_row(out["bouc_wen"], {"k": dm["k"]})
    if isinstance(out.get("dynamic"), str):
        out["dynamic"] = _parameter_row(out["dynamic"], {"a0": dm["k"], "a1": dm["c"], "b0": "dimensionless",
                                                         "b1": "time"})
    bw = out.get("bouc_wen")
    if isinstance(bw, dict) and "k" in bw:
        out["bouc_wen"] = {**bw, "k": to_si(bw["k"], dm["k"], field=f"directions.{d}.bouc_wen.k")}
    dy = out.get("dynamic")
    if isinstance(dy, dict):
        dy = dict(dy)
        for key, dim in (("a0", dm["k"]), ("a1", dm["c"]), ("b0", "dimensionless"), ("b1", "time")):
            if key in dy:
                dy[key] = to_si(dy[key], dim, field=f"directions.{d}.dynamic.{key}")
        out["dynamic"] = dy
    return out


class NonlinearBushingSpec(Strict):
    """A bushing with per-direction nonlinear laws (module docstring). ``directions`` maps any of
    x y z rx ry rz to ``{curve, bouc_wen, dynamic}``; the linear fields act in every direction."""
    type: Literal["nonlinear_bushing"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None
    angle: Angle | None = None
    angle_axis: Literal["x", "y", "z"] = "z"
    stiffness: Stiff3 = (0.0, 0.0, 0.0)
    rot_stiffness: RotStiff3 = (0.0, 0.0, 0.0)
    damping: Damp3 = (0.0, 0.0, 0.0)
    rot_damping: RotDamp3 = (0.0, 0.0, 0.0)
    preload: Force3 = (0.0, 0.0, 0.0)
    preload_torque: Torque3 = (0.0, 0.0, 0.0)
    directions: dict[Literal["x", "y", "z", "rx", "ry", "rz"], Direction] = {}
    hardness: Number | None = None
    reference_hardness: Number | None = None

    @model_validator(mode="before")
    @classmethod
    def _units(cls, data):
        if isinstance(data, dict) and isinstance(data.get("directions"), dict):
            data = dict(data)
            data["directions"] = {d: _to_si_direction(d, v) if d in DIRS else v
                                  for d, v in data["directions"].items()}
        return data

    @model_validator(mode="after")
    def _check(self):
        if min(*self.stiffness, *self.rot_stiffness, *self.damping, *self.rot_damping) < 0:
            raise ValueError("stiffness and damping must not be negative")
        if (self.hardness is None) != (self.reference_hardness is None):
            raise ValueError("give hardness and reference_hardness together")
        if self.hardness is not None:
            for s in (self.hardness, self.reference_hardness):
                if not 0.0 < s < 100.0:
                    raise ValueError(f"Shore A hardness must lie in (0, 100), got {s}")
        return self

    def hardness_factor(self) -> float:
        if self.hardness is None:
            return 1.0
        from judder.materials import hardness_stiffness_factor
        return float(hardness_stiffness_factor(self.hardness, self.reference_hardness))

    def frame(self) -> np.ndarray:
        """Bushing axes in ground: ``orientation`` then ``angle`` about its own ``angle_axis``."""
        A = self.orientation.matrix() if self.orientation is not None else np.eye(3)
        if self.angle:
            from judder.mbs.rotations import axis_matrix
            A = A @ axis_matrix(self.angle_axis, self.angle)
        return A


def pack(spec: NonlinearBushingSpec, ctx) -> Packed:
    fac = spec.hardness_factor()
    frame = SimpleNamespace(position=spec.position, i=spec.i, j=spec.j,
                            orientation=SimpleNamespace(matrix=spec.frame))
    fp = frame_fp(frame, ctx)
    k6 = [*spec.stiffness, *spec.rot_stiffness]
    c6 = [*spec.damping, *spec.rot_damping]
    p6 = [*spec.preload, *spec.preload_torque]
    ip: list[int] = []
    tab: list[float] = []
    slots: list[int] = []
    names: list[str] = []
    y0: list[float] = []
    outputs, units = list(OUTPUTS), list(UNITS)
    for k, d in enumerate(DIRS):
        ds = spec.directions.get(d, Direction())
        row = [k6[k] * fac, c6[k] * fac, p6[k]] + [0.0] * (NFD - 3)
        ids = [-1, -1, -1, 0]
        if ds.curve is not None:
            dm = _dims(d)
            where = f"elements.{ctx.element_name}.directions.{d}.curve"
            x, f = curve_arrays(ds.curve, dm["x"], dm["f"], where)
            ids[0] = len(tab)
            slots.append(len(ip))
            tab += pack_curve(x, f, fac)
        if ds.bouc_wen is not None:
            b = ds.bouc_wen
            k_bw = b.k * fac
            # alpha k and (1 - alpha) k as the kernel used to form them; the exponent's code picks
            # a product or square root in place of a power when n is one of the usual values
            row[3:9] = [b.alpha * k_bw, (1.0 - b.alpha) * k_bw, b.A, b.beta, b.gamma, b.n]
            ids[3] = _POW_CODES.get(float(b.n), 0)
            ids[1] = len(names)
            names.append(f"z_{d}")
            y0.append(0.0)
            outputs.append(f"z_{d}")
            units.append(_unit(d))
        if ds.dynamic is not None:
            q = ds.dynamic
            row[9:12] = [q.a0 / q.b0 * fac, q.a1 / q.b0 * fac, q.b0 / q.b1]     # K0, C, 1/tau
            ids[2] = len(names)
            names.append(f"v_{d}")
            y0.append(0.0)
        fp += row
        ip += ids
    return Packed(ip=ip, fp=fp, n_states=len(names), state_names=names, y0=y0, outputs=outputs,
                  output_units=units, tab=tab, tab_slots=slots)


def _unit(d: str) -> str:
    return "rad" if d.startswith("r") else "m"


@njit(inline="always")
def abs_pow(az, n, code):
    """az^n (az >= 0) for the exponent n with the code ``_POW_CODES`` gives it."""
    if code == 1:
        return az
    if code == 2:
        return az * az
    if code == 3:
        return az * math.sqrt(az)
    if code == 4:
        return az * az * az
    if code == 5:
        return math.sqrt(az)
    if code == 6:
        return az * az * math.sqrt(az)
    return az ** n if az > 0.0 else 0.0


@njit(inline="always")
def bouc_wen_rate(z, v, A, beta, gamma, n, code):
    """z' of Bouc-Wen (Eq. 3) with |z|^(n-1) z as sign(z) |z|^n."""
    zn = abs_pow(abs(z), n, code)
    return A * v - beta * abs(v) * math.copysign(zn, z) - gamma * v * zn


@njit(inline="always")
def bouc_wen_local(z, a, beta, v, A, bb, gamma, n, code):
    """The Bouc-Wen state at the end of the step: the root of z - a - beta z'(z) = 0 (monotone in z
    when beta_bw >= |gamma|, as for every physical loop) by Newton from the last iterate, to about
    1e-13 of z: far inside the global Newton's scale for the state (1e-8 of its typical size)."""
    for _it in range(30):
        az = abs(z)
        zn = abs_pow(az, n, code)
        g = A * v - bb * abs(v) * math.copysign(zn, z) - gamma * v * zn
        dg = 0.0
        if az > 0.0:
            dg = -n * (zn / az) * (bb * abs(v) + gamma * v * math.copysign(1.0, z))
        dphi = 1.0 - beta * dg
        if not dphi > 0.5:       # a softening loop (gamma > beta_bw) near z = 0: damped steps
            dphi = 1.0
        dz = (z - a - beta * g) / dphi
        z -= dz
        # converged, or a step so small that Newton's quadratic remainder (about dz^2 / |z|) is
        # below 1e-13 |z|: warm-started from the last global iterate, most calls stop here at once
        if abs(dz) <= 1e-15 + 3e-7 * abs(z):
            break
    return z


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout, loc):
    w = scratch(N_WORK)
    beta = loc[0]          # > 0: local integration (Family.local), the states solved here
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        geo = deflection(kin, bi, bj, fp, e, w)
        o = ip[e, IP_OUT]
        m = o + 12
        # the laws of each direction written out here: an inlined helper taking arrays and branching
        # keeps Numba's reference counts of its array arguments (atomic updates, ~50 ns a direction)
        for d in range(6):
            b = 24 + NFD * d
            c = N_COMMON + NID * d
            xx = w[W_X + d]
            v = w[W_XD + d]
            s = fp[e, b] * xx + fp[e, b + 1] * v - fp[e, b + 2]
            so = ip[e, c]
            if so >= 0:
                s += spline_eval(tab, so, xx)
            zs = ip[e, c + 1]
            if zs >= 0:
                iz = ip[e, IP_STATE] + zs
                if beta > 0.0:
                    a = loc[1 + iz]
                    z = bouc_wen_local(y[iz], a, beta, v, fp[e, b + 5], fp[e, b + 6], fp[e, b + 7], fp[e, b + 8],
                                       ip[e, c + 3])
                    ydot[iz] = (z - a) / beta
                else:
                    z = y[iz]
                    ydot[iz] = bouc_wen_rate(z, v, fp[e, b + 5], fp[e, b + 6], fp[e, b + 7], fp[e, b + 8],
                                             ip[e, c + 3])
                s += fp[e, b + 3] * xx + fp[e, b + 4] * z
                eout[m] = z
                m += 1
            ws = ip[e, c + 2]
            if ws >= 0:
                iw = ip[e, IP_STATE] + ws
                gm = fp[e, b + 11]
                if beta > 0.0:     # linear: the step's equation solved in closed form
                    a = loc[1 + iw]
                    q = (a + beta * gm * xx) / (1.0 + beta * gm)
                    ydot[iw] = (q - a) / beta
                else:
                    q = y[iw]
                    ydot[iw] = (xx - q) * gm
                qd = (xx - q) * gm
                s += fp[e, b + 9] * q + fp[e, b + 10] * qd
            w[W_G + d] = s
            eout[o + d] = -s
            eout[o + 6 + d] = xx
        apply_generalised(F, bi, bj, w, geo)


FAMILY = Family(name="nonlinear_bushing", tags=("nonlinear_bushing",), schema=NonlinearBushingSpec,
                kernel=kernel, pack=pack, n_ip=N_IP, n_fp=N_FP, doc=__doc__, local=True)
