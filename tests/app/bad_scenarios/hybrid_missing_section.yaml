robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  compensation: true
