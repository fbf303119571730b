# One arm of the Insertable Robotic Effectors Platform (IREP) of Bajo (2013), Ch. VI:
# a planar two-axis parallel stage, two continuum segments with 4 NiTi backbones each whose
# opposing backbones are coupled to one actuator (2 actuators per segment, q4 ... q7), and a
# wrist roll of +-60 deg (q8). Psi = [b_x, b_z, theta1, delta1, theta2, delta2, gamma] (7),
# q = [parallel.x, parallel.z, seg1.b1, seg1.b2, seg2.b1, seg2.b2, wrist] (7).
# Not modelled: the stem insertion q1 (VI.8) and the gripper jaw q9. The parallel stage's
# joints are b_x and b_z themselves (the linkage map VI.9-VI.10 is taken as the identity).
# Where no number is given in the reference, the value is chosen (marked so below).
name: irep
summary: "One IREP arm (Ch. VI): parallel stage, two coupled 4-backbone segments, wrist roll"
units: mm
angles: deg
stages:
  # Stroke (chosen): b_x -5 ... 15 mm (the reference's backlash dead band spans x = 3.8 ... 15 mm),
  # b_z -5 ... 5 mm. Frame {1} keeps the orientation of frame {0} (VI.2).
  - {type: planar, name: parallel, x_limits: [-5, 15], z_limits: [-5, 5]}
  # Chosen: L1 30 mm, L2 25 mm, pitch radius r = 2 mm (an arm of about 6 mm within the 15 mm
  # incision), 8 disks, NiTi primary tube 0.889/0.762 mm.
  # VI.11-VI.14 use the same angles for both segments (q6 = r (Theta1 cos delta1 + Theta2 cos
  # delta2)): segment 2's backbones run inside segment 1's tubular backbones (0.635/0.508 mm,
  # chosen), as 0.406 mm wires (chosen). Backbones at 0, 90, 180, 270 deg; [[1, 3], [2, 4]]
  # couples the opposing pairs: q4 = r Theta1 cos(delta1) (VI.11), q5 = -r Theta1 sin(delta1)
  # (VI.12, backbone 2 at 90 deg).
  # line (chosen): 350 mm NiTi lines through the stem, bent 30 deg in total, backlash 0.05 mm.
  - type: segment
    name: seg1
    length: 30
    pitch_radius: 2
    backbones: 4
    backbone_offset: 0
    disks: 8
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.635, id: 0.508}
    actuators: [[1, 3], [2, 4]]
    line: {length: 350, E: 6.5e10, od: 0.635, id: 0.508, mu: 0.1, wrap_angle: 30, backlash: 0.05, preload: 0}
  - type: segment
    name: seg2
    length: 25
    pitch_radius: 2
    backbones: 4
    backbone_offset: 0
    disks: 8
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.406, id: 0}
    actuators: [[1, 3], [2, 4]]
    line: {length: 350, E: 6.5e10, od: 0.406, id: 0, mu: 0.1, wrap_angle: 30, backlash: 0.05, preload: 0}
  # Wrist roll +-60 deg; r_w = 1 mm (chosen). Its drive line passes through both segments at
  # line_radius = sqrt(2) r = 2.8284271247461903 mm and line_angle = -45 deg, so its length
  # change there is sum_k sqrt(2) r cos(delta_k - 45 deg) Theta_k = sum_k r (cos delta_k +
  # sin delta_k) Theta_k: the (q4 - q5) terms of VI.15, whose derivative is VI.16-VI.18, plus
  # r_w gamma.
  - {type: wrist_roll, name: wrist, radius: 1.0, limits: [-60, 60], line_radius: 2.8284271247461903, line_angle: -45}
  # The gripper: its frame 10 mm beyond the wrist along z (chosen); the jaw q9 is not modelled.
  - {type: tool_offset, name: gripper, position: [0, 0, 10], rpy: [0, 0, 0]}
