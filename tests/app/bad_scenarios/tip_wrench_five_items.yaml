name: bad
plant:
  tip_wrench:
    wrench: [0, 0, -0.1, 0, 0]
