# dx/dt = x^2 + ... from x0 = 2 blows up in finite time (about t = 0.5): the state becomes
# non-finite unless the divergence bound catches it first. Used by app_reliability_test.cpp.
network:
  agents:
    - {id: a, x0: 2.0, plant: {p: "x^2", b: 1}, observer: {eps: 1.0}}
    - {id: b, x0: 0.0, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: 1}
simulation: {t_end: 5, integrator: {exact_linear: false}}
