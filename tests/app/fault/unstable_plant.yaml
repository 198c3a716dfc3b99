# An open-loop unstable plant (pole +20) with an observer far too slow to hold it (eps = 1):
# x explodes. Used by tests/app/app_reliability_test.cpp (Numerical.*).
network:
  defaults:
    observer: {eps: 1.0}
  agents:
    - {id: a, x0: 0.1, plant: {p: "20*x", b: 1}}
    - {id: b, x0: 0.0, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 20}
