# Example 1 of the paper (resource allocation, l = 2 agents, k = 2 tasks, n = 4).
#
#   minimize   5 x11^2 + 15 x12^2 + 20 x21^2 + 10 x22^2
#   subject to x11 + x12 = 1   (agent1: resources of agent 1)
#              x21 + x22 = 1   (agent2: resources of agent 2)
#              x11 + x21 = 1   (task1:  capacity of task 1)
#              x12 + x22 = 1   (task2:  capacity of task 2)
#
# ERRATUM 3 (docs ALGORITHM.md section 6): the paper prints the costs with a minus sign,
# which is concave and unbounded below on the feasible line.  The stated optimum
# (x11, x12, x21, x22) = (0.7, 0.3, 0.3, 0.7) is the minimiser of the positive costs
# used here.  The four rows have rank 3 (their sum over agents equals their sum over
# tasks), so the multipliers converge to a point that depends on mu(0); y and x still
# converge to the unique minimiser.
costs:
  x11: {a: 5.0, b: 0.0, c: 0.0}
  x12: {a: 15.0, b: 0.0, c: 0.0}
  x21: {a: 20.0, b: 0.0, c: 0.0}
  x22: {a: 10.0, b: 0.0, c: 0.0}
constraints:
  - name: agent1
    terms: {x11: 1, x12: 1}
    rhs: 1.0
  - name: agent2
    terms: {x21: 1, x22: 1}
    rhs: 1.0
  - name: task1
    terms: {x11: 1, x21: 1}
    rhs: 1.0
  - name: task2
    terms: {x12: 1, x22: 1}
    rhs: 1.0
