name: bad
units: mm
angles: deg
stages:
  - {type: elbow, name: e1}
