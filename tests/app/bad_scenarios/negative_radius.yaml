name: bad
units: mm
environment:
  obstacles:
    - type: sphere
      center: [30, 0, 60]
      radius: -5
