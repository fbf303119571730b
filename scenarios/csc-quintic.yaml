# Ch. III, multi-DoF motion: quintic rest-to-rest move under the configuration-space controller.
name: csc-quintic
description: "Ch. III quintic rest-to-rest move [45,0,45,45,45,-45] -> [60,15,60,30,30,-30] deg in 5 s under the configuration-space controller"
robot: bajo3seg
angles: deg
duration: 6
seed: 1
controller:
  type: csc
  csc: {kp: 4, kd: 0}
  compensation: true
trajectory:
  type: quintic
  # Psi order of bajo3seg: seg1.theta, seg1.delta, seg2.theta, seg2.delta, seg3.theta, seg3.delta
  from: [45, 0, 45, 45, 45, -45]
  to: [60, 15, 60, 30, 30, -30]
  start: 0.5
  duration: 5
checks:
  # With the CSC every coordinate within 0.5 deg RMS (the 3x comparison with joint control needs
  # a second run: tendril experiment csc-quintic).
  - {metric: rms_error_deg.csc.seg1.theta, op: "<=", limit: 0.5}
  - {metric: rms_error_deg.csc.seg1.delta, op: "<=", limit: 0.5}
  - {metric: rms_error_deg.csc.seg2.theta, op: "<=", limit: 0.5}
  - {metric: rms_error_deg.csc.seg2.delta, op: "<=", limit: 0.5}
  - {metric: rms_error_deg.csc.seg3.theta, op: "<=", limit: 0.5}
  - {metric: rms_error_deg.csc.seg3.delta, op: "<=", limit: 0.5}
