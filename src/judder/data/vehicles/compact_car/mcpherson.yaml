# McPherson strut front corner of the compact car, written for the LEFT side (y > 0); the right side
# is `mirror: y`. Hardpoints in vehicle axes (ISO 8855; x = 0 at the front axle, z = 0 on the road) at
# the design (curb + driver) pose. Every number and its reason: docs/data-sources.md, "Default car".
#
# Load paths (dual-path strut): spring lower seat on the strut tube (knuckle) -> upper seat on the
# body; damper rod -> top-mount rubber -> body. The knuckle steers about the line top mount - lower
# ball joint; the lower arm carries the A-bush (front, axis fore-aft) and the G-bush (rear, vertical
# axis, mounting angle = paper J DV2).
description: McPherson strut front corner (left), with lower arm A/G bushes, strut, spring, damper, tie rod, wheel, tyre.

parameters:
  gbush_hardness: 65            # Shore A (paper J DV1); stiffnesses below are at reference_hardness
  gbush_angle: 30 deg           # DV2: yaw of the G-bush's voided (soft) radial axis from fore-aft
  abush_hardness: 70            # DV4
  spring_rate: 2.5 kgf/mm       # DV5
  damper_scale: 1.0             # DV6 (both branches)
  damper_extension: {}          # a table {velocity: [m/s], force: [N]} replaces the linear coefficients ({}: none)
  damper_compression: {}
  spring_preload: null          # static spring force at the design length (trimmed, see compact_car.yaml)
  arm_mount: body               # what the lower-arm bushes hold on to (^name): the body, or a subframe
  gbush_x_bouc_wen: {file: bushings/gbush_x_bouc_wen.csv}   # G-bush soft axis (the fore-aft compliance)
  gbush_x_dynamic: {file: bushings/gbush_x_dynamic.csv}
  tire_model: mf                # mf | ring | brush: the tyre template tyre_<model>.yaml (docs/vehicle.md)

role:                           # what judder.vehicle.view finds here (axle from the subsystem entry)
  kind: corner
  side: left
  bodies: {wheel: wheel, knuckle: knuckle, lower_arm: lower_arm}
  elements: {tyre: tyre, brake: brake, spring: spring, damper: damper, steering_link: tie_rod,
             top_mount: top_mount}
  inputs: {road: road}
  sensors: {tie_rod: tie_rod_outer, knuckle: knuckle_centre, tyre: tyre, brake: brake, spring: spring}

bodies:
  knuckle:                      # knuckle + strut tube + hub bearing outer + brake caliper
    mass: 14 kg
    inertia: [0.30 kg*m^2, 0.25 kg*m^2, 0.15 kg*m^2]
    com: [0.0, 0.690 m, 0.330 m]
    markers:
      wheel_centre: {position: [0.0, 0.765 m, 0.295 m]}
      ball_joint: {position: [0.005 m, 0.720 m, 0.135 m]}
      tie_rod_outer: {position: [-0.130 m, 0.680 m, 0.200 m]}
      spring_seat: {position: [-0.01744 m, 0.63205 m, 0.41668 m]}
      strut_lower: {position: [-0.015 m, 0.640 m, 0.380 m]}
  lower_arm:
    mass: 4 kg
    inertia: [0.04 kg*m^2, 0.05 kg*m^2, 0.08 kg*m^2]
    com: [-0.090 m, 0.520 m, 0.150 m]
  strut_rod:                    # damper rod + piston + top-mount inner sleeve
    mass: 1.5 kg
    inertia: [0.006 kg*m^2, 0.006 kg*m^2, 0.0006 kg*m^2]
    com: [-0.0285 m, 0.59613 m, 0.58247 m]
  wheel:                        # tyre + rim + brake disc + hub flange, spins about y (a ring tyre
                                # takes its belt's mass off it, tyre_ring.yaml)
    mass: 20 kg
    inertia: [0.60 kg*m^2, 1.00 kg*m^2, 0.60 kg*m^2]
    com: [0.0, 0.765 m, 0.295 m]
    markers:
      centre: {position: [0.0, 0.765 m, 0.295 m]}
      contact: {position: [0.0, 0.765 m, 0.0]}

subsystems:
  tyre:                         # the tyre on the wheel: Magic Formula (mf) or rigid ring + MF contact (ring)
    template: tyre_${tire_model}
    inline: true                # its entries (tyre; ring: belt, sidewall) are this corner's own
    parameters:
      tir: {file: ../../tires/PacejkaBook_Defaults.tir}   # 205/60 R15 (Pacejka's book tyre)
      centre: [0.0, 0.765 m, 0.295 m]   # the wheel centre

inputs:
  road:
    dimension: length

elements:
  a_bush:                       # front lower-arm bush, axis along x (the arm's pivot axis)
    type: nonlinear_bushing
    i: "^${arm_mount}"
    j: lower_arm
    position: [0.010 m, 0.370 m, 0.150 m]
    orientation: {z_axis: [1, 0, 0], x_axis: [0, 0, 1]}
    # radial (x, y): identified static curve + viscous damping (paper J: nonlinear static stiffness),
    # from SYNTHETIC rig data (bushings/rig/, docs/vehicle.md "Bushings"); axial and rotations linear
    stiffness: [0, 0, 700 N/mm]                           # radial in the curves below; axial (at 70 HS)
    rot_stiffness: [300 N*m/rad, 300 N*m/rad, 100 N*m/rad] # conical, conical, torsion
    damping: [6215 N*s/m, 6215 N*s/m, 70 N*s/m]           # radial: bushings/identification.json
    rot_damping: [0.3 N*m*s/rad, 0.3 N*m*s/rad, 0.1 N*m*s/rad]
    directions:
      x: {curve: {file: bushings/abush_radial_curve.csv}}
      y: {curve: {file: bushings/abush_radial_curve.csv}}
    hardness: ${abush_hardness}
    reference_hardness: 70
  g_bush:                       # rear lower-arm bush, vertical axis, voided: soft along its own x
    type: nonlinear_bushing
    i: "^${arm_mount}"
    j: lower_arm
    position: [-0.300 m, 0.410 m, 0.165 m]
    orientation: {rpy: [0, 0, "${gbush_angle}"]}
    # soft radial axis x (fore-aft at DV2 = 0): Bouc-Wen + K(s) identified from SYNTHETIC rig data
    # (bushings/rig/, docs/vehicle.md "Bushings"); the other directions linear
    stiffness: [0, 4000 N/mm, 1000 N/mm]                  # soft radial in x below, stiff radial, axial (at 65 HS)
    rot_stiffness: [200 N*m/rad, 200 N*m/rad, 30 N*m/rad]
    damping: [0, 800 N*s/m, 200 N*s/m]
    directions:
      x:
        bouc_wen: ${gbush_x_bouc_wen}
        dynamic: ${gbush_x_dynamic}
    rot_damping: [0.2 N*m*s/rad, 0.2 N*m*s/rad, 0.05 N*m*s/rad]
    hardness: ${gbush_hardness}
    reference_hardness: 65
  ball_joint:
    type: joint
    kind: spherical
    i: lower_arm
    j: knuckle
    position: knuckle.ball_joint
  strut_slide:                  # rod slides in the tube along the strut axis (rod turns with the tube)
    type: joint
    kind: translational
    i: knuckle
    j: strut_rod
    position: [-0.0220 m, 0.61726 m, 0.48495 m]
    orientation: {z_axis: [0.06502, 0.21131, -0.97527]}
  top_mount:                    # damper-path rubber + upper bearing (free to turn about the strut axis)
    type: bushing
    i: ^body
    j: strut_rod
    position: [-0.035 m, 0.575 m, 0.680 m]
    orientation: {z_axis: [0.06502, 0.21131, -0.97527]}
    stiffness: [3000 N/mm, 3000 N/mm, 1200 N/mm]
    rot_stiffness: [1150 N*m/rad, 1150 N*m/rad, 0]
    damping: [300 N*s/m, 300 N*s/m, 200 N*s/m]
    rot_damping: [1 N*m*s/rad, 1 N*m*s/rad, 0.05 N*m*s/rad]
  spring:
    type: coil_spring
    i: ^body
    j: knuckle
    point_i: [-0.03110 m, 0.58768 m, 0.62148 m]
    point_j: knuckle.spring_seat
    stiffness: ${spring_rate}
    preload: ${spring_preload}
    bump_gap: 65 mm             # spring shortening at which the bump stop touches
    rebound_gap: 90 mm
  damper:
    type: damper
    i: strut_rod
    j: knuckle
    point_i: [-0.035 m, 0.575 m, 0.680 m]
    point_j: knuckle.strut_lower
    coefficients: [1650, 820]   # N*s/m extension, compression: paper J Table 4 centre (DV6)
    extension: ${damper_extension}     # tables, if given, replace the coefficients
    compression: ${damper_compression}
    extension_scale: ${damper_scale}
    compression_scale: ${damper_scale}
  tie_rod:                      # steel rod with ball joints at both ends, as a stiff axial link
    type: spring_damper
    i: ^rack
    j: knuckle
    point_i: [-0.150 m, 0.330 m, 0.215 m]
    point_j: knuckle.tie_rod_outer
    stiffness: 3e7 N/m
    damping: 300 N*s/m
  bearing:
    type: wheel_bearing
    i: knuckle
    j: wheel
    position: wheel.centre
    orientation: {z_axis: [0, 1, 0], x_axis: [1, 0, 0]}
  brake:                        # disc brake: torque between knuckle and wheel (the judder path)
    type: disc_brake
    i: knuckle
    j: wheel
    position: wheel.centre
    orientation: {z_axis: [0, 1, 0], x_axis: [1, 0, 0]}
    effective_radius: 0.105 m   # 256 mm disc, pads centred 23 mm inside the rim
    friction_coefficient: 0.4

sensors:
  tie_rod_outer:
    type: marker
    body: knuckle
    point: knuckle.tie_rod_outer
    quantities: [acc]
    directions: {lat: [0, 1, 0]}
  knuckle_centre:
    type: marker
    body: knuckle
    point: knuckle.wheel_centre
    quantities: [acc]
    directions: {fore_aft: [1, 0, 0]}
  tyre:
    type: element
    element: tyre
  brake:
    type: element
    element: brake
  spring:
    type: element
    element: spring
