# An edge names an agent that does not exist.
network:
  agents:
    - {id: x11, plant: {p: "-x", b: 1}}
    - {id: x12, plant: {p: "-x", b: 1}}
  edges:
    - [x11, x21]
problem:
  costs: {x11: {a: 1}, x12: {a: 2}}
  constraints:
    - {name: sum, terms: {x11: 1, x12: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 7:13
# expect: network.edges[0][1]
# expect: x21
# expect: no agent has this id
# expect: did you mean 'x11'
