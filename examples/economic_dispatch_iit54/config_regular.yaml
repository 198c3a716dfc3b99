# Economic dispatch, IIT 54-unit 118-bus data, regular Lagrangian; see README.md.
network: network.yaml
problem: problem.yaml
seed: 1                      # draws of the model errors dr, ds
simulation:
  t_end: 30.0
  output_dt: 0.01
  lagrangian: regular
  # same minimiser; slowest mode of the continuous flow: 0.439 1/s (2.3 s)
  cost_scale: 100.0
  trigger:
    rule: decentralized
    gamma: auto
    r_min: auto
output:
  dir: out_regular
