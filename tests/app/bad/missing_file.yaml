# The network file does not exist.
network: no_such_network.yaml
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 2:10
# expect: cannot open file
# expect: no_such_network.yaml
