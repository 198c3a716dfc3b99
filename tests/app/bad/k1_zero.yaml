# k1 = 0 is not Hurwitz either.
network:
  defaults:
    observer: {k1: 0}
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
  edges: []
problem:
  costs: {a: {a: 1}}
simulation: {t_end: 1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect-loc: 4:20
# expect: agent a
# expect: k1 = 0 must be > 0
# expect: Hurwitz
