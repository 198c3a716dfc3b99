# Removing b at t = 0.5 leaves a and c without a path (found when the change happens).
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
    - {id: c, plant: {p: "-x", b: 1}}
  edges: [[a, b], [b, c]]
problem:
  costs: {a: {a: 1}, b: {a: 2}, c: {a: 3}}
  constraints:
    - {name: ab, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
scenario:
  - at: 0.5
    disconnect: [b]
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 14:9
# expect: scenario[0]
# expect: t = 0.5
# expect: disconnected
