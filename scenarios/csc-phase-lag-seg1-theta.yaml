# Ch. III, phase lag: a sinusoid on seg1.theta under the configuration-space controller.
name: csc-phase-lag-seg1-theta
description: "Ch. III phase lag: seg1.theta = 60 + 10 sin(2 pi 0.5 t) deg under the configuration-space controller"
robot: bajo3seg
angles: deg
duration: 8
seed: 1
controller:
  type: csc
  csc: {kp: 4, kd: 0}
trajectory:
  type: sinusoid
  # the centre configuration; the other segments hold still
  from: [60, 0, 60, 0, 60, 0]
  coordinate: seg1.theta
  amplitude: 10
  frequency: 0.5
checks:
  # Joint control alone (controller.type=joint, controller.compensation=false) lags 8.0 deg here;
  # the figure of issue 6 is a cut of at least 30 %: 5.6 deg.
  - {metric: phase_lag_deg.csc.seg1.theta.f0_5, op: "<=", limit: 5.6}
  - {metric: phase_lag_deg.csc.seg1.theta.f0_5, op: ">=", limit: 0}
