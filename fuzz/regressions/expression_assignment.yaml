# muparser's assignment: p = "x = 3" overwrote the plant state x inside the expression (a
# silently different model). Now: input error, "assignment '=' ... is not allowed".
network:
  agents:
    - {id: a, x0: 0.5, plant: {p: "x = 3", b: 1}}
    - {id: b, plant: {p: "-x", b: 1, dp: "x=x*2"}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
  constraints: [{name: c, terms: {a: 1, b: 1}, rhs: 1}]
simulation: {t_end: 0.2}
