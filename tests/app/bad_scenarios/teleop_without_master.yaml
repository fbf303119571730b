name: bad
controller:
  type: teleop
