# An rhs change for a constraint that does not exist.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
scenario:
  - at: 0.5
    rhs: {constraint: summ, scale: 1.2}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 14:23
# expect: scenario[0].rhs.constraint
# expect: summ
# expect: did you mean 'sum'
