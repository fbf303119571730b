name: bad
plant:
  servo:
    kp: 100
    kq: 2
