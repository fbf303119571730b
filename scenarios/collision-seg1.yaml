# Single contact on segment 1 (Ch. IV, Fig. IV.6 analogue). Sphere placement (constant-curvature
# kinematics, checked in tests/app/collision_scenarios_test.cpp): at t = 2.0 s the body of segment 1
# at disk d5 (sigma = 5/7 L1) reaches the sphere surface moving at 2.6 mm/s; segments 2 and 3 stay
# 4 mm or more clear of it. No reaction: the detector watches, Algorithm 5 locates the contact.
name: collision-seg1
description: "Ch. IV trajectory, joint control, online SMD: a rigid sphere meets disk d5 of segment 1 at about 2.0 s"
robot: bajo3seg
units: mm
angles: deg
duration: 6
seed: 1
environment:
  obstacles:
    - type: sphere
      name: sphere-seg1
      center: [11.0, -8.4, 33.5]
      radius: 5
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
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.seg1, op: "<=", limit: 0.6}
  - {metric: collision.role.seg1, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 0}
  - {metric: collision.contact_segments, op: "==", limit: 1}
