name: bad
master:
  type: csv
  file: no_such_master.csv
