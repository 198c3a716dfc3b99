# muparser's comma-separated results: dp = "0.1*x, 5" evaluated to its last item, 5.
# Now: input error, "2 comma-separated results; expected one expression".
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1, dp: "0.1*x, 5"}}
    - {id: b, plant: {p: "-x, -2*x, x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints: [{name: c, terms: {a: 1, b: 1}, rhs: 1}]
simulation: {t_end: 0.2}
