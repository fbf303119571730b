robot: probe1seg
plant:
  probe_radius: 0.005
  tip_force_sensor: false
controller:
  type: hybrid
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
    source: {type: tip_sensor}
