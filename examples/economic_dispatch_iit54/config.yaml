# Economic dispatch, IIT 54-unit 118-bus data, augmented Lagrangian; see README.md.
network: network.yaml
problem: problem.yaml
seed: 1                      # draws of the model errors dr, ds
simulation:
  t_end: 30.0
  output_dt: 0.01
  lagrangian: augmented
  # one balance row over all 54 units, the graph is not a clique
  require_compatibility: false
  # same minimiser; slowest mode of the continuous flow: 0.418 1/s (2.4 s)
  cost_scale: 100.0
  trigger:
    rule: decentralized
    gamma: auto
    r_min: auto
output:
  dir: out
