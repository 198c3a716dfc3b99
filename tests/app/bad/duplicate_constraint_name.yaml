# Two rows named r1.
network:
  agents:
    - {id: x, plant: {p: "-x", b: 1}}
    - {id: y, plant: {p: "-x", b: 1}}
  edges: [[x, y]]
problem:
  costs: {x: {a: 1}, y: {a: 2}}
  constraints:
    - {name: r1, terms: {x: 1, y: 1}, rhs: 1}
    - {name: r1, terms: {x: 1, y: -1}, rhs: 0}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 11:14
# expect: problem.constraints[1].name = r1: duplicate constraint name (first at
# expect: :10:14); expected unique names
