# Ids are letters, digits, _ . - only.
network:
  agents:
    - {id: "gen 1", plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {gen1: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:12
# expect: network.agents[0].id = 
# expect: "gen 1"
# expect: letters, digits
