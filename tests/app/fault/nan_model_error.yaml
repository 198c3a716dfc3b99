# Agent a's model error dp = 0.05 sqrt(x) is not finite once x < 0, which the run reaches (the
# optimum is y* = -1 for both agents, a starts at 0.5). p and dp are both nonlinear, so the run
# evaluates them as one expression: the failure must still name plant.dp. Used by
# app_reliability_test.cpp.
network:
  agents:
    - {id: a, x0: 0.5, plant: {p: "-x - 0.1*x^3", b: 1, dp: "0.05*sqrt(x)"}}
    - {id: b, x0: 0.0, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 1}}
  constraints:
    - {name: sum, terms: {a: 1, b: 1}, rhs: -2}
simulation: {t_end: 5}
