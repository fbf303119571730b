name: bad
units: mm
angles: deg
stages:
  - {type: insertion, name: ins, axis: [0, 0, 0], limits: [0, 10]}
