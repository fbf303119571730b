name: bad
duration: -1
