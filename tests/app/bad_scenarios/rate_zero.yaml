name: bad
rates:
  config: 0
