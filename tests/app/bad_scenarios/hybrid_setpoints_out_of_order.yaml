robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force:
      unit: g
      setpoints:
        - time: 2
          force: 5
        - force: 10
          time: 1
