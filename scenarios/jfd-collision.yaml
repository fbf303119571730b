# Joint force deviation as the collision detector (IV.1-IV.5): the default scenario's sphere
# (segment 2, disk d4, about 2.5 s) seen through the load cells instead of the tracker. The JFD
# compares the load cells with the statics model's actuation forces at the command; friction of
# the actuation lines and the model error set its floor (docs/sensing.md).
name: jfd-collision
description: "Ch. IV trajectory, segment 2 strikes a rigid sphere at about 2.5 s; the joint force deviation (load cells) detects it"
extends: collision-free    # robot, trajectory, controller and detector (scenarios/collision-free.yaml)
units: mm
angles: deg
environment:
  obstacles:
    - type: sphere
      name: sphere
      center: [34.6, -18.0, 64.8]
      radius: 8
      stiffness: 0      # rigid
sensing:
  collision:
    detectors: jfd
checks:
  - {metric: jfd.detected.seg2, op: "==", limit: 1}
  - {metric: jfd.detect_latency_s.seg2, op: "<=", limit: 1.0}
  - {metric: jfd.detected.seg3, op: "==", limit: 0}
  - {metric: jfd.false_alarms, op: "==", limit: 0}
