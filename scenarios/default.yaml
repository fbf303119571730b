# The default run (`tendril run`): the Ch. IV collision trajectory of bajo3seg against the plant,
# with a rigid sphere that segment 2 strikes on the way.
#
# Sphere placement (computed with the constant-curvature kinematics, checked in
# tests/app/scenario_test.cpp): at t = 2.5 s (half-way through the quintic) the centre of disk d4 of
# segment 2 (sigma = 4/7 L2 = 28 mm, the middle of its 8 disks d0...d7) is at
# p = (29.3, -8.8, 69.4) mm and moves along v = (5.0, -8.8, -4.4) mm/s. The sphere centre is
# p + (8 mm radius + 3.635 mm body radius) v/|v|, rounded to 0.1 mm, so the body surface at d4
# reaches the sphere at about 2.5 s. At t = 0 the robot is 14.3 mm clear of it; without the
# sphere segment 2 would pass up to 9 mm into it, segments 1 and 3 stay clear (6.8 mm or more).
# The online collision detector (screw motion deviation, Ch. IV) watches the EM tracker: the report
# shows its detection on the timeline and the contact it estimates (Algorithm 5) next to the plant's.
name: default
description: "Ch. IV trajectory [72,0,72,0,72,45] -> [45,45,45,-45,45,45] deg in 5 s, joint control; segment 2 strikes a rigid sphere at about 2.5 s, the SMD detector finds and locates it"
robot: bajo3seg
units: mm
angles: deg
duration: 6
seed: 1
environment:
  obstacles:
    - type: sphere
      name: sphere
      center: [34.6, -18.0, 64.8]
      radius: 8
      stiffness: 0      # rigid
controller:
  type: joint
  compensation: true
trajectory:
  type: quintic
  # Psi order of bajo3seg: seg1.theta, seg1.delta, seg2.theta, seg2.delta, seg3.theta, seg3.delta
  from: [72, 0, 72, 0, 72, 45]
  to: [45, 45, 45, -45, 45, 45]
  start: 0
  duration: 5
sensing:
  collision:
    enabled: true
    detectors: smd
    reaction: none
checks:
  - {metric: smd.detected.seg2, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
