# Quarter car: a sprung mass (a quarter of a compact car body) on a suspension spring and damper,
# an unsprung mass (wheel, brake, knuckle, half of the links) on a point-follower tyre.
# Both masses move vertically only (translational joints). Numbers and their reasons:
# docs/data-sources.md, section "Quarter car example".
name: quarter_car
description: Two-mass quarter-car model driven by road height under the tyre.

parameters:
  sprung_mass: 350 kg
  unsprung_mass: 40 kg
  spring_rate: 25 kN/m
  damping: 1.5 kN*s/m
  tyre_rate: 200 kN/m
  tyre_damping: 100 N*s/m

bodies:
  body:
    mass: ${sprung_mass}
    inertia: [120 kg*m^2, 100 kg*m^2, 150 kg*m^2]   # locked by the joint; any positive values do
    com: [0, 0, 0.60 m]
    markers:
      top_mount: {position: [0, 0, 0.65 m]}
  wheel:
    mass: ${unsprung_mass}
    inertia: [1.2 kg*m^2, 2.0 kg*m^2, 1.2 kg*m^2]
    com: [0, 0, 0.30 m]
    markers:
      centre: {position: [0, 0, 0.30 m]}
      spring_seat: {position: [0, 0, 0.35 m]}

inputs:
  road:
    dimension: length
    signal: {type: step, time: 0.5 s, before: 0, after: 10 mm, rise: 10 ms}   # a 10 mm ramp-step

elements:
  body_guide:            # the body moves only vertically
    type: joint
    kind: translational
    i: ground
    j: body
    position: [0, 0, 0.60 m]
    stiffness: 1e9 N/m          # stiff enough that the guide's own modes of this heavy body lie
    rot_stiffness: 1e9 N*m/rad  # far above the suspension's (about 400 Hz; see docs/data-sources.md)
  wheel_guide:           # the wheel moves only vertically relative to the body
    type: joint
    kind: translational
    i: body
    j: wheel
    position: [0, 0, 0.30 m]
  spring:
    type: spring_damper
    i: body
    j: wheel
    point_i: body.top_mount
    point_j: wheel.spring_seat
    stiffness: ${spring_rate}
    preload: 3432.3275 N       # sprung weight 350 kg * 9.80665 m/s^2: static equilibrium at the design pose
  damper:
    type: spring_damper
    i: body
    j: wheel
    point_i: body.top_mount
    point_j: wheel.spring_seat
    damping: ${damping}
  tyre:
    type: road_spring
    body: wheel
    point: wheel.centre
    stiffness: ${tyre_rate}
    damping: ${tyre_damping}
    free_length: 0.319122968 m  # 0.30 m + (350 + 40) kg * g / 200 kN/m: loaded at the design pose
    input: road

sensors:
  body_acc:
    type: marker
    body: body
    point: body.top_mount
    quantities: [pos, vel, acc]
  wheel_acc:
    type: marker
    body: wheel
    point: wheel.centre
    quantities: [pos, vel, acc]
  spring:
    type: element
    element: spring
  damper:
    type: element
    element: damper
  tyre:
    type: element
    element: tyre

simulation:
  t_end: 3 s
  step: 0.5 ms
  output_rate: 1 kHz
  method: bdf2
