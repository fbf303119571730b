name: bad
robot: bajo4seg
