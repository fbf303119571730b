name: bad
controller:
  type: pid
