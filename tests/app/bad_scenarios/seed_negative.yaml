name: bad
seed: -3
