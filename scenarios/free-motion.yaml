# The default scenario's trajectory without the obstacle: the contact-free reference run.
name: free-motion
description: "Ch. IV trajectory [72,0,72,0,72,45] -> [45,45,45,-45,45,45] deg in 5 s, joint control, no obstacle"
robot: bajo3seg
angles: deg
duration: 6
seed: 1
controller:
  type: joint
trajectory:
  type: quintic
  from: [72, 0, 72, 0, 72, 45]
  to: [45, 45, 45, -45, 45, 45]
  start: 0
  duration: 5
