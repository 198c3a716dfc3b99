# Example 1: minimise 5 x11^2 + 15 x12^2 + 20 x21^2 + 10 x22^2 (rank-3 constraints).
costs:
  x11: {a: 5.0, b: 0.0, c: 0.0}
  x12: {a: 15.0}
  x21: {a: 20.0, b: 0.0}
  x22: {a: 10.0, c: 1.0}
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
