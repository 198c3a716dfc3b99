# t_end must be > 0.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  t_end: -5
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 9:10
# expect: simulation.t_end
# expect: -5
# expect: > 0
