# Transurethral (TURBT) system of Bajo (2013), Ch. VI: an insertion stage carrying two
# continuum segments of 5 mm diameter with 3 push-pull backbones each (7 actuated axes), and a
# tool deployed through one of the access channels (VI.33).
# The reference orders Psi = [theta1, delta1, theta2, delta2, q_ins] (VI.34); here the
# coordinates follow the chain: Psi = [insertion, seg1.theta, seg1.delta, seg2.theta, seg2.delta].
# The reference gives no dimensions of this robot: every number below except the 5 mm
# diameter and the 3 backbones per segment is chosen (plausible for a 5 mm two-segment robot).
name: turbt
summary: "Transurethral system (Ch. VI): insertion stage + two 5 mm segments + tool channel"
units: mm
angles: deg
stages:
  # VI.32: p_1^0 = [0, 0, q_ins]. Stroke -30 ... 50 mm (chosen): q_ins = 0 puts the base of
  # segment 1 at the resectoscope's end, q_ins < 0 retracts segment 1 into it (Algorithm 3,
  # III.43; fully inside at -L1 = -30 mm).
  - {type: insertion, name: insertion, axis: [0, 0, 1], limits: [-30, 50]}
  # Chosen: L1 30 mm, L2 25 mm, pitch radius 1.8 mm, NiTi primary tube 0.889/0.762 mm,
  # secondary wires 0.4 mm (segment 1) and 0.3 mm (segment 2), 7 and 6 disks; segment 2's
  # backbones rotated 60 deg so the 6 backbones use 6 distinct holes of segment 1's disks.
  # line (chosen): 300 mm straight NiTi lines, friction 0.1, backlash 0.02 mm.
  - type: segment
    name: seg1
    length: 30
    pitch_radius: 1.8
    backbones: 3
    backbone_offset: 0
    disks: 7
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.4, id: 0}
    line: {length: 300, E: 6.5e10, od: 0.4, id: 0, mu: 0.1, wrap_angle: 0, backlash: 0.02, preload: 0}
  - type: segment
    name: seg2
    length: 25
    pitch_radius: 1.8
    backbones: 3
    backbone_offset: 60
    disks: 6
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.3, id: 0}
    line: {length: 300, E: 6.5e10, od: 0.3, id: 0, mu: 0.1, wrap_angle: 0, backlash: 0.02, preload: 0}
  # VI.33: p_4 = p_3 + R_3 [r_c cos(beta), r_c sin(beta), d_3]. Chosen: r_c = 1.2 mm,
  # beta = 30 deg (between the backbones), d_3 = 5 mm (the tool stands 5 mm out of the end disk).
  # 1.2 cos(30 deg) = 1.0392304845413263, 1.2 sin(30 deg) = 0.6.
  - {type: tool_offset, name: tool, position: [1.0392304845413263, 0.6, 5], rpy: [0, 0, 0]}
