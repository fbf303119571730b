robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force:
      setpoints: [{time: 0, force: 0.1}]
    gains:
      kd_force: 3
