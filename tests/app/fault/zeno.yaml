# The absolute rule with a tiny threshold: |e| >= 1e-13 fires again almost at once after every
# broadcast (a Zeno symptom), which the broadcast-rate limit must stop. app_reliability_test.cpp.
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
  t_end: 10
  trigger: {rule: absolute, threshold: 1.0e-13}
