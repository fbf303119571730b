robot: probe1seg
plant: {probe_radius: 0.005}
controller:
  type: hybrid
  hybrid:
    force:
      unit: g
      setpoints:
        - time: 0
          force: 5
          ramp: 1.5
        - time: 1
          force: 10
