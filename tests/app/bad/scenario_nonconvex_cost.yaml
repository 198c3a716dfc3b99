# A cost change to a concave quadratic.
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
    cost: {agent: b, a: -2}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 14:25
# expect: scenario[0].cost.a
# expect: -2
# expect: a > 0
# expect: agent b
