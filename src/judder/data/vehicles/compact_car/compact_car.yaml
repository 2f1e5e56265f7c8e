# The default car: a compact front-wheel-drive sedan (1300 kg curb + 75 kg driver), McPherson strut
# front, coupled twist-beam rear, rack-and-pinion steering with backlash and a column with two
# universal joints, point-follower tyres (the Magic Formula tyre replaces one entry per corner).
# Axes ISO 8855: x forward (x = 0 at the front axle), y left, z up (z = 0 on the road).
# Every number and its reason: docs/data-sources.md, section "Default car"; checks: docs/vehicle.md.
name: compact_car
description: Compact FWD sedan, McPherson front, twist-beam rear, rack-and-pinion steering (judder default car).

parameters:
  # paper J Table 3 design variables (nominal = Table 4 centre)
  dv1_gbush_hardness: 65          # Shore A, 60-70
  dv2_gbush_angle: 30 deg         # 20-40 deg
  dv3_rack_mount_hardness: 80     # Shore A, 70-90
  dv4_abush_hardness: 70          # Shore A, 65-75
  dv5_front_spring_rate: 2.5 kgf/mm   # 2.25-2.75 kgf/mm
  dv6_damper_scale: 1.0           # x (1.65 ext, 0.82 comp) kN*s/m; 0.903-1.103 gives Table 3's range
  # the rest of the car
  driver_mass: 75 kg
  driver_y: 0.37 m                # left-hand drive; 0 puts the driver on the centre line (symmetry checks)
  rear_spring_rate: 23 kN/m
  rack_backlash: 0.1 mm
  hands: held
  steering_type: manual           # manual | hydraulic | electric (template steering_<type>.yaml)
  tire_model: mf                  # mf | ring | brush: Magic Formula, rigid ring + MF contact, or brush-ring (tyre_<model>.yaml)
  # trim: static forces at the design pose (curb + driver), from judder.vehicle.car.trim()
  front_spring_preload: 4041.9 N
  rear_spring_preload: 2781.3 N

bodies:
  body:                           # sprung body without the driver
    mass: 1142 kg
    inertia: [420 kg*m^2, 1750 kg*m^2, 1900 kg*m^2]
    com: [-1.000 m, 0.0, 0.560 m]
  driver:
    mass: ${driver_mass}
    inertia: [3 kg*m^2, 3 kg*m^2, 1 kg*m^2]
    com: [-1.450 m, "${driver_y}", 0.600 m]

subsystems:
  front_left:
    template: mcpherson
    axle: front
    parameters: &front
      gbush_hardness: ${dv1_gbush_hardness}
      gbush_angle: ${dv2_gbush_angle}
      abush_hardness: ${dv4_abush_hardness}
      spring_rate: ${dv5_front_spring_rate}
      damper_scale: ${dv6_damper_scale}
      spring_preload: ${front_spring_preload}
      tire_model: ${tire_model}
    connect: {rack: steering.rack}
  front_right:
    template: mcpherson
    axle: front
    mirror: y
    parameters: *front
    connect: {rack: steering.rack}
  rear_left:
    template: twist_beam_corner
    axle: rear
    parameters: &rear
      spring_rate: ${rear_spring_rate}
      spring_preload: ${rear_spring_preload}
      damper_scale: ${dv6_damper_scale}
      tire_model: ${tire_model}
  rear_right:
    template: twist_beam_corner
    axle: rear
    mirror: y
    parameters: *rear
  steering:
    template: steering_${steering_type}
    parameters:
      rack_mount_hardness: ${dv3_rack_mount_hardness}
      rack_backlash: ${rack_backlash}
      hands: ${hands}

elements:
  driver_seat:                    # driver held rigidly (a seated-human model would add a ~5 Hz mode)
    type: joint
    kind: fixed
    i: body
    j: driver
    position: [-1.450 m, "${driver_y}", 0.600 m]
    rot_stiffness: 1e7 N*m/rad     # 75 kg, 3 kg*m^2: seat-joint modes near 180-290 Hz
  beam_torsion:                   # the twist beam: the two halves twist about y, stiff otherwise
    type: bushing
    i: rear_left.arm
    j: rear_right.arm
    position: [-2.450 m, 0.0, 0.300 m]
    stiffness: [5e7 N/m, 5e7 N/m, 5e7 N/m]
    rot_stiffness: [1e6 N*m/rad, 4000 N*m/rad, 1e6 N*m/rad]
    damping: [5e3 N*s/m, 5e3 N*s/m, 5e3 N*s/m]
    rot_damping: [100 N*m*s/rad, 2 N*m*s/rad, 100 N*m*s/rad]

  aero:                           # Cd 0.30 x frontal area 2.10 m^2 (compact sedan), centre of pressure
    type: aero_drag
    body: body
    point: [-1.000 m, 0.0, 0.550 m]
    cd_area: 0.63 m^2

sensors:
  body:
    type: body
    body: body

roles:                            # the corners and the steering declare theirs in their templates
  chassis:
    kind: chassis
    bodies: {body: body}
    sensors: {motion: body}

simulation:
  t_end: 2 s
  step: 1 ms
  output_rate: 1 kHz
  method: bdf2
