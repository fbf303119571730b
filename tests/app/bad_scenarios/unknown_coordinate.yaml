name: bad
angles: deg
trajectory:
  type: sinusoid
  coordinate: seg4.theta
  amplitude: 10
  frequency: 0.5
