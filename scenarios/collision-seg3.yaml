# Single contact on segment 3 (Ch. IV, Fig. IV.8). Sphere placement (constant-curvature kinematics,
# checked in tests/app/collision_scenarios_test.cpp): at t = 2.5 s the body of segment 3 at disk d4
# reaches the sphere surface moving at 17 mm/s (first touch at 2.45 s, the sphere is round);
# segments 1 and 2 stay 15 mm or more clear. No reaction.
name: collision-seg3
description: "Ch. IV trajectory, joint control, online SMD: a rigid sphere meets disk d4 of segment 3 at about 2.45 s"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
environment:
  obstacles:
    - type: sphere
      name: sphere-seg3
      center: [75.2, -14.9, 85.2]
      radius: 8
      stiffness: 0      # rigid
checks:
  - {metric: smd.detected.seg3, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.seg3, op: "<=", limit: 0.6}
  - {metric: collision.role.seg3, op: "==", limit: 1}
  - {metric: collision.contact_segments, op: "==", limit: 1}
