# Example 1: four uncertain first-order plants dx = (a + da) x + (b + db) u on a 4-cycle.
defaults:
  observer: {eps: 0.01, k1: 2.0, k2: 1.0, alpha: -5.0}
  params:
    dbv: {uniform: [-0.2, 0.2]}
agents:
  - id: x11
    x0: 0.0
    params:
      da: {uniform: [-1.0, 1.0]}
    plant: {p: "-2*x", b: 2.0, dp: "da*x", db: dbv, lipschitz: 2.0, rho_b: 0.4}
  - id: x12
    params:
      da: {uniform: [-1.5, 1.5]}
    plant: {p: "-3*x", b: 3.0, dp: "da*x", db: dbv}
  - id: x21
    params:
      da: {uniform: [-2.0, 2.0]}
    plant: {p: "-4*x", b: 4.0, dp: "da*x", db: dbv}
  - id: x22
    params:
      da: {uniform: [-2.5, 2.5]}
    plant: {p: "-5*x", b: 5.0, dp: "da*x", db: dbv, w: "0"}
    observer: {eps: 0.005}
edges:
  - [x11, x12]
  - [x21, x22]
  - [x11, x21]
  - [x12, x22]
