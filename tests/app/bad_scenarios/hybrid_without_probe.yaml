robot: probe1seg
controller:
  type: hybrid
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
