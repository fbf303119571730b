# Telemanipulation of bajo3seg from a recorded master motion (Algorithms 1 and 2, redundancy
# resolution, resolved rates, inverse position, actuation compensation) against the plant's
# default, non-ideal actuation. The master file (scenarios/data/teleop-track.csv, written by
# scripts/make_master_track.py) has reaches with small rotations, tremor, a clutch episode
# (re-registration) and ends at rest from 7 s.
name: teleop-track
description: "Telemanipulation of bajo3seg from a recorded master motion (reaches, rotations, a clutch episode), ending at rest"
robot: bajo3seg
angles: deg
duration: 10
seed: 1
controller:
  type: teleop
  compensation: true
  teleop: {task: full, q_dot_max: 0.01}
trajectory:
  type: hold
  from: [60, 0, 60, 90, 60, 0]
master:
  type: csv
  file: data/teleop-track.csv
  scale: 1
checks:
  # The controller reaches eps_p and eps_o at rest (its model tip against the master's pose).
  - {metric: teleop.model_pos_error_mm.final, op: "<=", limit: 0.5}
  - {metric: teleop.model_ori_error_deg.final, op: "<=", limit: 1.0}
  # No actuator faster than the configured limit (10 mm/s, 1 % for the step's curvature).
  - {metric: teleop.max_joint_speed_mm_s, op: "<=", limit: 10.1}
  - {metric: teleop.rate_rejections, op: "==", limit: 0}
