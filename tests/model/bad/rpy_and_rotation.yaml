name: bad
units: mm
angles: deg
stages:
  - type: tool_offset
    name: tool
    rpy: [0, 0, 0]
    rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
