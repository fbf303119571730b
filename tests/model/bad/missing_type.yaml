name: bad
units: mm
angles: deg
stages:
  - name: seg1
    length: 50
