name: bad
plant:
  tracker:
    dropout_rate: 1.5
