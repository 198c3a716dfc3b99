# a = 0 is not strictly convex.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs:
    a: {a: 0, b: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 8:12
# expect: costs.a.a
# expect: = 0
# expect: a > 0
