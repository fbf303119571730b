name: bad
master:
  type: csv
  file: malformed_master.csv
