name: bad
units: mm
angles: deg
stages:
  - {type: planar, name: parallel, x_limits: [-5, 15]}
