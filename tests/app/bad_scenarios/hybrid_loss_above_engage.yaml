robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force:
      unit: g
      setpoints: [{time: 0, force: 10}]
    engage: {on: contact, threshold: 2}
    contact_loss:
      threshold: 3
