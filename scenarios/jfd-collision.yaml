# Joint force deviation as the collision detector (IV.1-IV.5): the default scenario's sphere
# (segment 2, disk d4, about 2.5 s) seen through the load cells instead of the tracker. The JFD
# compares the load cells with the statics model's actuation forces at the command; friction of
# the actuation lines and the model error set its floor (docs/sensing.md).
name: jfd-collision
description: "Ch. IV trajectory, segment 2 strikes a rigid sphere at about 2.5 s; the joint force deviation (load cells) detects it"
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
    detectors: jfd
    reaction: none
    # Algorithm 5 as collision-stats measures it on bajo3seg (docs/collision-experiments.md)
    contact_model: [elastic, elastic, auto]
    contact_exclude_free: true
    jfd_onset_fraction: 0.5
    jfd_onset_extrapolate: true
checks:
  - {metric: jfd.detected.seg2, op: "==", limit: 1}
  - {metric: jfd.detect_latency_s.seg2, op: "<=", limit: 1.0}
  - {metric: jfd.detected.seg3, op: "==", limit: 0}
  - {metric: jfd.false_alarms, op: "==", limit: 0}
