robot: probe1seg
plant:
  probe_radius: 0.005
  tip_force_sensor: true
controller:
  type: hybrid
  reaction: hold
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
    source: {type: tip_sensor}
