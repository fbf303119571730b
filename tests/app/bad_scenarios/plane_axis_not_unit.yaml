name: bad
environment:
  obstacles:
    - type: plane
      center: [0, 0, 0.1]
      axis: [0, 0, 2]
