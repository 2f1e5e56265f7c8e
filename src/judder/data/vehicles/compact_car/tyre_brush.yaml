# Paper S's brush-and-ring tyre on a corner's wheel (`tire_model: brush`): the belt a body of its own
# on the rim through the sidewall (as tyre_ring.yaml, the ring from the .tir's FREQ_*/DAMP_*), the
# brush contact (tread elements with their own deflection states) on the belt. The brush data is the
# fit beside the .tir (<stem>.brush.yaml, written by judder tire fit). The grid in time keeps the
# file's 3 rows (the rows set the turn-slip moments; 2 rows moved the steering-wheel RMS by 6 %) and
# takes 24 elements a row for the file's 81: the judder run's responses within 0.8 / 0.6 / 2.4 % of
# the file's grid (docs/validation.md). The belt's mass is the .tir's, taken off the wheel body.
description: Brush-ring tyre, belt body on the rim through the sidewall, brush contact on the belt.

parameters:
  tir: null                     # the .tir file (ring data); its <stem>.brush.yaml the brush
  centre: null                  # the wheel centre (ground, design pose): the belt's centre of mass

bodies:
  belt:                         # mass and inertia: the .tir's (sidewall.belt_inertia: from_tir)
    com: ${centre}

elements:
  sidewall:                     # rim -> belt: in-plane x, z, windup; out-of-plane y, camber, yaw
    type: tire_ring
    i: ^wheel
    j: belt
    tir: ${tir}
    center: ^wheel.centre
    spin_axis: [0, 1, 0]
    forward: [1, 0, 0]
  tyre:                         # brush contact on the belt; vertical law softened for the ring in series
    type: tire_brush
    wheel: belt
    tir: ${tir}
    center: ^wheel.centre
    spin_axis: [0, 1, 0]
    forward: [1, 0, 0]
    elements: 24                # rows: the file's (3)
    ring_residual: true
    road: {type: flat, height_input: ^road}
