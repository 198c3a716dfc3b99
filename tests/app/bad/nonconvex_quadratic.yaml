# The paper's printed Example 1 cost -5 x^2 is concave (ALGORITHM.md erratum 3).
network:
  agents:
    - {id: x11, plant: {p: "-2*x", b: 2}}
    - {id: x12, plant: {p: "-3*x", b: 3}}
  edges: [[x11, x12]]
problem:
  costs:
    x11: {a: -5.0}
    x12: {a: 15.0}
  constraints:
    - {name: agent1, terms: {x11: 1, x12: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 9:14
# expect: costs.x11.a
# expect: -5.0
# expect: a > 0
# expect: agent x11
# expect: convex
