name: bad
rates:
  joint: 500
  record: 1000
