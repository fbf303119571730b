name: bad
master:
  type: joystick
