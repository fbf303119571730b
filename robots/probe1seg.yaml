# Single-segment robot with an insertion stage of Bajo (2013), Ch. V (Table V.1), carrying the
# plastic probe (a sphere of 5 mm radius) used for hybrid motion/force control and shape and
# stiffness mapping. Numbers from Table V.1 unless marked "chosen".
# The reference orders Psi = [theta, delta, q_ins] and q = [q1, q2, q3, q_ins]; here the
# coordinates follow the chain (the insertion stage carries the segment), so
# Psi = [insertion, seg1.theta, seg1.delta] and q = [insertion, seg1.b1, seg1.b2, seg1.b3].
name: probe1seg
summary: "Single-segment robot on an insertion stage with a probe (Ch. V, Table V.1)"
units: mm
angles: deg
stages:
  # Insertion along z0; stroke 0 ... 40 mm (chosen).
  - {type: insertion, name: insertion, axis: [0, 0, 1], limits: [0, 40]}
  # r 1.8 mm, L 17.5 mm, beta 120 deg (3 backbones), 0.3 mm NiTi wires (I = 3.9761e-4 mm^4).
  # The primary backbone is taken to be the same 0.3 mm wire (Table V.1 gives one o.d.).
  # disks: 6 (chosen; the reference gives no number for this robot).
  # line: the actuation lines are longer than 300 mm and re-routed by a cone; chosen: 350 mm of
  # 0.3 mm NiTi wire bent through 45 deg in total at the cone, friction 0.1, backlash 0.02 mm,
  # preload 0.5 N (the load cells on the 3 backbones read it).
  - type: segment
    name: seg1
    length: 17.5
    pitch_radius: 1.8
    backbones: 3
    backbone_offset: 0
    disks: 6
    theta_limits: [0, 90]
    primary: {od: 0.3, id: 0, E: 6.5e10, G: 2.44e10}
    secondary: {od: 0.3, id: 0, E: 6.5e10, G: 2.44e10}
    line: {length: 350, E: 6.5e10, od: 0.3, id: 0, mu: 0.1, wrap_angle: 45, backlash: 0.02, preload: 0.5}
  # The probe: d = 13.5 mm from the end disk along its z axis (Table V.1).
  - {type: tool_offset, name: probe, position: [0, 0, 13.5], rpy: [0, 0, 0]}
