name: bad
plant:
  ideal: [true]
