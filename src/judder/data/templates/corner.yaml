# A vertically guided wheel corner on a body outside the template (^chassis): the unsprung mass on a
# translational joint, a coil spring and a damper to the chassis, a point-follower tyre on its own
# road input. Written for the left side (y > 0); instantiate with `mirror: y` for the right side.
# Numbers as in the quarter-car example (docs/data-sources.md, "Quarter car example").
description: Quarter-car corner with its own road input.

parameters:
  y: 0.75 m                 # lateral position of the wheel centre (half track)
  x: 0 m
  wheel_mass: 40 kg
  spring_rate: 25 kN/m
  spring_preload: 0 N       # compression at the design pose
  damping: 1.5 kN*s/m
  tyre_rate: 200 kN/m
  tyre_damping: 100 N*s/m
  tyre_free_length: 0.30 m  # the tyre is unloaded at the design pose unless this is raised
  top_mount_z: 0.65 m

bodies:
  wheel:
    mass: ${wheel_mass}
    inertia: [1.2 kg*m^2, 2.0 kg*m^2, 1.2 kg*m^2]
    com: ["${x}", "${y}", 0.30 m]
    markers:
      centre: {position: ["${x}", "${y}", 0.30 m]}
      spring_seat: {position: ["${x}", "${y}", 0.35 m]}

inputs:
  road:
    dimension: length

elements:
  guide:
    type: joint
    kind: translational
    i: ^chassis
    j: wheel
    position: wheel.centre
  spring:
    type: spring_damper
    i: ^chassis
    j: wheel
    point_i: ["${x}", "${y}", "${top_mount_z}"]
    point_j: wheel.spring_seat
    stiffness: ${spring_rate}
    preload: ${spring_preload}
  damper:
    type: spring_damper
    i: ^chassis
    j: wheel
    point_i: ["${x}", "${y}", "${top_mount_z}"]
    point_j: wheel.spring_seat
    damping: ${damping}
  tyre:
    type: road_spring
    body: wheel
    point: wheel.centre
    stiffness: ${tyre_rate}
    damping: ${tyre_damping}
    free_length: ${tyre_free_length}
    input: road

sensors:
  wheel_acc:
    type: marker
    body: wheel
    point: wheel.centre
    quantities: [acc]
  tyre:
    type: element
    element: tyre
