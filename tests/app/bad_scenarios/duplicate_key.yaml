name: bad
duration: 5
seed: 2
duration: 6
