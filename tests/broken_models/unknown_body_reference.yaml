name: broken
bodies:
  body:
    mass: 350 kg
    inertia: [120, 100, 150]
    com: [0, 0, 0.6 m]
elements:
  guide: {type: joint, kind: translational, i: ground, j: body, position: [0, 0, 0.6]}
  spring: {type: spring_damper, i: chasis, j: body, point_i: [0, 0, 0.9], point_j: [0, 0, 0.6], stiffness: 25 kN/m}
