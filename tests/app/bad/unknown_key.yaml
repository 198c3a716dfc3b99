# A misspelt key: did-you-mean suggests t_end.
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
  t_end: 1
  t_edn: 2
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 13:3
# expect: unknown key 't_edn'
# expect: did you mean 't_end'
