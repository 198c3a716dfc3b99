# log(x) at x0 = -1 is not finite.
network:
  agents:
    - {id: a, x0: -1, plant: {p: "log(x)", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:34
# expect: agent a
# expect: plant.p
# expect: "log(x)"
# expect: nan
# expect: x = -1
# expect: finite
