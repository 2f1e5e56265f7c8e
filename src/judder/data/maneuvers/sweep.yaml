# A sine sweep (linear chirp) on one model input from static equilibrium, with every nonlinearity:
# H1 and coherence per output against the linear FRF about the same equilibrium (docs/analysis.md).
# Defaults: 1 mm of road height at the front-left wheel, 1-50 Hz in 20 s, to the steering-wheel rim
# and the front-left knuckle. Any input and outputs: --set maneuver.input=... maneuver.outputs=[...].
maneuver: sweep
description: Sine sweep of one input from static equilibrium; H1 and coherence against the linear FRF.
settings:
  input: front-left.road
  amplitude: 1 mm
  outputs: [steering.wheel_rim.acc_lat, front-left.knuckle.acc_fore_aft]
  f0: 1 Hz
  f1: 50 Hz
  duration: 20 s
  settle: 0.5 s
  tail: 0.5 s
  step: 0.5 ms
