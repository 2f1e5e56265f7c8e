"""Small models for the core tests, built from Python (no YAML)."""

from __future__ import annotations

import numpy as np

from judder.model.schema import Model


def quarter_car(ms=300.0, mu=40.0, ks=25000.0, cs=1500.0, kt=200000.0, ct=0.0) -> Model:
    return Model.model_validate({
        "name": "quarter_car_test",
        "bodies": {"body": {"mass": ms, "inertia": [10, 10, 10], "com": [0, 0, 0.6]},
                   "wheel": {"mass": mu, "inertia": [1, 1, 1], "com": [0, 0, 0.3]}},
        "inputs": {"road": {"dimension": "length"}},
        "elements": {
            "spring": {"type": "spring_damper", "i": "wheel", "j": "body", "point_i": [0, 0, 0.3],
                       "point_j": [0, 0, 0.6], "stiffness": ks, "damping": cs},
            "g1": {"type": "joint", "kind": "translational", "i": "ground", "j": "body", "position": [0, 0, 0.6]},
            "g2": {"type": "joint", "kind": "translational", "i": "body", "j": "wheel", "position": [0, 0, 0.3]},
            "tyre": {"type": "road_spring", "body": "wheel", "point": [0, 0, 0.3], "stiffness": kt, "damping": ct,
                     "input": "road", "free_length": 0.3, "lift_off": False}},
        "sensors": {"b": {"type": "marker", "body": "body", "point": [0, 0, 0.6]},
                    "w": {"type": "marker", "body": "wheel", "point": [0, 0, 0.3]}},
    })


def chain(n=10, gravity=(0.0, 0.0, -9.80665), k=2e4, kr=2e3, c=0.0, cr=0.0, w0=(0.0, 0.0, 0.0),
          v0=(0.0, 0.0, 0.0), anchored=True, spin=0.0) -> Model:
    """Bodies in a line along x, each joined to the next by an anisotropic bushing; the first to
    ground when ``anchored``."""
    bodies, elements = {}, {}
    for k_ in range(n):
        bodies[f"b{k_}"] = {"mass": 1.0 + 0.2 * k_, "inertia": [0.02 + 0.002 * k_, 0.03, 0.04 + 0.001 * k_],
                            "com": [0.2 * k_ + 0.1, 0.0, 0.0],
                            "velocity": list(v0), "angular_velocity": [spin * (k_ % 3), 0.0, 0.0]}
    for k_ in range(n):
        if k_ == 0 and not anchored:
            continue
        i = "ground" if k_ == 0 else f"b{k_ - 1}"
        elements[f"bush{k_}"] = {
            "type": "bushing", "i": i, "j": f"b{k_}", "position": [0.2 * k_, 0.0, 0.0],
            "orientation": {"rpy": [0.1 * k_, 0.2, -0.15 * k_]},
            "stiffness": [k, 0.7 * k, 1.3 * k], "rot_stiffness": [kr, 0.5 * kr, 1.5 * kr],
            "damping": [c, c, c], "rot_damping": [cr, cr, cr]}
    bodies["b0"]["angular_velocity"] = list(w0)
    return Model.model_validate({"name": "chain", "gravity": list(gravity), "bodies": bodies,
                                 "elements": elements})


def kinetic_energy(cm, y) -> float:
    E = 0.0
    bp = cm.M.bodies
    for b in range(cm.nb):
        o = 13 * b
        m = bp[b, 0]
        J = bp[b, 1:10].reshape(3, 3)
        v = y[o + 7:o + 10]
        w = y[o + 10:o + 13]
        E += 0.5 * m * v @ v + 0.5 * w @ J @ w
    return float(E)


def bushing_energy(cm, t, y) -> float:
    """Elastic energy 1/2 x^T K x of every linear bushing (deflections from its outputs)."""
    eo = cm.element_outputs(t, y)
    E = 0.0
    for e in cm.elements:
        if e.family == "bushing":
            spec = cm.model.elements[e.name]
            K, _ = spec.matrices()
            x = eo[e.outputs][6:12]
            E += 0.5 * x @ K @ x
    return float(E)


def potential_gravity(cm, y) -> float:
    g = np.asarray(cm.model.gravity)
    bp = cm.M.bodies
    return float(sum(-bp[b, 0] * g @ y[13 * b:13 * b + 3] for b in range(cm.nb)))
