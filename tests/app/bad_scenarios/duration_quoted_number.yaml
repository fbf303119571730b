name: bad
duration: "5"
