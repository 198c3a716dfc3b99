# simulation must be a mapping.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: [1, 2]
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 8:13
# expect: simulation
# expect: expected a mapping
# expect: list
