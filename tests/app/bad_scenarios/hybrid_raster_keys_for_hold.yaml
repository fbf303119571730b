robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
    motion:
      type: hold
      gain: 2
      speed: 0.004
