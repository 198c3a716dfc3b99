# Test fixture: the paper's Example 1 (positive costs, ALGORITHM.md erratum 3), tuned to settle
# within t_end = 20: cost_scale 0.04 (same minimiser (0.7, 0.3, 0.3, 0.7)), physical layer on.
# Measured: max |y - y*| ~ 1e-4 at t_end.
network: network.yaml
problem: problem.yaml
seed: 1
simulation:
  t_end: 20.0
  output_dt: 0.05
  cost_scale: 0.04
  physical: true
  trigger:
    rule: decentralized
    gamma: auto
    r_min: auto
output:
  dir: out
