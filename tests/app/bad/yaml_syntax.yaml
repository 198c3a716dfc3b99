# A flow sequence that is never closed.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: [[a, b]
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 6:1
# expect: YAML syntax error
