# Whole-arm constraint (Ch. IV): rigid spheres meet segment 1 (disk d5, about 1.9 s), segment 2 (the
# default's sphere, about 3.0 s on the plant) and segment 3 (disk d4 of the free motion at 2.7 s;
# about 2.9 s on the plant with the proximal segments held). Constant-curvature placement checked
# in tests/app/collision_runner_test.cpp. The detector reads them proximal first; every segment
# classified "contact" is the whole-arm constraint. No reaction (see collision-dual).
name: collision-total
description: "Ch. IV trajectory: all three segments strike rigid spheres, proximal first; whole-arm constraint"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
environment:
  obstacles:
    - type: sphere
      name: sphere-seg1
      center: [11.3, -7.5, 33.7]
      radius: 5
      stiffness: 0      # rigid
    - type: sphere
      name: sphere-seg2
      center: [34.6, -18.0, 64.8]
      radius: 8
      stiffness: 0      # rigid
    - type: sphere
      name: sphere-seg3
      center: [76.2, -17.3, 82.9]
      radius: 8
      stiffness: 0      # rigid
checks:
  - {metric: smd.detected.seg1, op: "==", limit: 1}
  - {metric: smd.detected.seg2, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 1}
  - {metric: collision.whole_arm, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
