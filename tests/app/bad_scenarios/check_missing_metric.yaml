name: bad
checks:
  - op: "<="
    limit: 1
