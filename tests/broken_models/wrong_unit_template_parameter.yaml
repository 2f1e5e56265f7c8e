name: broken
bodies:
  chassis:
    mass: 350 kg
    inertia: [120, 100, 150]
    com: [0, 0, 0.6 m]
elements:
  guide: {type: joint, kind: translational, i: ground, j: chassis, position: [0, 0, 0.6]}
subsystems:
  left:
    template: corner
    parameters:
      spring_rate: 25 kN*s/m
