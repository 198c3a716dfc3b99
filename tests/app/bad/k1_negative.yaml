# The paper's k1 < 0 makes the observer unstable (ALGORITHM.md erratum 2).
network:
  agents:
    - id: a
      plant: {p: "-x", b: 1}
      observer: {eps: 0.01, k1: -2, k2: 1}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 6:33
# expect: agent a
# expect: k1 = -2
# expect: -2
# expect: > 0
# expect: Hurwitz
