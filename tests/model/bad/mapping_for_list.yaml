name: bad
units: mm
angles: deg
stages:
  type: segment
