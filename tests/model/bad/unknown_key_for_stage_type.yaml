name: bad
units: mm
angles: deg
stages:
  - {type: insertion, name: ins, limits: [0, 10], length: 5}
