# cost_scale 1e-300: M_lo^2 underflows, the admissible gamma bound is 0 and gamma auto with it.
network:
  agents:
    - {id: a, plant: {p: "-x", b: 1}}
    - {id: b, plant: {p: "-x", b: 1}}
  edges: [[a, b]]
problem:
  costs: {a: {a: 1}, b: {a: 2}}
simulation: {t_end: 1, cost_scale: 1e-300}
# ---- expected (the test reads these lines; keep them last so positions stay)
# expect: simulation.trigger.gamma of a = auto: the admissible bound is 0
# expect: M_lo = 2e-300
# expect: or an explicit gamma
