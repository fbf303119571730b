name: bad
checks:
  - metric: tip.rms_error
    op: "=<"
    limit: 0.001
