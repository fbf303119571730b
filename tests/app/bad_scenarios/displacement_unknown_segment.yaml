# The displacement test names segments of the robot.
robot: bajo3seg
sensing:
  collision:
    displacement: {segments: [seg1, seg4]}
