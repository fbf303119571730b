robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
    contact:
      type: line
      direction: [1, 0, 0]
