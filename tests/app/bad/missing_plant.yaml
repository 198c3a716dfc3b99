# physical: true needs a plant for every agent.
network:
  agents:
    - {id: a, x0: 0}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:7
# expect: agent a
# expect: missing key 'plant'
