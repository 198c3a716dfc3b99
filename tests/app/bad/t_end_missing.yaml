# t_end is required.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  output_dt: 0.1
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 9:3
# expect: simulation
# expect: missing key 't_end'
