# A comma-separated list of results (muparser returns the last one) is not one expression.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1, dp: "0.1*x, 5"}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:42
# expect: agent a: plant.dp
# expect: 2 comma-separated results; expected one expression
