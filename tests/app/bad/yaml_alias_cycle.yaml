# An alias inside its own anchor: yaml-cpp links *agents to the list being defined, a cycle.
network:
  agents: &agents
    - {id: a, plant: {p: "-x", b: 1}}
    - *agents
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect: the YAML document nests deeper than 1000 levels
# expect: an alias inside its own anchor
