name: bad
duration: fast
