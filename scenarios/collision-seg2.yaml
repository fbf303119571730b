# Single contact on segment 2 (Ch. IV, Fig. IV.7). Sphere placement (constant-curvature kinematics,
# checked in tests/app/collision_scenarios_test.cpp): at t = 2.5 s the body of segment 2 at disk d3
# (sigma = 3/7 L2) reaches the sphere surface moving at 10 mm/s; segments 1 and 3 stay clear of it.
# The distal contact deflects segment 1 too: if segment 1 is detected, it is after segment 2
# (role "affected"). No reaction.
name: collision-seg2
description: "Ch. IV trajectory, joint control, online SMD: a rigid sphere meets disk d3 of segment 2 at about 2.5 s"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
environment:
  obstacles:
    - type: sphere
      name: sphere-seg2
      center: [29.4, -17.9, 60.1]
      radius: 8
      stiffness: 0      # rigid
checks:
  - {metric: smd.detected.seg2, op: "==", limit: 1}
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.seg2, op: "<=", limit: 0.6}
  - {metric: collision.role.seg2, op: "==", limit: 1}
  - {metric: smd.detected.seg3, op: "==", limit: 0}
  - {metric: collision.contact_segments, op: "==", limit: 1}
