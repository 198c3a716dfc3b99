# muparser's assignment operator is not part of the expression syntax (x = 3 would overwrite x).
network:
  agents:
    - {id: a, plant: {p: "x = 3", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:26
# expect: agent a: plant.p
# expect: assignment '=' at position 2 is not allowed
