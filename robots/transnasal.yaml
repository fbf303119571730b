# Trans-nasal system of Bajo (2013), Ch. VI: a passive stem inserted through a 34 Fr
# nasopharyngeal tube, then the insertion of the active part, then two active continuum
# segments of 5 mm diameter with 3 backbones each.
# Psi = [stem.theta, stem.delta, insertion, seg1.theta, seg1.delta, seg2.theta, seg2.delta]
# is the reference's [theta1, delta1, q_ins, theta2, delta2, theta3, delta3] in the same
# (chain) order: the reference's segments 2 and 3 are named seg1 and seg2 here.
# The reference gives no dimensions of this robot: every number below except the 5 mm
# diameter and the 3 backbones per segment is chosen.
name: transnasal
summary: "Trans-nasal system (Ch. VI): passive stem, insertion, two active 5 mm segments"
units: mm
angles: deg
stages:
  # The passive stem. In the reference the stem's length equals q_ins (its shape is measured
  # by a 6-DoF sensor at the base of the active part, VI.51-VI.52); here its length is FIXED
  # at 120 mm (chosen) and the insertion stage below moves the active part beyond it.
  # Chosen: a PTFE-coated tube 5.0/4.0 mm (E 0.5 GPa, G 0.17 GPa), bending up to 90 deg.
  - type: segment
    name: stem
    passive: true
    length: 120
    disks: 2
    theta_limits: [0, 90]
    primary: {od: 5.0, id: 4.0, E: 5.0e8, G: 1.7e8}
  # Insertion of the active part along the stem's end tangent; stroke 0 ... 40 mm (chosen).
  - {type: insertion, name: insertion, axis: [0, 0, 1], limits: [0, 40]}
  # Chosen: L 25 mm and 20 mm, pitch radius 1.8 mm, NiTi primary tube 0.889/0.762 mm,
  # secondary wires 0.4 mm and 0.3 mm, 7 and 6 disks, segment 2's backbones rotated 60 deg;
  # lines 400 mm through the stem (bent 90 deg in total), friction 0.1, backlash 0.02 mm.
  - type: segment
    name: seg1
    length: 25
    pitch_radius: 1.8
    backbones: 3
    backbone_offset: 0
    disks: 7
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.4, id: 0}
    line: {length: 400, E: 6.5e10, od: 0.4, id: 0, mu: 0.1, wrap_angle: 90, backlash: 0.02, preload: 0}
  - type: segment
    name: seg2
    length: 20
    pitch_radius: 1.8
    backbones: 3
    backbone_offset: 60
    disks: 6
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.3, id: 0}
    line: {length: 400, E: 6.5e10, od: 0.3, id: 0, mu: 0.1, wrap_angle: 90, backlash: 0.02, preload: 0}
