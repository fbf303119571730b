# Three-segment multi-backbone continuum robot of Bajo (2013), Ch. III and IV.
# Numbers from Table III.1 unless marked "chosen": the reference gives none for them.
name: bajo3seg
summary: "Three-segment robot of Ch. III-IV (Table III.1): 3 NiTi backbones per segment, 9 actuators"
units: mm
angles: deg
stages:
  # Table III.1 gives one backbone size per segment; the primary and the secondary backbones
  # of a segment are taken to be the same NiTi SE508 tube (E = 6.5e4 N/mm^2, Table V.1).
  # Disks: the contact tables list d0 (base) ... d7 (end), so 8 disks per segment.
  # backbone_offset (chosen): 0, 40 and 80 deg, so the 9 backbones sit in 9 distinct holes
  # 40 deg apart in the disks of segment 1. (The diameters of Table III.1 would also let the
  # backbones of a distal segment run inside the tubes of the proximal one at offset 0.)
  # line (chosen): the backbone itself continues 250 mm, straight, to the nine-axis actuation
  # unit; backlash 0.02 mm, friction 0.1, no preload.
  - type: segment
    name: seg1
    length: 50
    pitch_radius: 3
    backbones: 3
    backbone_offset: 0
    disks: 8
    theta_limits: [0, 90]
    primary: {od: 0.889, id: 0.762, E: 6.5e10, G: 2.44e10}
    secondary: {od: 0.889, id: 0.762, E: 6.5e10, G: 2.44e10}
    line: {length: 250, E: 6.5e10, od: 0.889, id: 0.762, mu: 0.1, wrap_angle: 0, backlash: 0.02, preload: 0}
  - type: segment
    name: seg2
    length: 49
    pitch_radius: 3
    backbones: 3
    backbone_offset: 40
    disks: 8
    theta_limits: [0, 90]
    primary: {od: 0.635, id: 0.508, E: 6.5e10, G: 2.44e10}
    secondary: {od: 0.635, id: 0.508, E: 6.5e10, G: 2.44e10}
    line: {length: 250, E: 6.5e10, od: 0.635, id: 0.508, mu: 0.1, wrap_angle: 0, backlash: 0.02, preload: 0}
  - type: segment
    name: seg3
    length: 45
    pitch_radius: 3
    backbones: 3
    backbone_offset: 80
    disks: 8
    theta_limits: [0, 90]
    primary: {od: 0.406, id: 0, E: 6.5e10, G: 2.44e10}      # wire
    secondary: {od: 0.406, id: 0, E: 6.5e10, G: 2.44e10}    # wire
    line: {length: 250, E: 6.5e10, od: 0.406, id: 0, mu: 0.1, wrap_angle: 0, backlash: 0.02, preload: 0}
