# A cost for an agent that does not exist.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs:
    a: {a: 1}
    q: {a: 1}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 9:5
# expect: problem.costs
# expect: 'q'
# expect: not an agent id
