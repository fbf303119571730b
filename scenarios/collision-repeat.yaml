# Repeatability of the detection (Ch. IV, Fig. IV.12): segment 2 strikes the rigid sphere of the
# default scenario ten times. The robot moves back and forth along the Ch. IV path between
# A = Psi(2.0 s) and B = Psi(3.0 s) of the Ch. IV quintic (the quintic is a straight line in Psi, so
# A -> B crosses the default's contact configuration Psi(2.5 s) half-way), 1 s per leg, starting at
# 0.5 s: segment 2 touches the sphere at about 1.0 s + 2 i (i = 0 ... 9) and leaves it on the way
# back. rearm_s re-arms the SMD and the JFD 1.2 s after each of their detections, during the next
# leg towards the sphere. smd.detect_latency_s.spread is max - min of (detection - plant contact)
# over the ten impacts for segment 2's SMD; collision.detect_latency_s.spread the same for the
# instant the robot notices each impact (the first SMD or JFD detection on any segment). The
# reference's 0.07 s holds for the latter on seeds 1-10; for the SMD alone on 6 of them (seed 1,
# this scenario's: 0.072 s, one tracker sample over; docs/collision-experiments.md).
name: collision-repeat
description: "Segment 2 strikes a rigid sphere ten times (back-and-forth along the Ch. IV path); spread of the SMD detection instants"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
duration: 21
environment:
  obstacles:
    - type: sphere
      name: sphere
      center: [34.6, -18.0, 64.8]
      radius: 8
      stiffness: 0      # rigid
trajectory:
  type: waypoints
  from: [63.429, 14.285, 63.429, -14.285, 63.429, 45]
  start: 0.5
  duration: 1
  waypoints:
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
    - [53.571, 30.715, 53.571, -30.715, 53.571, 45]
    - [63.429, 14.285, 63.429, -14.285, 63.429, 45]
sensing:
  collision:
    rearm_s: 1.2
checks:
  - {metric: contact.impacts.seg2, op: "==", limit: 10}
  - {metric: smd.detected_impacts.seg2, op: "==", limit: 10}
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: smd.detect_latency_s.spread, op: "<=", limit: 0.07}
  - {metric: smd.detect_latency_s.mean.seg2, op: "<=", limit: 0.6}
  - {metric: collision.detected_impacts.seg2, op: "==", limit: 10}
  - {metric: jfd.false_alarms, op: "==", limit: 0}
  - {metric: collision.detect_latency_s.spread, op: "<=", limit: 0.07}
