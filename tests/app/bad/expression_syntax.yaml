# An incomplete expression.
network:
  agents:
    - {id: a, plant: {p: "-2*", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:26
# expect: agent a
# expect: plant.p
# expect: "-2*"
# expect: syntax error
