name: bad
units: mm
angles: deg
stages:
  - type: segment
    name: seg1
    length: 50
    pitch_radius: 3
    disks: 8
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.889, id: 0.762}
