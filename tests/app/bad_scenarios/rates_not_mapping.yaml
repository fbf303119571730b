name: bad
rates: [1000, 125]
