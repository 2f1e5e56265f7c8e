# One half of the coupled twist-beam rear axle, LEFT side (mirror: y for the right): trailing arm with
# its half of the beam, pivot bushing to the body, spring, damper, wheel and tyre. The two halves are
# joined at y = 0 by the beam's torsion bushing in compact_car.yaml. Reasons: docs/data-sources.md.
description: Twist-beam rear half (left) with trailing-arm bushing, spring, damper, wheel, tyre.

parameters:
  spring_rate: 23 kN/m
  spring_preload: null
  damper_coefficients: [1200, 600]   # N*s/m extension, compression
  damper_scale: 1.0
  damper_extension: {}               # a table {velocity: [m/s], force: [N]} replaces the coefficients ({}: none)
  damper_compression: {}
  tire_model: mf                # mf | ring | brush: the tyre template tyre_<model>.yaml (docs/vehicle.md)

role:                           # what judder.vehicle.view finds here (axle from the subsystem entry)
  kind: corner
  side: left
  bodies: {wheel: wheel, knuckle: arm}
  elements: {tyre: tyre, brake: brake, spring: spring, damper: damper}
  inputs: {road: road}
  sensors: {tyre: tyre, brake: brake, spring: spring}

bodies:
  arm:                          # trailing arm + half of the beam + spring seat + spindle + caliper
    mass: 13 kg
    inertia: [0.45 kg*m^2, 0.35 kg*m^2, 0.60 kg*m^2]
    com: [-2.480 m, 0.500 m, 0.300 m]
    markers:
      wheel_centre: {position: [-2.650 m, 0.755 m, 0.295 m]}
      spring_seat: {position: [-2.580 m, 0.560 m, 0.240 m]}
      damper_lower: {position: [-2.720 m, 0.620 m, 0.270 m]}
  wheel:                        # tyre + rim + disc + hub (a ring tyre takes its belt off it)
    mass: 19 kg
    inertia: [0.55 kg*m^2, 0.95 kg*m^2, 0.55 kg*m^2]
    com: [-2.650 m, 0.755 m, 0.295 m]
    markers:
      centre: {position: [-2.650 m, 0.755 m, 0.295 m]}

subsystems:
  tyre:                         # the tyre on the wheel: Magic Formula (mf) or rigid ring + MF contact (ring)
    template: tyre_${tire_model}
    inline: true                # its entries (tyre; ring: belt, sidewall) are this corner's own
    parameters:
      tir: {file: ../../tires/PacejkaBook_Defaults.tir}   # 205/60 R15 (Pacejka's book tyre)
      centre: [-2.650 m, 0.755 m, 0.295 m]   # the wheel centre

inputs:
  road:
    dimension: length

elements:
  pivot_bush:                   # trailing-arm bush, axis along y (the arm's pivot axis)
    type: bushing
    i: ^body
    j: arm
    position: [-2.200 m, 0.660 m, 0.330 m]
    orientation: {z_axis: [0, 1, 0], x_axis: [1, 0, 0]}
    stiffness: [3000 N/mm, 5000 N/mm, 800 N/mm]          # fore-aft, vertical, axial
    rot_stiffness: [500 N*m/rad, 500 N*m/rad, 300 N*m/rad]
    damping: [300 N*s/m, 500 N*s/m, 80 N*s/m]
    rot_damping: [0.5 N*m*s/rad, 0.5 N*m*s/rad, 0.3 N*m*s/rad]
  spring:
    type: coil_spring
    i: ^body
    j: arm
    point_i: [-2.580 m, 0.560 m, 0.470 m]
    point_j: arm.spring_seat
    stiffness: ${spring_rate}
    preload: ${spring_preload}
    bump_gap: 70 mm
    rebound_gap: 90 mm
  damper:
    type: damper
    i: ^body
    j: arm
    point_i: [-2.660 m, 0.600 m, 0.640 m]
    point_j: arm.damper_lower
    coefficients: ${damper_coefficients}
    extension: ${damper_extension}
    compression: ${damper_compression}
    extension_scale: ${damper_scale}
    compression_scale: ${damper_scale}
  bearing:
    type: wheel_bearing
    i: arm
    j: wheel
    position: wheel.centre
    orientation: {z_axis: [0, 1, 0], x_axis: [1, 0, 0]}
  brake:                        # rear disc brake on the trailing arm's spindle
    type: disc_brake
    i: arm
    j: wheel
    position: wheel.centre
    orientation: {z_axis: [0, 1, 0], x_axis: [1, 0, 0]}
    effective_radius: 0.095 m   # 234 mm solid rear disc
    friction_coefficient: 0.4

sensors:
  tyre:
    type: element
    element: tyre
  brake:
    type: element
    element: brake
  spring:
    type: element
    element: spring
