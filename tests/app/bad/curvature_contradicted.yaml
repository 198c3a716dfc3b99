# f = z^4 has f'' = 12 z^2, which is not within [1, 2].
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs:
    a: {f: "z^4", df: "4*z^3", curvature: [1, 2]}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 8:43
# expect: problem.costs.a
# expect: contradicts
# expect: [1, 2]
# expect: curvature_sample
