"""Electric power steering assist (EPS, pinion side of the torsion bar): torque sensor, boost map,
motor reflected through the reduction gear, torque loop of finite bandwidth, damping compensation.

Bodies: ``i`` the input shaft, ``j`` the pinion (the torsion bar's two ends, either way round: the
frame ``position``/``orientation`` is the torsion bar's), ``housing`` the body carrying the motor's
stator and gear (the rack housing). The motor drives the pinion below the torsion bar, so the
torsion bar measures the driver's torque only (as a column-assist EPS, whose torsion bar sits
above its worm wheel; here the template's one torsion bar is the valve's, between input shaft and
pinion).

- torque sensor: T_s = -k_tb theta, theta the rotation of j relative to i about z (as the hydraulic
  valve's twist): positive when the input shaft leads the pinion about +z;
- boost map: A(T_s) = T_max tanh(x / T_max), x = G T_s (1 + (T_s / T_k)^2): no deadband, gain G on
  centre rising with torque, saturating at the motor's maximum torque at the pinion T_max;
- command T_c = A(T_s) - c_d w_p (damping compensation, w_p the pinion rate relative to the housing
  about the axis), vehicle-speed scaling and the return and inertia compensations are left out;
- torque loop: T' = 2 pi f_bw (T_c - T), the motor torque at the pinion T a first-order lag (the
  current loop and the sampled-data controller, 1-2 kHz, are lumped into it: continuous);
- motor and gear: the rotor's inertia reflected to the pinion J_r = N^2 J_m (``gear_ratio`` N,
  ``motor_inertia`` J_m) as an internal state, rate w relative to the housing, coupled to the pinion
  through the gear's compliance (twist d, ``gear_stiffness``, ``gear_damping`` at the pinion):
      d' = w - w_p,   J_r w' = T - T_g - T_f(w),   T_g = k_g d + c_g (w - w_p)
  with T_f the motor and worm friction at the pinion (smooth Coulomb). States, not a body: the
  steering's bodies stay the manual car's, and the gear's compliance (the worm mesh and the motor
  coupling) keeps the reflected inertia, 30-100 times the pinion's, off the rack above its mode.

Loads: T_g about the axis on the pinion; -T + T_f on the housing (the stator's and the bearings'
reaction); the difference is the rotor's inertial torque.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numba import njit
from pydantic import model_validator

from judder.elements._axial import axis_rate, smooth_coulomb
from judder.elements._geom import add_torque
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Layout, Packed
from judder.elements.bushing import FRAME, frame_fp
from judder.elements.hydraulic_valve import twist
from judder.model.quantity import Q, RotDamping, RotStiffness, Torque
from judder.model.schema import Orientation, PointRef, Strict

ROW = Layout(frame=FRAME.size, k_tb=1, gain=1, knee=1, t_max=1, c_d=1, wbw=1, J=1, k_g=1, c_g=1,
             t_f=1, w_s=1, ratio=1)
O_AI, O_AJ = ROW.frame + FRAME.frame_i, ROW.frame + FRAME.frame_j
O_KTB, O_G, O_KN, O_TM, O_CD, O_WBW, O_J, O_KG, O_CG, O_TF, O_WS, O_N = (
    ROW.k_tb, ROW.gain, ROW.knee, ROW.t_max, ROW.c_d, ROW.wbw, ROW.J, ROW.k_g, ROW.c_g, ROW.t_f, ROW.w_s, ROW.ratio)
OUTPUTS = ("sensed_torque", "command", "assist_torque", "motor_torque", "gear_torque", "pinion_rate",
           "motor_rate", "twist")
UNITS = ("N*m", "N*m", "N*m", "N*m", "N*m", "rad/s", "rad/s", "rad")


class EpsAssistSpec(Strict):
    type: Literal["eps_assist"]
    i: str
    j: str
    housing: str
    position: PointRef
    orientation: Orientation | None = None
    torsion_bar_rate: RotStiffness                 # the sensor: the torsion bar's stiffness
    assist_gain: float = 1.5                       # d assist / d sensed torque on centre [-]
    knee_torque: Torque = 1.5                      # the gain has doubled at this sensed torque
    max_torque: Torque = 50.0                      # motor torque at the pinion (after the gear)
    damping_compensation: RotDamping = 0.0         # at the pinion
    bandwidth: Q("frequency") = 80.0               # torque loop, first order [Hz]
    gear_ratio: float = 18.0
    motor_inertia: Q("inertia") = 1e-4
    gear_stiffness: RotStiffness = 1.5e4           # at the pinion
    gear_damping: RotDamping = 5.0
    friction_torque: Torque = 0.0                  # motor and worm, at the pinion
    velocity_scale: Q("angular_velocity") = 0.05

    @model_validator(mode="after")
    def _check(self):
        if not (self.torsion_bar_rate > 0 and self.knee_torque > 0 and self.max_torque > 0):
            raise ValueError("torsion_bar_rate, knee_torque and max_torque must be positive")
        if not (self.assist_gain >= 0 and self.damping_compensation >= 0 and self.friction_torque >= 0):
            raise ValueError("assist_gain, damping_compensation and friction_torque must not be negative")
        if not (self.bandwidth > 0 and self.gear_ratio > 0 and self.motor_inertia > 0):
            raise ValueError("bandwidth, gear_ratio and motor_inertia must be positive")
        if not (self.gear_stiffness > 0 and self.gear_damping >= 0 and self.velocity_scale > 0):
            raise ValueError("gear_stiffness and velocity_scale must be positive, gear_damping not negative")
        return self

    def reflected_inertia(self) -> float:
        return self.gear_ratio ** 2 * self.motor_inertia


@njit(inline="always")
def boost(ts, gain, knee, t_max):
    """The assist map A(T_s) (module docstring), also callable from Python."""
    r = ts / knee
    return t_max * math.tanh(gain * ts * (1.0 + r * r) / t_max)


def pack(spec: EpsAssistSpec, ctx) -> Packed:
    fp = ROW.row(frame=frame_fp(spec, ctx), k_tb=spec.torsion_bar_rate, gain=spec.assist_gain,
                 knee=spec.knee_torque, t_max=spec.max_torque, c_d=spec.damping_compensation,
                 wbw=2 * math.pi * spec.bandwidth, J=spec.reflected_inertia(), k_g=spec.gear_stiffness,
                 c_g=spec.gear_damping, t_f=spec.friction_torque, w_s=spec.velocity_scale, ratio=spec.gear_ratio)
    return Packed(ip=[0], fp=fp, n_states=3, state_names=["gear_twist", "motor_rate", "motor_torque"],
                  y0=[0.0, 0.0, 0.0], state_units=["rad", "rad/s", "N*m"], state_typical=[1.0, 1.0, 10.0],
                  state_scales=[1e-7, 1e-6, 1e-5], extra_bodies=[spec.housing], body_slots=[0],
                  outputs=list(OUTPUTS), output_units=list(UNITS))


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = np.empty(3)
    for e in range(ip.shape[0]):
        bi, bj, bh = ip[e, IP_BI], ip[e, IP_BJ], ip[e, N_COMMON]
        f = fp[e]
        th = twist(kin, bi, bj, fp, e, O_AI, O_AJ)
        ts = -f[O_KTB] * th
        wp = -axis_rate(kin, bj, bh, f[O_AJ:O_AJ + 9], a)      # a: the pinion's z in ground
        k = ip[e, IP_STATE]
        d, w, T = y[k], y[k + 1], y[k + 2]
        cmd = boost(ts, f[O_G], f[O_KN], f[O_TM]) - f[O_CD] * wp
        tg = f[O_KG] * d + f[O_CG] * (w - wp)
        tf = smooth_coulomb(w, f[O_TF], f[O_WS])
        ydot[k] = w - wp
        ydot[k + 1] = (T - tg - tf) / f[O_J]
        ydot[k + 2] = f[O_WBW] * (cmd - T)
        add_torque(F, bj, tg * a[0], tg * a[1], tg * a[2])
        r = tf - T
        add_torque(F, bh, r * a[0], r * a[1], r * a[2])
        o = ip[e, IP_OUT]
        eout[o] = ts
        eout[o + 1] = cmd
        eout[o + 2] = T
        eout[o + 3] = T / f[O_N]
        eout[o + 4] = tg
        eout[o + 5] = wp
        eout[o + 6] = w * f[O_N]
        eout[o + 7] = th


FAMILY = Family(name="eps_assist", tags=("eps_assist",), schema=EpsAssistSpec, kernel=kernel, pack=pack,
                n_ip=1, n_fp=ROW.size, doc=__doc__)
