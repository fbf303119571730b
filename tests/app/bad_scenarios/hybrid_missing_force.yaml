robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    contact: {type: point, direction: [1, 0, 0]}
    motion: {type: hold}
