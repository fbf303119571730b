# The Ch. IV collision set-up on bajo3seg, in free motion: the trajectory, joint control with
# actuation compensation, and the online detector as collision-stats measures it
# (docs/collision-experiments.md). The collision scenarios extend it (extends: collision-free)
# and add their obstacles, checks and differences (docs/scenarios.md, Building on another
# scenario). With no obstacle the detector must stay silent.
name: collision-free
description: "Ch. IV trajectory, joint control, the tuned SMD + JFD detector, no obstacle: no detection (the base of the collision scenarios)"
robot: bajo3seg
units: mm
angles: deg
duration: 6
seed: 1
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
    # Segment 1's slow contacts, which the SMD misses while it moves slowly (docs/sensing.md,
    # Slow contacts: the displacement test); not on segments 2 and 3, whose bases move
    displacement: {segments: [seg1], threshold: 0.5, window_s: 0.75, average: 31, max_travel: 4, window_q: 12}
checks:
  - {metric: smd.false_alarms, op: "==", limit: 0}
  - {metric: jfd.false_alarms, op: "==", limit: 0}
  - {metric: collision.contact_segments, op: "==", limit: 0}
