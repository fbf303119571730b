name: bad
units: mm
angles: deg
stages:
  - segment
