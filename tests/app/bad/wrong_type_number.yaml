# t_end must be a number.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation:
  t_end: ten
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 12:10
# expect: simulation.t_end
# expect: ten
# expect: expected a number
