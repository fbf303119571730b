name: bad
robot: bajo3seg
colour: red
