name: bad
environment:
  obstacles:
    - type: sphere
      center: [0.03, 0, 0.06]
      radius: 0.008
      appear: 2
      disappear: 1
