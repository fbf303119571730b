# The default scenario's trajectory without the obstacle: the contact-free reference run.
name: free-motion
description: "Ch. IV trajectory [72,0,72,0,72,45] -> [45,45,45,-45,45,45] deg in 5 s, joint control, no obstacle; the SMD detector must stay silent"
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
# The collision detector watches the free motion: it must stay silent.
sensing:
  collision:
    enabled: true
    detectors: smd
checks:
  - {metric: smd.false_alarms, op: "==", limit: 0}
