# f'' x cost_scale = 2e307 x 10 overflows to inf: M_hi = inf would reach the KKT solve.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 1e307}}
simulation: {t_end: 1, cost_scale: 10}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 8:25
# expect: problem.costs.b
# expect: f'' x cost_scale is [inf, inf]
# expect: positive and finite
