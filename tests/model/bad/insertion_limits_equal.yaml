name: bad
units: mm
angles: deg
stages:
  - {type: insertion, name: ins, limits: [10, 10]}
