"""Small steering models for the element tests (rack and pinion, shafts with universal joints)."""

from __future__ import annotations

import numpy as np

from judder.mbs.compile import compile_model
from judder.model.schema import Model

RP = 0.016606


def rack_pinion(mesh=None, joint_damping=True, rack_v=0.0, extra=None, inputs=None, J_pinion=2.0 * RP ** 2,
                sensors=None):
    """Pinion (about z) on a revolute to ground, rack (along x) on a translational joint to ground,
    meshing at the origin."""
    jd = {} if joint_damping else {"damping": 0.0, "rot_damping": 0.0}
    els = {
        "pj": {"type": "joint", "kind": "revolute", "i": "ground", "j": "pinion", "position": [0, 0, 0], **jd},
        "rj": {"type": "joint", "kind": "translational", "i": "ground", "j": "rack", "position": [0, 0, 0],
               "orientation": {"z_axis": [1, 0, 0]}, **jd},
        "rp": {"type": "rack_pinion", "i": "pinion", "j": "rack", "position": [0, 0, 0],
               "orientation": {"z_axis": [0, 0, 1], "x_axis": [1, 0, 0]}, **(mesh or {})},
    }
    els.update(extra or {})
    sens = {"rp": {"type": "element", "element": "rp"}}
    sens.update(sensors or {})
    return compile_model(Model.model_validate({
        "gravity": [0, 0, 0],
        "bodies": {"pinion": {"mass": 0.5, "inertia": [3e-4, 3e-4, J_pinion], "com": [0, 0, 0]},
                   "rack": {"mass": 3.0, "inertia": [0.05, 0.05, 0.002], "com": [0, 0, 0],
                            "velocity": [rack_v, 0, 0]}},
        "inputs": inputs or {}, "elements": els, "sensors": sens}))


def mesh_state(cm, theta=0.0, x=0.0, w=0.0, v=0.0):
    """The state of ``rack_pinion``'s model with the pinion angle, rack travel and their rates set."""
    y = cm.y0.copy()
    y[cm.state_index("rp.theta")] = theta
    y[cm.state_index("rack.r_x")] = x
    y[cm.state_index("rack.v_x")] = v
    y[cm.state_index("pinion.w_z")] = w
    return y


def outputs(cm, name, t, y):
    e = next(e for e in cm.elements if e.name == name)
    return dict(zip(e.output_names, cm.element_outputs(t, y)[e.outputs]))


def joint_energy(cm, t, y):
    """Elastic energy of the undamped joints from their outputs (force -k x, product torque -k_r c)."""
    from judder.elements.joint import KINDS
    eo = cm.element_outputs(t, y)
    E = 0.0
    for e in cm.elements:
        if e.family != "joint":
            continue
        s = cm.model.elements[e.name]
        trans, pairs = KINDS[s.kind]
        o = eo[e.outputs]
        E += sum(0.5 * o[k] ** 2 / s.stiffness for k in range(3) if trans[k])
        E += sum(0.5 * o[3 + m] ** 2 / s.rot_stiffness for m in range(len(pairs)))
    return float(E)


def cardan(beta, w=10.0):
    """Input shaft along x (heavy, spinning at w), output shaft at angle beta in the x-y plane, joined
    by a universal joint at the origin; revolute bearings to ground."""
    d2 = [np.cos(beta), np.sin(beta), 0.0]
    return compile_model(Model.model_validate({
        "gravity": [0, 0, 0],
        "bodies": {
            "s1": {"mass": 1.0, "inertia": [50.0, 30.0, 30.0], "com": [-0.2, 0, 0],
                   "angular_velocity": [w, 0, 0]},
            "s2": {"mass": 0.5, "inertia": [1e-3, 5e-3, 5e-3], "com": [0.2 * d2[0], 0.2 * d2[1], 0],
                   "orientation": {"z_axis": [0, 0, 1], "x_axis": d2}}},
        "elements": {
            "b1": {"type": "joint", "kind": "revolute", "i": "ground", "j": "s1", "position": [-0.2, 0, 0],
                   "orientation": {"z_axis": [1, 0, 0]}},
            "b2": {"type": "joint", "kind": "revolute", "i": "ground", "j": "s2",
                   "position": [0.4 * d2[0], 0.4 * d2[1], 0], "orientation": {"z_axis": d2}},
            # the cross keeps x (on s1) perpendicular to y (on s2): the s1 yoke starts along z, the s2
            # yoke along z x d2, both perpendicular to their shafts
            "u": {"type": "joint", "kind": "universal", "i": "s1", "j": "s2", "position": [0, 0, 0],
                  "orientation": {"z_axis": [-d2[0], -d2[1], 0.0], "x_axis": [0, 0, 1]}},
        }}))
