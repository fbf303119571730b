name: bad
units: mm
