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
robot: bajo3seg
units: mm
angles: deg
duration: 6
seed: 1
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
    detectors: either
    reaction: none
    # Algorithm 5 as collision-stats measures it on bajo3seg (docs/collision-experiments.md)
    contact_model: [elastic, elastic, auto]
    contact_exclude_free: true
    jfd_onset_fraction: 0.5
    jfd_onset_extrapolate: true
checks:
  - {metric: smd.detected.seg1, op: "==", limit: 1}
  - {metric: smd.detected.seg2, op: "==", limit: 1}
  - {metric: collision.role.seg1, op: "==", limit: 1}
  - {metric: collision.role.seg2, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 0}
  - {metric: smd.false_alarms, op: "==", limit: 0}
