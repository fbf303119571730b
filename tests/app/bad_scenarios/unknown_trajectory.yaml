name: bad
trajectory:
  type: spline
