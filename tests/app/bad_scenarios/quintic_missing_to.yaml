name: bad
trajectory:
  type: quintic
  from: [1.2, 0, 1.2, 0, 1.2, 0.7]
