name: bad
trajectory:
  type: sinusoid
  coordinate: seg1.theta
  amplitude: 0.1
  frequency: 1
  to: [1, 0, 1, 0, 1, 0]
