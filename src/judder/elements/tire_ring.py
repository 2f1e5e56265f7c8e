"""The sidewall of a rigid-ring tyre: springs and dampers between the rim (``i``) and the belt (``j``).

A linear bushing (``judder.elements.bushing``: the same deflection, potential and force application)
at the wheel centre, in the wheel frame x = ``forward``, y = the spin axis (turned to point left),
z = x cross y, with the stiffness and damping of ``judder.tire.ring`` from the ``.tir`` file: in plane
``k_x = k_z`` and windup ``k_ry``, out of plane ``k_y`` and ``k_rx = k_rz`` (camber, yaw). The
in-plane and the tilt terms are axisymmetric about the spin axis, so a frame fixed in the spinning
rim gives the same forces as one fixed in the wheel carrier. The translational damping acts on the
relative velocity of the two centres (not on the rate seen from the spinning rim: a constant
deflection under load would otherwise be damped at the spin rate, a drag of ``c omega |d|`` that
the Magic Formula's rolling resistance already holds).

``belt_inertia: from_tir`` (default): the loader gives the belt body the file's ``BELT_MASS``,
``BELT_IXX``/``BELT_IYY`` and takes them off the rim, which declares the whole wheel
(``judder.tire.ring.take_belts_from_rims``); ``as_declared``: the bodies as written.
The contact acts on the belt: a ``tire`` element with ``wheel:`` the belt and ``ring_residual: true``.
See docs/tyres.md, "The rigid-ring tyre".
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from judder.elements.base import IP_BI, IP_BJ, IP_OUT, Family, Packed
from judder.elements.bushing import FRAME, N_WORK, OUTPUTS, UNITS, W_G, W_X, W_XD, apply_generalised, deflection, lever
from judder.errors import ModelError
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Dir3
from judder.model.schema import PointRef, Strict

RING = FRAME.size          # after the frame: k (6), c (6)


def _bench_spec() -> dict:
    from judder.tire import default_tire_path
    return {"type": "tire_ring", "i": "a", "j": "b", "tir": str(default_tire_path()), "center": [0.0, 0.0, 0.0],
            "belt_inertia": "as_declared"}


class TireRingSpec(Strict):
    """``i``: the rim (wheel) body, ``j``: the belt body, ``tir``: the tyre's file; ``center``,
    ``spin_axis``, ``forward`` as for the ``tire`` element; ``parameters``: overrides of .tir values
    (SI), the same as the contact's so both see one ring."""
    type: Literal["tire_ring"]
    i: str
    j: str
    tir: str
    center: PointRef
    spin_axis: Dir3 = (0.0, 1.0, 0.0)
    forward: Dir3 = (1.0, 0.0, 0.0)
    belt_inertia: Literal["from_tir", "as_declared"] = "from_tir"
    parameters: dict[str, float] = Field(default_factory=dict)


def wheel_frame(spin_axis, forward) -> np.ndarray:
    """Columns x (forward, normal to the axis), y (the axis, pointing left of forward), z = x cross y."""
    from judder.elements.tire_mf import side_of
    a, _ = side_of(spin_axis, forward)
    f = np.asarray(forward, float)
    x = f - (f @ a) * a
    x /= np.linalg.norm(x)
    return np.column_stack([x, a, np.cross(x, a)])


def pack(spec: TireRingSpec, ctx) -> Packed:
    from judder.tire.ring import ring_from_spec
    field = f"elements.{ctx.element_name}"
    r = ring_from_spec(spec.tir, spec.parameters)
    if spec.belt_inertia == "from_tir":
        b = ctx.model.bodies[spec.j]
        if abs(b.mass - r.mass) > 1e-12 * r.mass:
            raise ModelError(f"the belt body {spec.j!r} has {b.mass} kg, the .tir's BELT_MASS is {r.mass} kg",
                             field=field + ".j")
    try:
        A = wheel_frame(spec.spin_axis, spec.forward)
    except ValueError as exc:
        raise ModelError(str(exc), field=field + ".spin_axis") from None
    p = ctx.point(spec.center)
    fp = FRAME.row(point_i=ctx.local_point(spec.i, p), point_j=ctx.local_point(spec.j, p),
                   frame_i=ctx.local_frame(spec.i, A), frame_j=ctx.local_frame(spec.j, A))
    fp += [*r.stiffness, *r.rot_stiffness, *r.damping, *r.rot_damping]
    return Packed(ip=[], fp=fp, outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    w = scratch(N_WORK)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        geo = deflection(kin, bi, bj, fp, e, w)
        # translational rate: the relative velocity of the centres in the frame's axes (see above)
        ai0, ai1, ai2 = lever(kin, bi, fp[e, 0], fp[e, 1], fp[e, 2])
        aj0, aj1, aj2 = geo[18], geo[19], geo[20]
        wi0, wi1, wi2 = kin[bi, 15], kin[bi, 16], kin[bi, 17]
        wj0, wj1, wj2 = kin[bj, 15], kin[bj, 16], kin[bj, 17]
        v0 = (kin[bj, 12] + wj1 * aj2 - wj2 * aj1) - (kin[bi, 12] + wi1 * ai2 - wi2 * ai1)
        v1 = (kin[bj, 13] + wj2 * aj0 - wj0 * aj2) - (kin[bi, 13] + wi2 * ai0 - wi0 * ai2)
        v2 = (kin[bj, 14] + wj0 * aj1 - wj1 * aj0) - (kin[bi, 14] + wi0 * ai1 - wi1 * ai0)
        w[W_XD] = geo[0] * v0 + geo[3] * v1 + geo[6] * v2
        w[W_XD + 1] = geo[1] * v0 + geo[4] * v1 + geo[7] * v2
        w[W_XD + 2] = geo[2] * v0 + geo[5] * v1 + geo[8] * v2
        for r in range(6):
            w[W_G + r] = fp[e, RING + r] * w[W_X + r] + fp[e, RING + 6 + r] * w[W_XD + r]
        apply_generalised(F, bi, bj, w, geo)
        o = ip[e, IP_OUT]
        for k in range(6):
            eout[o + k] = -w[W_G + k]
            eout[o + 6 + k] = w[W_X + k]


def __getattr__(name):     # the sample element of judder.bench / the element contract, on first use
    if name == "BENCH_SPEC":
        return _bench_spec()
    raise AttributeError(name)


FAMILY = Family(name="tire_ring", tags=("tire_ring",), schema=TireRingSpec, kernel=kernel, pack=pack,
                n_ip=0, n_fp=RING + 12, doc=__doc__)
