# f'' x cost_scale = 2e307 x 10 = inf: M_lo = M_hi = inf reached the KKT solve ("Schur
# complement factorisation failed", exit 3 on --validate). Now: input error at the cost.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1e307}, b: {a: 1e307}}
  constraints: [{name: c, terms: {a: 1, b: 1}, rhs: 1}]
simulation: {t_end: 0.2, cost_scale: 10}
