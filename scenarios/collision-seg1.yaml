# Single contact on segment 1 (Ch. IV, Fig. IV.6 analogue). Sphere placement (constant-curvature
# kinematics, checked in tests/app/collision_scenarios_test.cpp): at t = 2.0 s the body of segment 1
# at disk d5 (sigma = 5/7 L1) reaches the sphere surface moving at 2.6 mm/s; segments 2 and 3 stay
# 4 mm or more clear of it. No reaction: the detector watches, Algorithm 5 locates the contact.
name: collision-seg1
description: "Ch. IV trajectory, joint control, online SMD: a rigid sphere meets disk d5 of segment 1 at about 2.0 s"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
environment:
  obstacles:
    - type: sphere
      name: sphere-seg1
      center: [11.0, -8.4, 33.5]
      radius: 5
      stiffness: 0      # rigid
checks:
  - {metric: smd.detected.seg1, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.seg1, op: "<=", limit: 0.6}
  - {metric: collision.role.seg1, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 0}
  - {metric: collision.contact_segments, op: "==", limit: 1}
