# Ch. III, external wrench disturbance: a 100 g calibration weight hung on the tip (0.98 N along
# -z of the base, which points up the robot) at t = 2 s while bajo3seg holds a bent configuration
# under the configuration-space controller. recovery_time_s.<coord>: time from the disturbance
# until the error stays within max(0.5 deg, 2 x its RMS over the second before), docs/experiments.md.
name: csc-disturbance
description: "Ch. III disturbance: a 100 g weight hung on the tip of bajo3seg at 2 s under the configuration-space controller"
robot: bajo3seg
angles: deg
duration: 6
seed: 1
plant:
  tip_wrench: {wrench: [0, 0, -0.981, 0, 0, 0], start: 2}
controller:
  type: csc
  csc: {kp: 4, kd: 0}
  compensation: true
trajectory:
  type: hold
  from: [60, 0, 60, 0, 60, 0]
checks:
  # Every theta back within its band in under a second (joint control alone never recovers).
  - {metric: recovery_time_s.seg1.theta, op: "<=", limit: 1.0}
  - {metric: recovery_time_s.seg2.theta, op: "<=", limit: 1.0}
  - {metric: recovery_time_s.seg3.theta, op: "<=", limit: 1.0}
