# Rows r1 and r2 say x + y = 1 and 2 x + 2 y = 3.
network:
  agents:
    - {id: x, plant: {p: "-x", b: 1}}
    - {id: y, plant: {p: "-x", b: 1}}
  edges: [[x, y]]
problem:
  costs: {x: {a: 1}, y: {a: 2}}
  constraints:
    - {name: r1, terms: {x: 1, y: 1}, rhs: 1}
    - {name: r2, terms: {x: 2, y: 2}, rhs: 3}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 11:14
# expect: constraints are inconsistent
# expect: constraint r2
# expect: rhs 3
# expect: r2 = 2 r1), whose right-hand side requires rhs 2
