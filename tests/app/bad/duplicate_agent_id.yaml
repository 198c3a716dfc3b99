# Two agents with the same id.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 5:12
# expect: network.agents[1].id
# expect: = a
# expect: duplicate agent id
# expect: :4:12
