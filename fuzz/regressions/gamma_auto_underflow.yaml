# gamma: auto with cost_scale 1e-300: M_lo^2 underflows and the admissible gamma bound is 0.
# Now: input error naming the bound, M_lo, M_hi and cost_scale.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints: [{name: c, terms: {a: 1, b: 1}, rhs: 1}]
simulation: {t_end: 0.2, cost_scale: 1e-300}
