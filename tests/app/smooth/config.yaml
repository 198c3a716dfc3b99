# Test fixture: three agents with a non-quadratic cost (expression of z and a param k), a
# nonlinear plant with a disturbance, and timed changes of the cost's param and of the rhs.
# After both changes the optimum solves 0.04 z^3 + 2 k z = 3 z - 1 = 4 z (= lambda) with
# k = 2 and z_a + z_b + z_c = 1.5 (costs: 0.01 z^4 + k z^2, 1.5 z^2 - z, 2 z^2).
network:
  defaults:
    params: {k: 1.0}
  agents:
    - {id: a, x0: 1, plant: {p: "-x + 0.1*sin(x)", b: 1, w: "0.01*sin(t)"}}
    - {id: b, x0: 0, plant: {p: "-2*x", b: 2}}
    - {id: c, x0: 0, plant: {p: "-x", b: 1}}
  edges: [[a, b], [b, c], [a, c]]
problem:
  costs:
    a: {f: "0.01*z^4 + k*z^2", df: "0.04*z^3 + 2*k*z", curvature: [2.0, 16.0]}
    b: {a: 1.5, b: -1}
    c: {a: 2}
  constraints:
    - {name: s, terms: {a: 1, b: 1, c: 1}, rhs: 3}
simulation:
  t_end: 20
  output_dt: 0.1
  cost_scale: 0.2
scenario:
  - {at: 10, cost: {agent: a, params: {k: 2.0}}}
  - {at: 12, rhs: {constraint: s, scale: 0.5}}
