name: bad
units: cm
