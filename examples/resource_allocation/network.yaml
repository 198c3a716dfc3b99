# Example 1 of the paper (resource allocation, n = 4): agents, plants, observers, graph.
#
# Agent x_ij is the amount of task j done by agent i.  Its plant is
#     dx/dt = (a + da) x + (b + db) u
# with the nominal (known) a, b of the paper, A = [-2 -3; -4 -5], B = [2 3; 4 5], and
# model errors da, db that the controller does not know.  They are drawn once per run
# from the config's `seed`:
#     da uniform in [-0.5, 0.5] * |a|   (a + da stays negative: the plant stays stable)
#     db uniform in [-0.2, 0.2] * b     (b + db stays within 20 % of b, far from 0)
# `rho_b` is the matching known bound |db| <= 0.2 b, `lipschitz` the Lipschitz constant
# |a| of the nominal p(x) = a x.  With them the simulator evaluates the paper's sufficient
# observer condition (L_p + rho_b / b) k2 < L(k1, k2) = 2.414 (k1 = 2, k2 = 1); it holds
# only for x11 and is reported as a warning for the others.  It is sufficient, not
# necessary: all four agents track y with these gains.
defaults:
  observer: {eps: 0.01, k1: 2.0, k2: 1.0, alpha: -5.0}
agents:
  - id: x11
    x0: 0.0
    params:
      da: {uniform: [-1.0, 1.0]}
      dbv: {uniform: [-0.4, 0.4]}
    plant: {p: "-2*x", b: 2.0, dp: "da*x", db: dbv, lipschitz: 2.0, rho_b: 0.4}
  - id: x12
    x0: 0.0
    params:
      da: {uniform: [-1.5, 1.5]}
      dbv: {uniform: [-0.6, 0.6]}
    plant: {p: "-3*x", b: 3.0, dp: "da*x", db: dbv, lipschitz: 3.0, rho_b: 0.6}
  - id: x21
    x0: 0.0
    params:
      da: {uniform: [-2.0, 2.0]}
      dbv: {uniform: [-0.8, 0.8]}
    plant: {p: "-4*x", b: 4.0, dp: "da*x", db: dbv, lipschitz: 4.0, rho_b: 0.8}
  - id: x22
    x0: 0.0
    params:
      da: {uniform: [-2.5, 2.5]}
      dbv: {uniform: [-1.0, 1.0]}
    plant: {p: "-5*x", b: 5.0, dp: "da*x", db: dbv, lipschitz: 5.0, rho_b: 1.0}
# The constraints couple x11-x12 (agent1), x21-x22 (agent2), x11-x21 (task1) and
# x12-x22 (task2): compatibility needs exactly these four edges, a 4-cycle.
edges:
  - [x11, x12]
  - [x21, x22]
  - [x11, x21]
  - [x12, x22]
