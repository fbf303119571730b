name: bad
plant:
  mu: .nan
