name: bad
units: mm
angles: deg
stages:
  - {type: tool_offset, name: tool, rotation: [[1, 0, 0], [0, 1, 0]]}
