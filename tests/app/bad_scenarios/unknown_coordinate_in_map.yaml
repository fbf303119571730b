name: bad
angles: deg
trajectory:
  type: hold
  from: {seg1.theta: 60, seg1.gamma: 3}
