"""Test rigs, beside the maneuvers: each puts a subsystem on a virtual test bench and runs it with
the core's statics and integrator. ``bushing`` (one-axis sine and quasi-static tests of a bushing,
paper J Table 1), ``tire_dynamic`` (a tyre on a hub over a flat track: slip steps, vertical sine),
``kinematics`` (the suspension and steering kinematics of a car's front corners)."""
