# r_min must be below gamma.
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
  trigger:
    gamma: {a: 0.01}
    r_min: {a: 0.02}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 15:16
# expect: simulation.trigger.r_min of a = 0.02
# expect: gamma = 0.01
