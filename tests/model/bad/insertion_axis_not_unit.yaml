name: bad
units: mm
angles: deg
stages:
  - type: insertion
    name: ins
    axis: [0, 0, 2]
    limits: [0, 10]
