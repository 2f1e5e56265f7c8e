name: broken
bodies:
  body:
    mass: 350 kg
    colour: red
    inertia: [120, 100, 150]
    com: [0, 0, 0.6 m]
elements:
  guide: {type: joint, kind: translational, i: ground, j: body, position: [0, 0, 0.6]}
