# An edge from an agent to itself.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b], [b, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 6:19
# expect: network.edges[1]
# expect: self-loop
# expect: from b to itself
