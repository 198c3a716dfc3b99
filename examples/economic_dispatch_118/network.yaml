# The paper's Example 2: 59 generators of a 118-bus system (synthetic data drawn
# from the paper's ranges by tools/gen_economic_dispatch.py --seed 2024; do not edit,
# regenerate).
# Plant of generator i:  dP/dt = (r + dr) P + (s + ds) u  with nominal r in [5, 10]
# (unstable open loop, stabilised by the ADRC controller) and s in [7, 8]; the
# model errors dr in [-0.5, 0.5], ds in [-0.3, 0.3] are drawn by the simulator from
# the config's seed and unknown to the controller (rho_b = the ds bound).
# x0 = Pd_i: each area starts by covering its own load (feasible start).
# Graph: ring g1-g2-...-g59-g1 plus the paper's chords (1,4), (15,25), (25,35), (35,45), (45,50).
defaults:
  observer: {eps: 0.005, k1: 2.0, k2: 1.0, alpha: -5.0}
agents:
  - id: g1
    x0: 79.57
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.226*x", b: 7.813, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g2
    x0: 155.81
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.657*x", b: 8.0, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g3
    x0: 63.78
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.06*x", b: 7.058, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g4
    x0: 103.59
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.006*x", b: 7.427, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g5
    x0: 5.83
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "9.327*x", b: 7.844, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g6
    x0: 182.01
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.153*x", b: 7.995, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g7
    x0: 101.18
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "9.7*x", b: 7.999, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g8
    x0: 205.97
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.49*x", b: 7.844, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g9
    x0: 71.79
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.306*x", b: 7.264, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g10
    x0: 40.73
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.308*x", b: 7.25, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g11
    x0: 106.38
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.513*x", b: 7.8, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g12
    x0: 35.57
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.279*x", b: 7.125, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g13
    x0: 175.18
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.659*x", b: 7.162, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g14
    x0: 178.62
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.8*x", b: 7.544, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g15
    x0: 185.96
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.051*x", b: 7.208, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g16
    x0: 241.75
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.086*x", b: 7.586, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g17
    x0: 225.79
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.783*x", b: 7.687, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g18
    x0: 64.25
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.323*x", b: 7.496, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g19
    x0: 76.7
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.665*x", b: 7.225, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g20
    x0: 258.4
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.537*x", b: 7.916, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g21
    x0: 11.19
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.608*x", b: 7.363, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g22
    x0: 273.48
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "9.699*x", b: 7.231, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g23
    x0: 179.45
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.492*x", b: 7.434, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g24
    x0: 133.7
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.943*x", b: 7.83, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g25
    x0: 191.24
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.022*x", b: 7.761, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g26
    x0: 140.22
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.543*x", b: 7.96, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g27
    x0: 78.86
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.59*x", b: 7.652, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g28
    x0: 84.37
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.237*x", b: 7.518, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g29
    x0: 9.33
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.224*x", b: 7.695, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g30
    x0: 286.97
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.792*x", b: 7.254, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g31
    x0: 50.33
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.57*x", b: 7.826, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g32
    x0: 249.2
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.489*x", b: 7.755, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g33
    x0: 32.32
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.654*x", b: 7.412, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g34
    x0: 170.8
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.855*x", b: 7.799, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g35
    x0: 243.93
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.375*x", b: 7.232, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g36
    x0: 83.08
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.798*x", b: 7.348, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g37
    x0: 56.17
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.255*x", b: 7.496, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g38
    x0: 80.43
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.911*x", b: 7.467, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g39
    x0: 212.61
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.411*x", b: 7.48, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g40
    x0: 196.73
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.171*x", b: 7.488, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g41
    x0: 299.5
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.253*x", b: 7.039, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g42
    x0: 94.81
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.576*x", b: 7.187, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g43
    x0: 117.99
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.062*x", b: 7.68, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g44
    x0: 183.14
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.638*x", b: 7.736, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g45
    x0: 34.82
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "9.976*x", b: 7.936, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g46
    x0: 290.67
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "9.2*x", b: 7.64, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g47
    x0: 254.93
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.351*x", b: 7.889, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g48
    x0: 192.93
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.62*x", b: 7.375, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g49
    x0: 268.38
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.819*x", b: 7.152, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g50
    x0: 154.81
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.897*x", b: 7.155, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g51
    x0: 167.61
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.541*x", b: 7.253, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g52
    x0: 234.71
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.381*x", b: 7.142, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g53
    x0: 43.58
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.681*x", b: 7.59, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g54
    x0: 48.49
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.334*x", b: 7.88, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g55
    x0: 227.55
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "8.762*x", b: 7.522, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g56
    x0: 46.54
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.1*x", b: 7.961, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g57
    x0: 204.22
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "6.928*x", b: 7.445, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g58
    x0: 199.99
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "5.407*x", b: 7.494, dp: "dr*x", db: ds, rho_b: 0.3}
  - id: g59
    x0: 216.18
    params:
      dr: {uniform: [-0.5, 0.5]}
      ds: {uniform: [-0.3, 0.3]}
    plant: {p: "7.821*x", b: 7.41, dp: "dr*x", db: ds, rho_b: 0.3}
edges:
  - [g1, g2]
  - [g2, g3]
  - [g3, g4]
  - [g4, g5]
  - [g5, g6]
  - [g6, g7]
  - [g7, g8]
  - [g8, g9]
  - [g9, g10]
  - [g10, g11]
  - [g11, g12]
  - [g12, g13]
  - [g13, g14]
  - [g14, g15]
  - [g15, g16]
  - [g16, g17]
  - [g17, g18]
  - [g18, g19]
  - [g19, g20]
  - [g20, g21]
  - [g21, g22]
  - [g22, g23]
  - [g23, g24]
  - [g24, g25]
  - [g25, g26]
  - [g26, g27]
  - [g27, g28]
  - [g28, g29]
  - [g29, g30]
  - [g30, g31]
  - [g31, g32]
  - [g32, g33]
  - [g33, g34]
  - [g34, g35]
  - [g35, g36]
  - [g36, g37]
  - [g37, g38]
  - [g38, g39]
  - [g39, g40]
  - [g40, g41]
  - [g41, g42]
  - [g42, g43]
  - [g43, g44]
  - [g44, g45]
  - [g45, g46]
  - [g46, g47]
  - [g47, g48]
  - [g48, g49]
  - [g49, g50]
  - [g50, g51]
  - [g51, g52]
  - [g52, g53]
  - [g53, g54]
  - [g54, g55]
  - [g55, g56]
  - [g56, g57]
  - [g57, g58]
  - [g58, g59]
  - [g59, g1]
  - [g1, g4]
  - [g15, g25]
  - [g25, g35]
  - [g35, g45]
  - [g45, g50]
