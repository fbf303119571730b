# Single contact on segment 3 (Ch. IV, Fig. IV.8). Sphere placement (constant-curvature kinematics,
# checked in tests/app/collision_scenarios_test.cpp): at t = 2.5 s the body of segment 3 at disk d4
# reaches the sphere surface moving at 17 mm/s (first touch at 2.45 s, the sphere is round);
# segments 1 and 2 stay 15 mm or more clear. No reaction.
name: collision-seg3
description: "Ch. IV trajectory, joint control, online SMD: a rigid sphere meets disk d4 of segment 3 at about 2.45 s"
robot: bajo3seg
units: mm
angles: deg
duration: 6
seed: 1
environment:
  obstacles:
    - type: sphere
      name: sphere-seg3
      center: [75.2, -14.9, 85.2]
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
  - {metric: smd.detected.seg3, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.seg3, op: "<=", limit: 0.6}
  - {metric: collision.role.seg3, op: "==", limit: 1}
  - {metric: collision.contact_segments, op: "==", limit: 1}
