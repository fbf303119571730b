# Ch. VI, configuration-space virtual fixture (Algorithm 3, III.43): telemanipulation of turbt
# while the master pulls the tip back 25 mm along the base z axis, so segment 1 retracts into the
# resectoscope from Psi_s = [theta1, delta1, theta2, delta2, q_ins] = [60, 0, 60, 180, 0] deg / mm
# (the reference's order; here [insertion, seg1.theta, seg1.delta, seg2.theta, seg2.delta]).
# Inside the tube theta1 must stay above theta1,safe; the prioritised task (tool-frame v_z,
# w_x, w_y first) continues with the remaining coordinates.
name: turbt-retract
description: "Ch. VI resectoscope virtual fixture: turbt retracts into the resectoscope under telemanipulation from [60, 0, 60, 180, 0]"
robot: turbt
units: mm
angles: deg
duration: 5
seed: 1
controller:
  type: teleop
  compensation: true
  teleop: {task: prioritized, q_dot_max: 10}
  fixture: {type: resectoscope, kd: 20}
trajectory:
  type: hold
  from: [0, 60, 0, 60, 180]
master:
  type: targets
  rotation_frame: base
  hold: 5
  targets:
    # The start tip pose ([15.112, 0.6, 57.521] mm, rotation I: the two bends cancel) moved
    # 25 mm back along the base z axis: q_ins near -27 mm, where theta1,safe is about 81 deg.
    - {position: [15.112, 0.6, 32.521], rpy: [0, 0, 0]}
checks:
  - {metric: vf.violation_deg.max, op: "<=", limit: 0.5}
  - {metric: vf.violation_deg.max_commanded, op: "<=", limit: 0}
  # The primary task continues: along the tool axis and its direction (the lateral position is
  # the secondary task, which a straightened segment 1 cannot keep).
  - {metric: teleop.model_axial_error_mm.final, op: "<=", limit: 0.5}
  - {metric: teleop.model_tilt_error_deg.final, op: "<=", limit: 1.0}
