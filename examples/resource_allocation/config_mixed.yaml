# Example 1 of the paper (resource allocation, n = 4, m = 4).  See README.md.
# The mixed trigger rule instead of the paper's relative one: the only rule here whose
# broadcasts become rarer as the agents converge (docs/paper-reproduction.md).
network: network.yaml
problem: problem.yaml
seed: 1                      # same model errors as config.yaml
simulation:
  t_end: 20.0                # about 9 slowest time constants: max |y - y*| ~ 3e-5 (4.6e-3 at 10 s)
  output_dt: 0.01
  lagrangian: augmented
  # cost_scale multiplies every f_i (same minimiser).  Here the slow mode is the dual one
  # (mu), whose rate falls like 1/curvature: with rho(C^T C) normalised to 1 the slowest
  # time constant of the continuous primal-dual flow is about 70 s at cost_scale 1 and
  # about 2.2 s at 0.03 (the best value; linearisation eigenvalues), so 0.03 lets the
  # run settle well within t_end = 20.  The minimiser (0.7, 0.3, 0.3, 0.7) is unchanged.
  # At cost_scale 1 (the paper's scale: M_lo = 10, M_hi = 40) gamma auto = 0.088 s and
  # gamma (M_hi + 1) = 3.6 > 2: the sampled dynamics diverge (etopt_sim exits with 3).
  cost_scale: 0.03
  trigger:
    rule: mixed              # |e| >= threshold + gamma |g|: intervals grow as g -> 0
    gamma: auto
    r_min: auto
    threshold: 2.0e-5        # c_abs: about the accuracy of config.yaml at t_end (3e-5)
output:
  dir: out_mixed
