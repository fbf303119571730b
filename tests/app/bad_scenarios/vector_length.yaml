name: bad
angles: deg
trajectory:
  type: quintic
  from: [72, 0, 72, 0, 72]
  to: [45, 45, 45, -45, 45, 45]
