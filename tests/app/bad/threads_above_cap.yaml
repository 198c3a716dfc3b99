# simulation.threads is capped at 4096 (the message must say so, not only ">= 1").
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  t_end: 1
  threads: 100000
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 10:12
# expect: simulation.threads = 100000
# expect: expected an integer from 1 to 4096
