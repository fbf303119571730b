name: bad
units: mm
angles: deg
stages:
  - {type: wrist_roll, name: wrist, radius: 1, limits: [60, -60]}
