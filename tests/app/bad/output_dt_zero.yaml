# output_dt must be > 0.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  t_end: 1
  output_dt: 0
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 10:14
# expect: simulation.output_dt
# expect: = 0
# expect: > 0
