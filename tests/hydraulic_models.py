"""Small hydraulic models for the tests: cylinders and chambers on free bodies (no gravity)."""

from __future__ import annotations

from judder.model.schema import Model

A = 8e-4          # m^2 (8 cm^2)
B = 1.2e9         # Pa
V = 1.8e-4        # m^3 (180 cm^3)


def body(mass, com, v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0)):
    return {"mass": mass, "inertia": [0.02 * mass, 0.03 * mass, 0.025 * mass], "com": list(com),
            "velocity": list(v), "angular_velocity": list(w)}


def shared_chamber(grouped: str = "auto") -> Model:
    """Three bodies on two cylinders sharing chamber ``ch`` (4 bodies through the chamber, ground
    included), the second cylinder's rod side in chamber ``ch2`` joined to ``ch`` by an orifice:
    the chamber spans its cylinders' bodies, the cylinders read its pressure, and the two chambers
    read each other's (one block of two states in the Newton solve)."""
    return Model.model_validate({
        "name": "shared_chamber", "gravity": [0, 0, 0],
        "bodies": {"a": body(3.0, (0.0, 0.0, 0.5), (0.1, -0.2, 0.3), (0.5, -1.0, 2.0)),
                   "b": body(5.0, (0.1, 0.2, 1.0), (-0.3, 0.1, 0.2), (1.5, 0.3, -0.7)),
                   "c": body(2.0, (0.3, -0.1, 1.4), (0.2, 0.4, -0.1), (-0.4, 0.8, 0.6))},
        "elements": {
            "cyl1": {"type": "hydraulic_cylinder", "i": "ground", "j": "a", "point_i": [0.0, 0.0, 0.0],
                     "point_j": [0.02, 0.01, 0.45], "area": "8 cm^2", "chamber": "ch"},
            "cyl2": {"type": "hydraulic_cylinder", "i": "b", "j": "c", "point_i": [0.12, 0.18, 1.05],
                     "point_j": [0.28, -0.05, 1.35], "area": "5 cm^2", "chamber": "ch", "opposite": "ch2",
                     "opposite_area": "3 cm^2"},
            "ch": {"type": "hydraulic_chamber", "volume": "180 cm^3", "bulk_modulus": "1.2 GPa",
                   "leakage": "1e-12 m^3/s/Pa", "tank_pressure": "0.2 MPa", "pressure": "3 MPa",
                   "orifices": {"ch2": "2e-12 m^3/s/Pa"}},
            "ch2": {"type": "hydraulic_chamber", "volume": "60 cm^3", "bulk_modulus": "0.9 GPa",
                    "pressure": "1.5 MPa"},
            # a spring between a and b: a body pair coupled outside the hydraulics
            "spring": {"type": "spring_damper", "i": "a", "j": "b", "point_i": [0.0, 0.0, 0.6],
                       "point_j": [0.1, 0.2, 0.9], "stiffness": 2e4, "damping": 50.0},
        },
    })


def mass_on_cylinder(mass=50.0, leakage=0.0, v0=0.1) -> Model:
    """A mass on a vertical cylinder from ground, its chamber sealed (or leaking to the tank)."""
    return Model.model_validate({
        "name": "mass_on_cylinder", "gravity": [0, 0, 0],
        "bodies": {"m": body(mass, (0.0, 0.0, 0.5), (0.0, 0.0, v0))},
        "elements": {
            "cyl": {"type": "hydraulic_cylinder", "i": "ground", "j": "m", "point_i": [0, 0, 0],
                    "point_j": [0, 0, 0.5], "area": A, "chamber": "ch"},
            "ch": {"type": "hydraulic_chamber", "volume": V, "bulk_modulus": B, "leakage": leakage}},
        "sensors": {"cyl": {"type": "element", "element": "cyl"}, "ch": {"type": "element", "element": "ch"},
                    "m": {"type": "body", "body": "m"}},
        "simulation": {"t_end": 0.1, "step": 1e-4, "output_rate": 10000},
    })


def leaking_chamber(G=1e-12, p0=5e6) -> Model:
    """A chamber with no pistons leaking to the tank (a free body so the model has one)."""
    return Model.model_validate({
        "name": "leak", "gravity": [0, 0, 0], "bodies": {"m": body(1.0, (0, 0, 0))},
        "elements": {"ch": {"type": "hydraulic_chamber", "volume": V, "bulk_modulus": B, "leakage": G,
                            "pressure": p0, "tank_pressure": "0.1 MPa"}},
        "sensors": {"ch": {"type": "element", "element": "ch"}},
    })
