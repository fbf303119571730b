# Two contacts, the proximal first (Ch. IV, Fig. IV.10): a rigid sphere meets disk d5 of segment 1
# at about 1.8 s (the sphere of collision-seg1 moved along the path), the default scenario's sphere
# meets segment 2 (disk d4 of the free motion at 2.5 s; with segment 1 held by its sphere the plant
# reaches it at about 3.0 s). Constant-curvature placement checked in
# tests/app/collision_runner_test.cpp. Segment 1 is detected before segment 2, so segment 2's
# detection is not explained by a distal contact: both are classified "contact" (a single distal
# contact reads "seg2 contact, seg1 affected", collision-seg2). No reaction: with stop_segments the
# stopped segment 1 leaves segment 2 so little motion of its own that it reaches its sphere only
# slowly and is not detected (docs/sensing.md).
name: collision-dual
description: "Ch. IV trajectory: segment 1 then segment 2 strike rigid spheres (proximal first); both classified as contacts"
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
checks:
  - {metric: smd.detected.seg1, op: "==", limit: 1}
  - {metric: smd.detected.seg2, op: "==", limit: 1}
  - {metric: collision.role.seg1, op: "==", limit: 1}
  - {metric: collision.role.seg2, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 0}
  - {metric: smd.false_alarms, op: "==", limit: 0}
