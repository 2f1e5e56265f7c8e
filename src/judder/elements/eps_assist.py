"""Electric power steering assist (EPS, pinion side of the torsion bar): torque sensor, stability
compensator, speed-scheduled boost map with a gradient limit, damping, inertia and return
compensation, the sampled-data controller's delay, a torque loop of finite bandwidth and the motor
reflected through the reduction gear.

Bodies: ``i`` the input shaft, ``j`` the pinion (the torsion bar's two ends: the frame
``position``/``orientation`` is the torsion bar's), ``housing`` the body carrying the motor's stator
and gear (the rack housing). The motor drives the pinion below the torsion bar, so the torsion bar
measures the driver's torque only (as in a column-assist EPS, whose torsion bar sits above its worm
wheel).

- torque sensor: T_s = -k_tb theta, theta the rotation of j relative to i about z (as the hydraulic
  valve's twist): positive when the input shaft leads the pinion about +z;
- stability compensator, a phase lead on the sensed torque (before the map, so its effect scales
  with the map's local gradient as the loop gain does): T_l = T_s (1 + s/w_z) / (1 + s/w_p), one
  state; unity at zero frequency, so the steady assist is the map's;
- boost map, gradient-limited: x(T) = G T (1 + (T/T_k)^2) up to the torque T* at which its slope
  G (1 + 3 (T*/T_k)^2) reaches ``max_gradient`` g_max, straight with slope g_max beyond (C1);
  A(T, v) = T_max tanh(s_a(v) x(T) / T_max): dA/dT <= s_a g_max everywhere. s_a(v) (``assist_scale``
  at ``speed_points``, linear between) schedules the assist by vehicle speed v: the housing's speed
  over the ground (smoothed below 0.1 m/s), or ``speed`` if given (a rig, a parked car);
- command T_c = T_max tanh((s_a x(T_l) - s_d(v) c_d w_p + J_ic a_m - k_r phi / (1 + (T_s/T_r)^2)) / T_max):
  damping compensation on the pinion rate w_p (scaled by ``damping_scale``), inertia compensation on
  the motor's acceleration a_m (a filtered derivative of its rate at ``inertia_filter``, one state),
  active return on the pinion angle phi (relative to the housing) fading with the driver's torque;
  one saturation: the motor's torque limit bounds the sum;
- sampled-data controller at ``sample_rate`` f_s (ZOH and one sample of computation): the delay
  1.5 / f_s as a first-order Pade (1 - s tau/2) / (1 + s tau/2), one state; without it continuous;
- torque loop: T' = 2 pi f_bw (T_c,delayed - T), the motor torque at the pinion T;
- motor and gear: the rotor's inertia reflected to the pinion J_r = N^2 J_m (``gear_ratio`` N,
  ``motor_inertia`` J_m) as internal states, rate w relative to the housing, coupled to the pinion
  through the gear's compliance (twist d, ``gear_stiffness``, ``gear_damping`` at the pinion):
      d' = w - w_p,   J_r w' = T - T_g - T_f(w),   T_g = k_g d + c_g (w - w_p)
  with T_f the motor and worm friction at the pinion (smooth Coulomb; with it the integrator tracks
  its slope in the Newton matrix, output ``friction_slope`` = dT_f/d(motor_rate)).

Why the compensator (docs/vehicle.md, "Electric power steering"): the assist acts as a stiffness
g k_tb on the motor-and-pinion mode (the reflected rotor on the mesh and torsion bar, 25-45 Hz); the
torque loop's lag and the sampling delay turn it into a negative damping ~ g k_tb (tau_bw + tau_d);
sliding friction adds none, so without a lead the loop limit-cycles once g passes ~3.

Loads: T_g about the axis on the pinion; -T + T_f on the housing (the stator's and the bearings'
reaction); the difference is the rotor's inertial torque.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator

from judder.elements._axial import axis_rate, smooth_coulomb
from judder.elements._geom import add_torque
from judder.elements.base import IP_BI, IP_BJ, IP_OUT, IP_STATE, N_COMMON, Family, Layout, Packed
from judder.elements.bushing import FRAME, frame_fp
from judder.elements.hydraulic_valve import twist
from judder.jit import njit
from judder.mbs.borrow import scratch
from judder.model.quantity import Q, RotDamping, RotStiffness, Torque, Velocity
from judder.model.schema import Orientation, PointRef, Strict

N_SPEED = 8          # speed-table points at most
V_SMOOTH = 0.1       # [m/s] the housing's speed sqrt(v^2 + V^2) - V: smooth through rest
ROW = Layout(frame=FRAME.size, frame_h=9, k_tb=1, gain=1, knee=1, t_max=1, g_max=1, c_d=1, wbw=1, J=1,
             k_g=1, c_g=1, t_f=1, w_s=1, ratio=1, tz=1, tp=1, tau_d=1, j_ic=1, w_ic=1, k_r=1, t_r=1,
             speed=1, n_v=1, v=N_SPEED, s_a=N_SPEED, s_d=N_SPEED, tf_off=1)
O_TFO = ROW.tf_off    # a torque added to the friction (the integrator's unit-force evaluation)
O_AI, O_AJ, O_AH = ROW.frame + FRAME.frame_i, ROW.frame + FRAME.frame_j, ROW.frame_h
(O_KTB, O_G, O_KN, O_TM, O_GM, O_CD, O_WBW, O_J, O_KG, O_CG, O_TF, O_WS, O_N, O_TZ, O_TP, O_TD, O_JIC,
 O_WIC, O_KR, O_TR, O_SPD, O_NV, O_V, O_SA, O_SD) = (
    ROW.k_tb, ROW.gain, ROW.knee, ROW.t_max, ROW.g_max, ROW.c_d, ROW.wbw, ROW.J, ROW.k_g, ROW.c_g, ROW.t_f,
    ROW.w_s, ROW.ratio, ROW.tz, ROW.tp, ROW.tau_d, ROW.j_ic, ROW.w_ic, ROW.k_r, ROW.t_r, ROW.speed, ROW.n_v,
    ROW.v, ROW.s_a, ROW.s_d)
OUTPUTS = ("sensed_torque", "command", "assist_torque", "motor_torque", "gear_torque", "pinion_rate",
           "motor_rate", "twist", "compensated_torque", "pinion_angle", "speed", "assist_scale")
UNITS = ("N*m", "N*m", "N*m", "N*m", "N*m", "rad/s", "rad/s", "rad", "N*m", "rad", "m/s", "")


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
    max_gradient: float = 1e9                      # the map's slope limit [-] (default: none)
    speed_points: list[Velocity] = [0.0]           # vehicle speeds of the schedule, ascending
    assist_scale: list[float] = [1.0]              # the map's factor at each speed
    damping_scale: list[float] = [1.0]             # the damping compensation's factor at each speed
    speed: Velocity | None = None                  # fixed vehicle speed (else the housing's)
    lead_zero: Q("frequency") | None = None        # stability compensator (None: none)
    lead_pole: Q("frequency") | None = None
    damping_compensation: RotDamping = 0.0         # at the pinion
    inertia_compensation: Q("inertia") = 0.0       # at the pinion, on the motor's acceleration
    inertia_filter: Q("frequency") = 50.0          # its derivative's filter
    return_gain: RotStiffness = 0.0                # active return, on the pinion angle
    return_fade_torque: Torque = 1.0               # halved at this sensed torque
    sample_rate: Q("frequency") | None = None      # controller rate (None: continuous)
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
        if not self.max_gradient >= self.assist_gain:
            raise ValueError(f"max_gradient ({self.max_gradient:g}) must be at least assist_gain ({self.assist_gain:g})")
        n = len(self.speed_points)
        if not (1 <= n <= N_SPEED and len(self.assist_scale) == n and len(self.damping_scale) == n):
            raise ValueError(f"speed_points, assist_scale and damping_scale need the same length, 1 to {N_SPEED}")
        if any(b <= a for a, b in zip(self.speed_points, self.speed_points[1:])):
            raise ValueError("speed_points must be ascending")
        if min(self.assist_scale) < 0 or min(self.damping_scale) < 0:
            raise ValueError("assist_scale and damping_scale must not be negative")
        if (self.lead_zero is None) != (self.lead_pole is None):
            raise ValueError("lead_zero and lead_pole go together")
        if self.lead_zero is not None and not 0 < self.lead_zero < self.lead_pole:
            raise ValueError("the lead needs 0 < lead_zero < lead_pole")
        if self.sample_rate is not None and not self.sample_rate > 0:
            raise ValueError("sample_rate must be positive")
        if not (self.inertia_compensation >= 0 and self.inertia_filter > 0 and self.return_gain >= 0
                and self.return_fade_torque > 0):
            raise ValueError("inertia_compensation and return_gain must not be negative, their filter/fade positive")
        return self

    def reflected_inertia(self) -> float:
        return self.gear_ratio ** 2 * self.motor_inertia


@njit(inline="always")
def _shape(ts, gain, knee, g_max):
    """x(T): G T (1 + (T/T_k)^2), straight at slope g_max past T* (module docstring)."""
    r2 = (g_max / gain - 1.0) / 3.0 if gain > 0.0 else 0.0
    t_star = knee * math.sqrt(max(r2, 0.0))
    a = abs(ts)
    if a <= t_star:
        r = ts / knee
        return gain * ts * (1.0 + r * r)
    x_star = gain * t_star * (1.0 + r2)
    return math.copysign(x_star + g_max * (a - t_star), ts)


@njit(inline="always")
def boost(ts, gain, knee, t_max, g_max=1e9, scale=1.0):
    """The steady assist map A(T_s) at the speed factor ``scale`` (module docstring); from Python too."""
    return t_max * math.tanh(scale * _shape(ts, gain, knee, g_max) / t_max)


@njit(inline="always")
def _interp(v, f, o_v, o_s, n):
    """Piecewise-linear table f[o_s:o_s+n] at speeds f[o_v:o_v+n], held flat outside."""
    if v <= f[o_v] or n == 1:
        return f[o_s]
    for k in range(1, n):
        if v <= f[o_v + k]:
            u = (v - f[o_v + k - 1]) / (f[o_v + k] - f[o_v + k - 1])
            return f[o_s + k - 1] + u * (f[o_s + k] - f[o_s + k - 1])
    return f[o_s + n - 1]


def _pad(v):
    return list(v) + [v[-1]] * (N_SPEED - len(v))


def pack(spec: EpsAssistSpec, ctx) -> Packed:
    lead = spec.lead_zero is not None
    A = spec.orientation.matrix() if spec.orientation is not None else np.eye(3)
    fp = ROW.row(frame=frame_fp(spec, ctx), frame_h=ctx.local_frame(spec.housing, A), k_tb=spec.torsion_bar_rate,
                 gain=spec.assist_gain, knee=spec.knee_torque, t_max=spec.max_torque, g_max=spec.max_gradient,
                 c_d=spec.damping_compensation, wbw=2 * math.pi * spec.bandwidth, J=spec.reflected_inertia(),
                 k_g=spec.gear_stiffness, c_g=spec.gear_damping, t_f=spec.friction_torque, w_s=spec.velocity_scale,
                 ratio=spec.gear_ratio,
                 tz=1 / (2 * math.pi * spec.lead_zero) if lead else 1e-3,
                 tp=1 / (2 * math.pi * spec.lead_pole) if lead else 1e-3,
                 tau_d=1.5 / spec.sample_rate if spec.sample_rate else 0.0,
                 j_ic=spec.inertia_compensation, w_ic=2 * math.pi * spec.inertia_filter, k_r=spec.return_gain,
                 t_r=spec.return_fade_torque, speed=-1.0 if spec.speed is None else spec.speed,
                 n_v=len(spec.speed_points), v=_pad(spec.speed_points), s_a=_pad(spec.assist_scale),
                 s_d=_pad(spec.damping_scale), tf_off=0.0)
    # with friction, the integrator tracks its slope in the Newton matrix (Packed.tangent): it falls
    # from T_f/w_s to almost nothing as the motor breaks away; F = T_f(motor_rate), no slope in a
    # position (-1)
    fric = spec.friction_torque > 0
    outputs = list(OUTPUTS) + (["friction_slope"] if fric else [])
    units = list(UNITS) + (["N*m*s/rad"] if fric else [])
    return Packed(ip=[0, int(fric)], fp=fp, n_states=6,
                  state_names=["gear_twist", "motor_rate", "motor_torque", "lead_state", "delay_state", "accel_filter"],
                  y0=[0.0] * 6, state_units=["rad", "rad/s", "N*m", "N*m", "N*m", "rad/s"],
                  state_typical=[1.0, 1.0, 10.0, 1.0, 10.0, 1.0], state_scales=[1e-7, 1e-6, 1e-5, 1e-5, 1e-5, 1e-6],
                  extra_bodies=[spec.housing], body_slots=[0], outputs=outputs, output_units=units,
                  tangent=(1, 6, 6, -1, 12, O_TFO) if fric else None)


@njit(cache=False)
def kernel(t, y, u, ip, fp, tab, kin, F, ydot, eout):
    a = scratch(3)
    for e in range(ip.shape[0]):
        bi, bj, bh = ip[e, IP_BI], ip[e, IP_BJ], ip[e, N_COMMON]
        f = fp[e]
        th = twist(kin, bi, bj, fp, e, O_AI, O_AJ)
        ts = -f[O_KTB] * th
        wp = -axis_rate(kin, bj, bh, f[O_AJ:O_AJ + 9], a)      # a: the pinion's z in ground
        phi = twist(kin, bh, bj, fp, e, O_AH, O_AJ)            # pinion angle in the housing
        k = ip[e, IP_STATE]
        d, w, T, xl, z, s = y[k], y[k + 1], y[k + 2], y[k + 3], y[k + 4], y[k + 5]
        if f[O_SPD] >= 0.0:
            v = f[O_SPD]
        else:
            v2 = kin[bh, 12] ** 2 + kin[bh, 13] ** 2 + kin[bh, 14] ** 2
            v = math.sqrt(v2 + V_SMOOTH * V_SMOOTH) - V_SMOOTH
        n = int(f[O_NV])
        sa = _interp(v, f, O_V, O_SA, n)
        sd = _interp(v, f, O_V, O_SD, n)
        tl = xl + (f[O_TZ] / f[O_TP]) * (ts - xl)                # lead: (1 + s tz) / (1 + s tp)
        acc = f[O_WIC] * (w - s)                                 # motor acceleration, filtered
        rt = ts / f[O_TR]
        raw = (sa * _shape(tl, f[O_G], f[O_KN], f[O_GM]) - sd * f[O_CD] * wp + f[O_JIC] * acc
               - f[O_KR] * phi / (1.0 + rt * rt))
        cmd = f[O_TM] * math.tanh(raw / f[O_TM])
        if f[O_TD] > 0.0:                                        # the sampled controller's delay (Pade)
            cd = 2.0 * z - cmd
            ydot[k + 4] = 2.0 * (cmd - z) / f[O_TD]
        else:
            cd = cmd
            ydot[k + 4] = f[O_WBW] * (cmd - z)                   # unused: follows the command
        tg = f[O_KG] * d + f[O_CG] * (w - wp)
        tf = smooth_coulomb(w, f[O_TF], f[O_WS]) + f[O_TFO]
        ydot[k] = w - wp
        ydot[k + 1] = (T - tg - tf) / f[O_J]
        ydot[k + 2] = f[O_WBW] * (cd - T)
        ydot[k + 3] = (ts - xl) / f[O_TP]
        ydot[k + 5] = acc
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
        eout[o + 8] = tl
        eout[o + 9] = phi
        eout[o + 10] = v
        eout[o + 11] = sa
        if ip[e, N_COMMON + 1]:          # dT_f / d(motor_rate), motor_rate = N w
            thw = math.tanh(w / f[O_WS])
            eout[o + 12] = f[O_TF] / f[O_WS] * (1.0 - thw * thw) / f[O_N]


FAMILY = Family(name="eps_assist", tags=("eps_assist",), schema=EpsAssistSpec, kernel=kernel, pack=pack,
                n_ip=2, n_fp=ROW.size, doc=__doc__)
