# The teleop-track master motion driving the transurethral robot `turbt` (Ch. VI): 5 coordinates
# [insertion, seg1.theta, seg1.delta, seg2.theta, seg2.delta], so the 5-DoF task that ignores roll
# about the tool axis (III.28-III.31).
name: teleop-track-turbt
description: "Telemanipulation of turbt (5-DoF task, roll ignored) from the recorded master motion of teleop-track"
robot: turbt
units: mm
angles: deg
duration: 10
seed: 1
controller:
  type: teleop
  compensation: true
  teleop: {task: five_dof, q_dot_max: 10}
trajectory:
  type: hold
  from: [20, 60, 0, 60, 180]
master:
  type: csv
  file: data/teleop-track.csv
  scale: 1
checks:
  - {metric: teleop.model_pos_error_mm.final, op: "<=", limit: 0.5}
  - {metric: teleop.model_ori_error_deg.final, op: "<=", limit: 1.0}
  - {metric: teleop.max_joint_speed_mm_s, op: "<=", limit: 10.1}
  - {metric: teleop.rate_rejections, op: "==", limit: 0}
