# Constraint task1 couples x11 and x21, which are not adjacent (augmented Lagrangian).
network:
  agents:
    - {id: x11, plant: {p: "-x", b: 1}}
    - {id: x12, plant: {p: "-x", b: 1}}
    - {id: x21, plant: {p: "-x", b: 1}}
  edges: [[x11, x12], [x12, x21]]
problem:
  costs: {x11: {a: 1}, x12: {a: 2}, x21: {a: 3}}
  constraints:
    - {name: agent1, terms: {x11: 1, x12: 1}, rhs: 1}
    - {name: task1, terms: {x11: 1, x21: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 12:14
# expect: constraint task1
# expect: x11 and x21
# expect: not adjacent
# expect: [x11, x21]
# expect: lagrangian: regular
# expect: require_compatibility: false
