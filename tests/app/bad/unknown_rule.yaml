# British spelling of the rule.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation:
  t_end: 1
  trigger: {rule: decentralised}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 10:19
# expect: simulation.trigger.rule
# expect: decentralised
# expect: did you mean 'decentralized'
