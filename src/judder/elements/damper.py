"""Damper from a force-velocity table, point to point, optionally on an elastic top mount.

The table has an extension branch (velocity >= 0, force >= 0, tension) and a compression branch
(magnitudes); they are joined through (0, 0) into one signed curve, interpolated by PCHIP (monotone,
no overshoot between test points; derivatives computed at pack time, the cubic Hermite evaluated in
the kernel) or piecewise linearly, and extrapolated linearly with the end slope. The force is then
multiplied by ``extension_scale`` (v > 0) or ``compression_scale`` (v < 0): paper J's DV6.
Without a table, the damper is linear with ``coefficients`` (extension, compression) = DV6's centre
1.65 / 0.82 kN s/m.

Elastic mount (``mount_stiffness``, optional ``mount_damping``) in series: one internal state, the
mount deflection s (positive when the mount is stretched). With L the total length and v_d = L' - s'
the damper's own velocity, the two forces agree: f(v_d) = k_m s + c_m s'. That equation is monotone
in v_d (the table must be increasing, or c_m > 0) and is solved in the kernel by safeguarded Newton.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import field_validator, model_validator

from judder.elements._geom import add_force, line
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Layout, Packed
from judder.errors import ModelError
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Damping, Number, Stiffness
from judder.model.schema import PointRef, Strict

# the float row: end points on i and j, the branch scales, the top mount in series
FP = Layout(point_i=3, point_j=3, ext_scale=1, comp_scale=1, mount_k=1, mount_c=1)
O_PI, O_PJ, O_EXT, O_COMP, O_MK, O_MC = FP.point_i, FP.point_j, FP.ext_scale, FP.comp_scale, FP.mount_k, FP.mount_c


class Branch(Strict):
    velocity: list[float]       # m/s, >= 0, increasing
    force: list[float]          # N, magnitudes

    @model_validator(mode="after")
    def _check(self):
        v, f = np.asarray(self.velocity, float), np.asarray(self.force, float)
        if len(v) != len(f) or len(v) < 1:
            raise ValueError("velocity and force need the same (non-zero) length")
        if v.min() < 0 or f.min() < 0:
            raise ValueError("give the branch as magnitudes (velocity and force >= 0)")
        if np.any(np.diff(v) <= 0):
            raise ValueError("velocities must increase")
        return self


class DamperSpec(Strict):
    type: Literal["damper"]
    i: str
    j: str
    point_i: PointRef
    point_j: PointRef
    extension: Branch | None = None
    compression: Branch | None = None
    coefficients: tuple[float, float] = (1650.0, 820.0)   # N s/m, used without a table
    interpolation: Literal["pchip", "linear"] = "pchip"
    extension_scale: Number = 1.0
    compression_scale: Number = 1.0
    mount_stiffness: Stiffness | None = None
    mount_damping: Damping = 0.0

    @field_validator("extension", "compression", mode="before")
    @classmethod
    def _empty_is_none(cls, v):
        # {} (a template's default for "no table") stands for no table: the linear coefficients
        return None if v == {} else v

    @model_validator(mode="after")
    def _check(self):
        if (self.extension is None) != (self.compression is None):
            raise ValueError("give both extension and compression branches, or neither")
        if self.extension_scale < 0 or self.compression_scale < 0 or min(self.coefficients) < 0:
            raise ValueError("scales and coefficients must not be negative")
        if self.mount_stiffness is not None and self.mount_stiffness <= 0:
            raise ValueError("mount_stiffness must be positive")
        return self

    def curve(self) -> tuple[np.ndarray, np.ndarray]:
        """The signed curve (velocity, force) through the origin, extension positive."""
        if self.extension is None:
            ce, cc = self.coefficients
            return np.array([-1.0, 0.0, 1.0]), np.array([-cc, 0.0, ce])
        ve, fe = np.asarray(self.extension.velocity), np.asarray(self.extension.force)
        vc, fc = np.asarray(self.compression.velocity), np.asarray(self.compression.force)
        ve, fe = (ve[1:], fe[1:]) if ve[0] == 0 else (ve, fe)
        vc, fc = (vc[1:], fc[1:]) if vc[0] == 0 else (vc, fc)
        return np.concatenate([-vc[::-1], [0.0], ve]), np.concatenate([-fc[::-1], [0.0], fe])


def slopes(v: np.ndarray, f: np.ndarray, mode: str) -> np.ndarray:
    """Knot derivatives: PCHIP (Fritsch-Carlson, scipy) or, for linear, the right-hand secant."""
    if mode == "pchip" and len(v) > 2:
        from judder.pchip import pchip_knot_slopes  # scipy's, to the bit, without scipy.interpolate
        return pchip_knot_slopes(v, f)
    s = np.diff(f) / np.diff(v)
    return np.concatenate([s, s[-1:]])


def pack(spec: DamperSpec, ctx) -> Packed:
    pi, pj, _ = ctx.line(spec)
    v, f = spec.curve()
    d = slopes(v, f, spec.interpolation)
    mounted = spec.mount_stiffness is not None
    if mounted and spec.mount_damping == 0 and (np.any(np.diff(f) <= 0) or d.min() <= 0):
        raise ModelError("an elastic mount without mount_damping needs a strictly increasing damper curve",
                         field=f"elements.{ctx.element_name}")
    ip = [0, len(v), 1 if spec.interpolation == "pchip" else 0, 1 if mounted else 0]
    fp = FP.row(point_i=ctx.local_point(spec.i, pi), point_j=ctx.local_point(spec.j, pj),
                ext_scale=spec.extension_scale, comp_scale=spec.compression_scale,
                mount_k=spec.mount_stiffness or 0.0, mount_c=spec.mount_damping)
    return Packed(ip=ip, fp=fp, tab=list(v) + list(f) + list(d), tab_slots=[0],
                  n_states=1 if mounted else 0, state_names=["mount_deflection"] if mounted else [],
                  outputs=["length", "velocity", "damper_velocity", "force", "mount_deflection"],
                  output_units=["m", "m/s", "m/s", "N", "m"])


@njit(inline="always")
def curve_eval(tab, o, n, pchip, se, sc, v):
    """Scaled force and its slope at velocity v from the table at tab[o:o + 3n] (knots x, forces y,
    slopes d), read in place: this runs several times a mount iteration, where slices of tab and
    ``np.searchsorted`` cost more than the interpolation."""
    oy = o + n
    od = o + 2 * n
    if v <= tab[o]:
        fv, df = tab[oy] + tab[od] * (v - tab[o]), tab[od]
    elif v >= tab[o + n - 1]:
        fv, df = tab[oy + n - 1] + tab[od + n - 1] * (v - tab[o + n - 1]), tab[od + n - 1]
    else:
        # k = searchsorted(x, v) - 1, the last knot below v: bisection keeping x[k] < v <= x[hi]
        k, hi = 0, n - 1
        while hi - k > 1:
            mid = (k + hi) // 2
            if tab[o + mid] < v:
                k = mid
            else:
                hi = mid
        x0, x1 = tab[o + k], tab[o + k + 1]
        y0, y1 = tab[oy + k], tab[oy + k + 1]
        h = x1 - x0
        if pchip == 0:
            df = (y1 - y0) / h
            fv = y0 + df * (v - x0)
        else:
            d0, d1 = tab[od + k], tab[od + k + 1]
            s = (v - x0) / h
            s2, s3 = s * s, s * s * s
            fv = ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * d0
                  + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * d1)
            df = ((6 * s2 - 6 * s) * (y0 - y1) / h + (3 * s2 - 4 * s + 1) * d0
                  + (3 * s2 - 2 * s) * d1)
    g = se if v > 0.0 else sc
    return g * fv, g * df


@njit(inline="always")
def series_velocity(tab, o, n, pchip, se, sc, km, cm, s, Ldot):
    """Damper velocity v_d with f(v_d) = km s + cm (Ldot - v_d): Newton kept inside a bracket."""
    target = km * s + cm * Ldot
    v = Ldot
    lo, hi = -1.0, 1.0
    step = 1.0
    # bracket h(v) = f(v) + cm v - target, increasing in v
    while True:
        fl, _ = curve_eval(tab, o, n, pchip, se, sc, lo)
        if fl + cm * lo - target <= 0.0 or step > 1e12:
            break
        step *= 2.0
        lo -= step
    step = 1.0
    while True:
        fh, _ = curve_eval(tab, o, n, pchip, se, sc, hi)
        if fh + cm * hi - target >= 0.0 or step > 1e12:
            break
        step *= 2.0
        hi += step
    if v < lo or v > hi:
        v = 0.5 * (lo + hi)
    for _ in range(60):
        fv, df = curve_eval(tab, o, n, pchip, se, sc, v)
        h = fv + cm * v - target
        if h > 0.0:
            hi = v
        else:
            lo = v
        dh = df + cm
        vn = v - h / dh if dh > 0.0 else 0.5 * (lo + hi)
        if vn <= lo or vn >= hi:
            vn = 0.5 * (lo + hi)
        if abs(vn - v) <= 1e-14 * (1.0 + abs(v)) or hi - lo <= 1e-15 * (1.0 + abs(v)):
            return vn
        v = vn
    return v


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    w = scratch(12)
    ai = scratch(3)
    aj = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        o, n, pc, mounted = ip[e, N_COMMON], ip[e, N_COMMON + 1], ip[e, N_COMMON + 2], ip[e, N_COMMON + 3]
        n0, n1, n2, L, Ld = line(kin, bi, bj, f[O_PI:O_PI + 3], f[O_PJ:O_PJ + 3], w, ai, aj)
        se, sc = fp[e, O_EXT], fp[e, O_COMP]
        s = 0.0
        vd = Ld
        if mounted == 1:
            k = ip[e, IP_STATE]
            s = y[k]
            vd = series_velocity(tab, o, n, pc, se, sc, fp[e, O_MK], fp[e, O_MC], s, Ld)
            ydot[k] = Ld - vd
        ft, _ = curve_eval(tab, o, n, pc, se, sc, vd)   # tension positive
        add_force(F, bj, -ft * n0, -ft * n1, -ft * n2, aj[0], aj[1], aj[2])
        add_force(F, bi, ft * n0, ft * n1, ft * n2, ai[0], ai[1], ai[2])
        q = ip[e, IP_OUT]
        eout[q] = L
        eout[q + 1] = Ld
        eout[q + 2] = vd
        eout[q + 3] = ft
        eout[q + 4] = s


FAMILY = Family(name="damper", tags=("damper",), schema=DamperSpec, kernel=kernel, pack=pack,
                n_ip=4, n_fp=FP.size, doc=__doc__)
