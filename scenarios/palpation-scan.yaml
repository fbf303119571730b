# Ch. V, shape estimation set-up: a short force-regulated raster over the diamond phantom
# (the `shape-estimation` experiment's, docs/mapping.md) with probe1seg under hybrid
# motion/force control of the runner (docs/scenarios.md "Hybrid motion/force control"). The
# probe starts at insertion 20 mm, theta 72 deg (its centre about 7 mm from the axis, short of
# the phantom), approaches along x under full motion control, engages on a sensed 3 g, settles
# for 1 s and then follows two 10 mm lines along z (4 mm apart along y) over the plateau and the
# slopes at 5 mm/s while the force branch holds 10 g. Feedback: the intrinsic estimator with the
# V.14 tables of a calibration scan run at the start. The phantom's base face is the plane
# x = 18 mm, centred on the model's tip height at the start (50.05 mm).
name: palpation-scan
description: "Ch. V: a force-regulated raster (10 g, intrinsic sensing) over the diamond phantom with probe1seg; contact must never be lost"
robot: probe1seg
units: mm
angles: deg
duration: 9
seed: 1
rates: {force: 200, record: 100}
plant:
  probe_radius: 5
environment:
  obstacles:
    - type: diamond_block
      name: diamond phantom
      center: [18, 0, 50.0528]
      rpy: [0, -90, 0]
      size: [50, 40, 20]
      diamond: {diagonal_x: 30, diagonal_y: 20, height: 5, top: 0.4}
      stiffness: 1000
controller:
  type: hybrid
  compensation: true
  hybrid:
    contact: {type: point, direction: [1, 0, 0]}
    force:
      unit: g
      setpoints:
        - {time: 0, force: 10}
    motion:
      type: raster
      gain: 2
      speed: 5
      transit_speed: 6
      settle_time: 1
      raster: {center: [18, 0, 50.0528], along: [0, 0, 1], across: [0, 1, 0], length: 10, width: 4, lines: 2}
    gains: {kp_force: 20, ki_force: 20}
    source: {type: intrinsic, table: scan}
    engage: {on: contact, threshold: 3, approach_speed: 3, max_approach_time: 5}
    contact_loss: {action: hold, threshold: 0.5, time: 0.1}
trajectory:
  type: hold
  from: {insertion: 20, seg1.theta: 72, seg1.delta: 0}
checks:
  # Issue 8: scans never lose contact while hybrid control is engaged; the raster is finished.
  - {metric: force.engaged, op: "==", limit: 1}
  - {metric: force.contact_lost, op: "==", limit: 0}
  - {metric: motion.raster_completed, op: "==", limit: 1}
