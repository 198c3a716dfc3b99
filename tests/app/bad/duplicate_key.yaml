# The same key twice in one mapping.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  t_end: 1
  t_end: 2
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 10:3
# expect: duplicate key 't_end'
# expect: :9:3
