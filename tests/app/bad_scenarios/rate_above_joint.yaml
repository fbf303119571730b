name: bad
rates:
  joint: 500
  force: 250
  record: 1000
