# A misspelt observer key inside an agent.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}, observer: {epsilon: 0.01}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:50
# expect: agent a
# expect: observer
# expect: unknown key 'epsilon'
# expect: eps, k1, k2, alpha
