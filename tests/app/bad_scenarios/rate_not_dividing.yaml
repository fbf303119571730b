name: bad
rates:
  joint: 1000
  force: 300
