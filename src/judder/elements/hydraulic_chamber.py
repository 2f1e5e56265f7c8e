"""Hydraulic chamber: a volume of oil with one state, its pressure p [Pa].

    dp/dt = B / V (-dV/dt - G (p - p_tank) - sum_o G_o (p - p_o)),   V = V0 + sum_k A_k (L_k - L0_k)

B the effective bulk modulus (oil, hoses and entrained air), ``volume`` V0 the volume at the design
pose, ``leakage`` G a laminar conductance to the tank at ``tank_pressure``, ``orifices`` laminar
conductances G_o to other chambers (the flow through one is shared: both chambers take it, whichever
of the two names it). The pistons are the ``hydraulic_cylinder`` elements that name this chamber:
their signed area A_k (positive on the side that extension enlarges) and length L_k (design L0_k).

The chamber computes the piston flows itself from the cylinders' bodies, which it declares
(``Packed.extra_bodies``: a chamber between two cylinders spans four bodies), and reads the pressures
of the chambers it is joined to (``Packed.reads``); the cylinders read its pressure. Up to 4 piston
sides and 4 orifices a chamber. A chamber named as ``left`` or ``right`` by a rotary valve
(``hydraulic_valve``) also takes the valve's two orifices on it (from the supply, to the tank): it
declares the valve's bodies and reads the supply pressure (one valve a chamber).

Energy: a sealed chamber stores U = B V (exp(p/B) - 1 - p/B) (about p^2 V / (2 B) while p << B), the
work the pistons did on the oil; dU/dt = -p dV/dt exactly.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from judder.elements._geom import line
from judder.elements.base import IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.hydraulic_valve import VALVE, node_outflow, valve_row, valves_on
from judder.errors import ModelError
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Q
from judder.model.schema import GROUND, Strict

MAX_PISTONS = 4
MAX_ORIFICES = 4
TYPICAL_PRESSURE = 1e6       # Pa: the finite-difference step and Newton scale of p follow it
# a valve port after the orifices: ip [side (0 none, +1 left, -1 right), body i, body j, supply read],
# fp the valve's row
IP_VALVE = 2 + 2 * MAX_PISTONS + MAX_ORIFICES
FP_VALVE = 4 + 8 * MAX_PISTONS + MAX_ORIFICES


def _in_unit(unit: str):
    """A scalar in ``unit`` (SI) from a number or a string with units (``"180 cm^3"``)."""
    def conv(v: Any) -> float:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return float(v)
        if not isinstance(v, str):
            raise ValueError(f"expected a number or a quantity in {unit}, got {v!r}")
        import pint

        from judder.units import registry
        try:
            q = registry().Quantity(v.strip())
            return float(q.to(unit).magnitude) if isinstance(q, pint.Quantity) else float(q)
        except pint.DimensionalityError:
            raise ValueError(f"expected a quantity in {unit}, got {v!r}") from None
        except Exception as exc:
            raise ValueError(f"cannot read quantity {v!r}: {exc}") from None
    return Annotated[float, BeforeValidator(conv)]


Volume = _in_unit("m^3")
Conductance = _in_unit("m^3/s/Pa")


class HydraulicChamberSpec(Strict):
    type: Literal["hydraulic_chamber"]
    volume: Volume
    bulk_modulus: Q("pressure")
    leakage: Conductance = 0.0
    tank_pressure: Q("pressure") = 0.0
    pressure: Q("pressure") | None = None          # initial; default the tank pressure
    orifices: dict[str, Conductance] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _check(self):
        if not self.volume > 0:
            raise ValueError("volume must be positive")
        if not self.bulk_modulus > 0:
            raise ValueError("bulk_modulus must be positive")
        if self.leakage < 0 or any(g < 0 for g in self.orifices.values()):
            raise ValueError("conductances must not be negative")
        return self

    # a volume, not a connector: the bodies are those of its cylinders (Packed.extra_bodies)
    @property
    def i(self) -> str:
        return GROUND

    @property
    def j(self) -> str:
        return GROUND


def _pistons(name: str, model) -> list[tuple[str, Any, float]]:
    """(cylinder name, spec, signed area) of the cylinder sides naming chamber ``name``."""
    out = []
    for cname, e in model.elements.items():
        if getattr(e, "type", None) == "hydraulic_cylinder":
            out += [(cname, e, a) for ch, a in e.chamber_areas() if ch == name]
    return out


def _orifices(name: str, spec: HydraulicChamberSpec, model) -> list[tuple[str, float]]:
    """(other chamber, conductance) of every orifice on this chamber, named here or there."""
    out = dict(spec.orifices)
    if name in out:
        raise ModelError("an orifice joins the chamber to itself", field=f"elements.{name}.orifices")
    for oname, e in model.elements.items():
        if getattr(e, "type", None) == "hydraulic_chamber" and name in e.orifices and oname != name:
            if oname in out:
                raise ModelError(f"the orifice to {oname!r} is given on both chambers",
                                 field=f"elements.{name}.orifices")
            out[oname] = e.orifices[name]
    return list(out.items())


def pack(spec: HydraulicChamberSpec, ctx) -> Packed:
    name = ctx.element_name
    pistons = _pistons(name, ctx.model)
    orifices = _orifices(name, spec, ctx.model)
    if len(pistons) > MAX_PISTONS or len(orifices) > MAX_ORIFICES:
        raise ModelError(f"{len(pistons)} piston sides and {len(orifices)} orifices; a chamber takes at most "
                         f"{MAX_PISTONS} and {MAX_ORIFICES}", field=f"elements.{name}")
    ip = [len(pistons), len(orifices)] + [0] * (2 * MAX_PISTONS) + [0] * MAX_ORIFICES
    fp = [spec.volume, spec.bulk_modulus, spec.leakage, spec.tank_pressure]
    bodies, slots = [], []
    for k, (cname, c, area) in enumerate(pistons):
        cctx = type(ctx)(ctx.model, ctx.body_index, ctx.poses, ctx.input_index, cname)
        pi, pj, L0 = cctx.line(c)
        fp += list(cctx.local_point(c.i, pi)) + list(cctx.local_point(c.j, pj)) + [area, L0]
        bodies += [c.i, c.j]
        slots += [2 + 2 * k, 3 + 2 * k]
    fp += [0.0] * (8 * (MAX_PISTONS - len(pistons)))
    fp += [g for _, g in orifices] + [0.0] * (MAX_ORIFICES - len(orifices))
    reads = [f"{o}.pressure" for o, _ in orifices]
    read_slots = [2 + 2 * MAX_PISTONS + k for k in range(len(orifices))]
    ports = [(v, vs, port) for v, vs, port in valves_on(name, ctx.model) if port != "supply"]
    if len(ports) > 1:
        raise ModelError(f"{len(ports)} valve ports on this chamber; at most one", field=f"elements.{name}")
    if ports:
        vname, v, port = ports[0]
        ip += [1 if port == "left" else -1, 0, 0, 0]
        fp += valve_row(vname, v, ctx)
        bodies += [v.i, v.j]
        slots += [IP_VALVE + 1, IP_VALVE + 2]
        reads.append(f"{v.supply}.pressure")
        read_slots.append(IP_VALVE + 3)
    else:
        ip += [0, 0, 0, 0]
        fp += [0.0] * VALVE.size
    p0 = spec.tank_pressure if spec.pressure is None else spec.pressure
    return Packed(ip=ip, fp=fp, n_states=1, state_names=["pressure"], y0=[p0], state_units=["Pa"],
                  state_typical=[TYPICAL_PRESSURE], extra_bodies=bodies, body_slots=slots,
                  reads=reads, read_slots=read_slots, connects=False,
                  outputs=["pressure", "volume", "piston_flow", "outflow"],
                  output_units=["Pa", "m^3", "m^3/s", "m^3/s"])


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    w = scratch(12)
    ai = scratch(3)
    aj = scratch(3)
    for e in range(ip.shape[0]):
        f = fp[e]
        k = ip[e, IP_STATE]
        p = y[k]
        V = f[0]
        dV = 0.0
        for c in range(ip[e, N_COMMON]):
            bi = ip[e, N_COMMON + 2 + 2 * c]
            bj = ip[e, N_COMMON + 3 + 2 * c]
            o = 4 + 8 * c
            _n0, _n1, _n2, L, Ld = line(kin, bi, bj, f[o:o + 3], f[o + 3:o + 6], w, ai, aj)
            V += f[o + 6] * (L - f[o + 7])
            dV += f[o + 6] * Ld
        q = f[2] * (p - f[3])
        og = 4 + 8 * MAX_PISTONS
        os_ = N_COMMON + 2 + 2 * MAX_PISTONS
        for c in range(ip[e, N_COMMON + 1]):
            q += f[og + c] * (p - y[ip[e, os_ + c]])
        side = ip[e, N_COMMON + IP_VALVE]
        if side != 0:
            q += node_outflow(kin, ip[e, N_COMMON + IP_VALVE + 1], ip[e, N_COMMON + IP_VALVE + 2], fp, e,
                              FP_VALVE, side, p, y[ip[e, N_COMMON + IP_VALVE + 3]])
        # a chamber emptied by its pistons is outside the model; keep the rate finite
        Vs = max(V, 1e-3 * f[0])
        ydot[k] = f[1] / Vs * (-dV - q)
        o = ip[e, IP_OUT]
        eout[o] = p
        eout[o + 1] = V
        eout[o + 2] = dV
        eout[o + 3] = q


FAMILY = Family(name="hydraulic_chamber", tags=("hydraulic_chamber",), schema=HydraulicChamberSpec,
                kernel=kernel, pack=pack, n_ip=IP_VALVE + 4, n_fp=FP_VALVE + VALVE.size, doc=__doc__)
