# Channel map of the SYNTHETIC measurement judder_braking_150.synthetic.mf4
# (made by tools/make_synthetic_measurement.py from a judder run; not a test of a car).
description: SYNTHETIC braking run 180 -> 150 km/h, rack-housing mount hardness 85
rate: 1000 Hz                 # the logger's 1024 Hz brought to judder's 1000 Hz (resample_poly)
speed: body.vel_x
wheel_angle: front_left.brake.theta
align: {method: speed}        # a braking run: line up on speed, not on the logger's clock
channels:
  VehSpd: {judder: body.vel_x, unit: km/h}
  WhlAngFL: {judder: front_left.brake.theta, unit: deg}        # encoder, wraps at 360 deg
  TieRodAccY: {judder: front_left.tie_rod_outer.acc_lat, unit: g, sign: -1}   # mounted reversed
  RackAccY: {judder: steering.rack_housing.acc_lat, unit: m/s^2}
triaxial:
  steering_wheel:             # on the rim at 12 o'clock, tilted with the wheel's plane
    channels: [SWAccX, SWAccY, SWAccZ]
    unit: g
    angles: {x: 20 deg}
    judder: [steering.steering_wheel_rim.acc_x, steering.steering_wheel_rim.acc_lat, steering.steering_wheel_rim.acc_z]
