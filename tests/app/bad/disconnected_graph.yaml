# Agents c and d cannot be reached from a.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
    - {id: c, plant: {p: "-x", b: 1}}
    - {id: d, plant: {p: "-x", b: 1}}
  edges: [[a, b], [c, d]]
problem:
  costs: {a: {a: 1}, b: {a: 2}, c: {a: 1}, d: {a: 1}}
  constraints:
    - {name: ab, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 8:3
# expect: network.edges
# expect: not connected
# expect: c, d
# expect: cannot be reached from a
