# One contact model per segment: bajo3seg has three.
robot: bajo3seg
sensing:
  collision:
    contact_model: [auto, base]
