name: bad
environment:
  obstacles:
    type: sphere
