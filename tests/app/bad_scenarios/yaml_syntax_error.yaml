name: bad
rates: {joint: 1000, config: 125
duration: 5
