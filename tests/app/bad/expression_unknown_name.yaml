# dp uses a name that is neither x, t nor a param.
network:
  agents:
    - id: a
      params: {da: 0.1}
      plant: {p: "-2*x", b: 1, dp: "dq*x"}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 6:36
# expect: agent a
# expect: plant.dp
# expect: "dq*x"
# expect: unknown name 'dq'
# expect: did you mean 'da'
