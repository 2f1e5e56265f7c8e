"""Driver's hands on the steering wheel: a rotational spring-damper about the column axis between
the body (or ground), i, and the steering wheel, j; a hand-arm model with the arms' inertia; or a
stiff servo to a prescribed angle.

- ``mode: free``: hands off. No torque (the element only reports the angle); equivalent to leaving
  the element out;
- ``mode: held``: hand-arm impedance ``T = -k phi - c w`` (phi the wheel's turn relative to i since
  the design pose, an internal state integrating the relative rate about the axis);
- ``mode: prescribed``: ``T = k_s (phi_cmd - phi) - c_s w`` with ``phi_cmd = value + scale u[input]``
  (an angle input); a stiff servo makes the wheel follow the command (the torque is the steering
  torque needed). The damping acts on the wheel's rate, not on the error rate (the input's
  derivative is not available), so the wheel lags the command by about c_s / k_s (5 ms);
- ``mode: relaxed`` / ``tense`` / ``arm``: hand-arm model with inertia. The arms are an inertia I_a
  about the column axis (internal states: its angle phi_a relative to i and its rate w_a), held to
  the body through the arm stiffness and damping (k_a, c_a: the muscles, the shoulders) and to the
  wheel through the grip (k_g, c_g: hand tissue and palm). On the wheel
  ``T = k_g (phi_a - phi) + c_g (w_a - w)``, on the body ``k_a phi_a + c_a w_a`` (the difference
  accelerates the arms: ``I_a w_a' = -k_a phi_a - c_a w_a - T``). The arms' angle is relative to i,
  so i's own angular acceleration about the axis is left out of their inertia torque (the car body's
  is orders below the wheel's). Seen from the wheel the impedance is
  ``Z(s) = T/phi = Z_g (Z_a + I_a s^2) / (Z_g + Z_a + I_a s^2)`` with ``Z_g = k_g + c_g s``,
  ``Z_a = k_a + c_a s`` (``impedance()``): at low frequency the driver's arm impedance
  ``I_a s^2 + c_a s + k_a`` that Pick and Cole measured (they hold the wheel rigidly), above the grip
  mode (about 30 Hz) the grip alone. Presets (``ARM_PRESETS``, sources in docs/data-sources.md,
  "Hand-arm model"): ``relaxed`` and ``tense`` grips; ``arm`` takes ``arm_inertia``,
  ``arm_stiffness``, ``arm_damping``, ``grip_stiffness``, ``grip_damping`` (each also overrides a
  preset).

Axis: z of the frame (``position``, ``orientation``) fixed in i. Defaults: held k = 40 N*m/rad,
c = 2 N*m*s/rad (order of the hand-arm stiffness and damping found in steering-feel studies, tens of
N*m/rad and a few N*m*s/rad for a relaxed grip; an engineering estimate to be replaced by the
study's own values). In ``held`` the hands' inertia is not in this element (add it to the
steering-wheel body, or use a hand-arm mode).
Prescribed: k_s = 1e4 N*m/rad, c_s = 50 N*m*s/rad (a servo bandwidth of order 100 Hz for a
0.04 kg*m^2 wheel, well above the judder band).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import axial_torque, axis_rate
from judder.elements._geom import add_torque
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Packed
from judder.elements.bushing import frame_fp
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Number, Q, RotDamping, RotStiffness
from judder.model.schema import Orientation, PointRef, Strict
from judder.units import to_si

ARM_MODES = ("relaxed", "tense", "arm")
# hand-arm presets (docs/data-sources.md, "Hand-arm model"): arm inertia I_a [kg*m^2], arm stiffness
# k_a [N*m/rad], arm damping c_a [N*m*s/rad] (Pick and Cole's driver-arm measurements: a relaxed and a
# co-contracted, tense grip), grip stiffness k_g [N*m/rad] and damping c_g [N*m*s/rad]
ARM_PRESETS = {
    "relaxed": dict(arm_inertia=0.07, arm_stiffness=8.0, arm_damping=0.7, grip_stiffness=2000.0, grip_damping=5.0),
    "tense": dict(arm_inertia=0.07, arm_stiffness=40.0, arm_damping=1.8, grip_stiffness=3000.0, grip_damping=6.0),
    "arm": dict(arm_inertia=0.07, arm_stiffness=8.0, arm_damping=0.7, grip_stiffness=2000.0, grip_damping=5.0),
}
_ARM_FIELDS = ("arm_inertia", "arm_stiffness", "arm_damping", "grip_stiffness", "grip_damping")


class HandsSpec(Strict):
    type: Literal["hands"]
    i: str
    j: str
    position: PointRef
    orientation: Orientation | None = None
    mode: Literal["free", "held", "prescribed", "relaxed", "tense", "arm"] = "held"
    stiffness: RotStiffness | None = None
    damping: RotDamping | None = None
    arm_inertia: Q("inertia") | None = None
    arm_stiffness: RotStiffness | None = None
    arm_damping: RotDamping | None = None
    grip_stiffness: RotStiffness | None = None
    grip_damping: RotDamping | None = None
    input: str | None = None
    value: Any = 0.0
    scale: Number = 1.0

    @model_validator(mode="after")
    def _check(self):
        if self.input is not None and self.mode != "prescribed":
            raise ValueError("an input is only used with mode 'prescribed'")
        for v in (self.stiffness, self.damping):
            if v is not None and v < 0:
                raise ValueError("stiffness and damping must not be negative")
        arm = [f for f in _ARM_FIELDS if getattr(self, f) is not None]
        if arm and self.mode not in ARM_MODES:
            raise ValueError(f"{arm[0]} is only used with a hand-arm mode ({', '.join(ARM_MODES)})")
        if self.mode in ARM_MODES:
            if self.stiffness is not None or self.damping is not None:
                raise ValueError("a hand-arm mode takes arm_/grip_ stiffness and damping, not stiffness/damping")
            p = self.arm_parameters()
            if p["arm_inertia"] <= 0 or p["grip_stiffness"] <= 0 or min(p.values()) < 0:
                raise ValueError("arm_inertia and grip_stiffness must be positive, the rest not negative")
        try:
            self.__dict__["value"] = to_si(self.value, "angle")
        except Exception as exc:
            raise ValueError(getattr(exc, "reason", str(exc))) from None
        return self

    def input_refs(self) -> list[str]:
        return [self.input] if self.input else []

    def gains(self) -> tuple[float, float]:
        k0, c0 = {"free": (0.0, 0.0), "held": (40.0, 2.0), "prescribed": (1e4, 50.0)}.get(self.mode, (0.0, 0.0))
        return (k0 if self.stiffness is None else self.stiffness,
                c0 if self.damping is None else self.damping)

    def arm_parameters(self) -> dict[str, float]:
        """The hand-arm model's parameters: the mode's preset, each given field replacing its value."""
        p = dict(ARM_PRESETS[self.mode])
        p.update({f: float(getattr(self, f)) for f in _ARM_FIELDS if getattr(self, f) is not None})
        return p


def impedance(params: dict[str, float], freqs_hz) -> np.ndarray:
    """Torque per angle the hand-arm model puts on a wheel turned at ``freqs_hz`` (complex, N*m/rad):
    the grip in series with the arms (inertia, stiffness, damping) held by the body."""
    s = 2j * np.pi * np.asarray(freqs_hz, float)
    zg = params["grip_stiffness"] + params["grip_damping"] * s
    za = params["arm_stiffness"] + params["arm_damping"] * s + params["arm_inertia"] * s * s
    return zg * za / (zg + za)


def driver_arm_impedance(inertia: float, stiffness: float, damping: float, freqs_hz) -> np.ndarray:
    """The measured driver-arm model (Pick and Cole: arms held rigidly to the wheel), I s^2 + c s + k."""
    s = 2j * np.pi * np.asarray(freqs_hz, float)
    return stiffness + damping * s + inertia * s * s


def pack(spec: HandsSpec, ctx) -> Packed:
    k, c = spec.gains()
    arm = spec.mode in ARM_MODES
    ip = [ctx.input(spec.input) if spec.input else -1, int(arm)]
    a = spec.arm_parameters() if arm else dict.fromkeys(_ARM_FIELDS, 0.0)
    fp = frame_fp(spec, ctx) + [k, c, spec.value, spec.scale] + [a[f] for f in _ARM_FIELDS]
    if arm:     # the wheel's angle, the arms' angle and rate; 0.1 m lever for the angles
        return Packed(ip=ip, fp=fp, n_states=3, state_names=["angle", "arm_angle", "arm_rate"], y0=[0.0] * 3,
                      state_scales=[1e-7, 1e-7, 1e-5], state_units=["rad", "rad", "rad/s"],
                      outputs=["angle", "rate", "command", "torque", "arm_angle", "arm_torque"],
                      output_units=["rad", "rad/s", "rad", "N*m", "rad", "N*m"])
    return Packed(ip=ip, fp=fp, n_states=1, state_names=["angle"], y0=[0.0], state_scales=[1e-7],  # 0.1 m lever
                  outputs=["angle", "rate", "command", "torque"], output_units=["rad", "rad/s", "rad", "N*m"])


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi = ip[e, IP_BI]
        bj = ip[e, IP_BJ]
        f = fp[e]
        w = axis_rate(kin, bi, bj, f[6:15], a)
        s = ip[e, IP_STATE]
        ydot[s] = w
        o = ip[e, IP_OUT]
        if ip[e, N_COMMON + 1] == 1:
            # hand-arm model: grip between the arms and the wheel, arms held to i
            pa, wa = y[s + 1], y[s + 2]
            T = f[31] * (pa - y[s]) + f[32] * (wa - w)
            Ta = f[29] * pa + f[30] * wa
            ydot[s + 1] = wa
            ydot[s + 2] = -(Ta + T) / f[28]
            add_torque(F, bj, T * a[0], T * a[1], T * a[2])
            add_torque(F, bi, Ta * a[0], Ta * a[1], Ta * a[2])
            eout[o] = y[s]
            eout[o + 1] = w
            eout[o + 2] = 0.0
            eout[o + 3] = T
            eout[o + 4] = pa
            eout[o + 5] = Ta
            continue
        cmd = f[26]
        m = ip[e, N_COMMON]
        if m >= 0:
            cmd += f[27] * u[m]
        T = f[24] * (cmd - y[s]) - f[25] * w
        axial_torque(F, bi, bj, T, a)
        eout[o] = y[s]
        eout[o + 1] = w
        eout[o + 2] = cmd
        eout[o + 3] = T


FAMILY = Family(name="hands", tags=("hands",), schema=HandsSpec, kernel=kernel, pack=pack,
                n_ip=2, n_fp=33, doc=__doc__)
