# Example study: paper J's 4-factor response-surface workflow (25-run CCD, alpha = sqrt(2)).
#
# The evaluator is a STAND-IN for trying the workflow: it returns paper J's own fitted surface
# (Eq. 16) at the parameters it is given. It is not vehicle physics. When the vehicle simulator
# arrives, point `evaluator` at it (same f(params) -> responses interface) and the factors' paths
# at real model parameters.
name: paper-j-standin
description: >
  Four front-suspension factors of paper J Table 4 (G-bush, rack-housing mount and A-bush hardness,
  damper characteristic) on a 25-run central composite design; the response is the steering-wheel
  RMS acceleration from a stand-in analytic evaluator (paper J Eq. 16), not from a simulation.
evaluator: "judder.doe.testfunctions:paper_j_surrogate"
responses:
  - name: rms_accel
    goal: minimize
    unit: mm/s^2
    label: steering-wheel RMS lateral acceleration (stand-in)
factors:
  - name: DV1
    label: hardness of G-bush
    paths: [front.g_bush.stiffness_scale]
    low: 60
    high: 70
    unit: null
    transform: shore          # stiffness multiplier = E(S)/E(65) by Gent's relation
    base: 1.0
    base_dimension: dimensionless
  - name: DV3
    label: hardness of rack-housing mount bush
    paths: [front.rack_mount.stiffness_scale]
    low: 70
    high: 90
    transform: shore
    base: 1.0
    base_dimension: dimensionless
  - name: DV4
    label: hardness of A-bush
    paths: [front.a_bush.stiffness_scale]
    low: 65
    high: 75
    transform: shore
    base: 1.0
    base_dimension: dimensionless
  - name: DV6
    label: damper characteristic (extension and compression scaled together)
    paths: [front.damper.c_extension, front.damper.c_compression]
    low: 0.9
    high: 1.1
    transform: scale
    base: {front.damper.c_extension: "1.655 kN*s/m", front.damper.c_compression: "0.82 kN*s/m"}
    base_dimension: damping
design:
  type: ccd
  alpha: orthogonal           # = sqrt(2) for 16 factorial + 8 axial + 1 centre
  center: 1
steps: [screen, fit, optimize, verify]
fit:
  model: quadratic
optimize:
  region: cube
  starts: 10
  seed: 0
execution:
  workers: 2
