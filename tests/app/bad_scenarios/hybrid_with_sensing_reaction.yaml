robot: probe1seg
plant:
  probe_radius: 0.005
  tip_force_sensor: true
controller:
  type: hybrid
  hybrid:
    force: {setpoints: [{time: 0, force: 0.1}]}
    source: {type: tip_sensor}
sensing:
  collision:
    enabled: true
    detectors: smd
    reaction: stop_segments
