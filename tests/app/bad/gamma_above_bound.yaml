# args: --validate
# expect-exit: 0
# gamma = 0.5 is above the admissible bound: a warning that gives the bound, not an error.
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
  trigger: {gamma: 0.5, r_min: 0.1}
# ---- expected (the test reads these lines; keep them last so positions stay)
# (costs a z^2: f'' = 2, 4, so M_lo = 2, M_hi = 4 and gamma^2 < min{1/12, 4 / (2 (5 + 12) 6)} = 1/51)
# expect: above the admissible bound 0.14002800840280097
# expect: a = 0.5
