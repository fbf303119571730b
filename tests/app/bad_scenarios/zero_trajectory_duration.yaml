name: bad
angles: deg
trajectory:
  type: quintic
  from: [72, 0, 72, 0, 72, 45]
  to: [45, 45, 45, -45, 45, 45]
  duration: 0
