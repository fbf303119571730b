# Ch. V, Figure V.9: force steps 5 -> 10 -> 15 g along x on probe1seg at theta = 60 deg
# (delta = 0) against a soft silicone block (300 N/m, linear law), under hybrid motion/force
# control of the runner (docs/hybrid.md, docs/scenarios.md "Hybrid motion/force control"). The
# probe starts 1 mm short of the block, approaches along x under full motion control and
# engages hybrid control once the sensed force reaches 2 g; the tangent directions hold the
# touch point. Feedback: the tip force sensor (for the intrinsic estimator with the scanned V.14
# tables use --set controller.hybrid.source.type=intrinsic). The block's top face is placed
# 1 mm beyond the plant's homed probe sphere (tip at [11.13, 0, 38.46] mm, radius 5 mm).
name: force-step
description: "Ch. V Fig. V.9: force steps 5, 10, 15 g along x on probe1seg at theta = 60 deg, hybrid control engaged on contact"
robot: probe1seg
units: mm
angles: deg
duration: 9.5
seed: 1
rates: {force: 200, record: 100}
plant:
  probe_radius: 5
  tip_force_sensor: true
environment:
  obstacles:
    - {type: block, name: silicone block, center: [17.13, 0, 38.46], rpy: [0, -90, 0], size: [60, 60, 20], stiffness: 300}
controller:
  type: hybrid
  compensation: true
  hybrid:
    contact: {type: point, direction: [1, 0, 0]}
    force:
      unit: g
      settle_window: 1
      setpoints:
        - {time: 0, force: 5}
        - {time: 3.5, force: 10}
        - {time: 6.5, force: 15}
    motion: {type: hold, gain: 2}
    gains: {kp_force: 10, ki_force: 0}
    source: {type: tip_sensor}
    engage: {on: contact, threshold: 2, approach_speed: 3, max_approach_time: 3}
    contact_loss: {action: hold, threshold: 0.5, time: 0.1}
trajectory:
  type: hold
  from: {insertion: 10, seg1.theta: 60, seg1.delta: 0}
checks:
  # Issue 8 figures: rise time <= 1.2 s, overshoot <= 30 %, no lost contact; with tip-sensor
  # feedback the steady state within 1 g of every set-point.
  - {metric: force.engaged, op: "==", limit: 1}
  - {metric: force.steps, op: "==", limit: 3}
  - {metric: force.rise_time_s, op: "<=", limit: 1.2}
  - {metric: force.overshoot, op: "<=", limit: 0.3}
  - {metric: force.contact_lost, op: "==", limit: 0}
  - {metric: force.sse_g, op: "<=", limit: 1}
