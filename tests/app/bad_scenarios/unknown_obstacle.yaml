name: bad
environment:
  obstacles:
    - type: cube
      center: [0, 0, 0.05]
