// The paper's Example 1 (resource allocation, Section 4 "Case I") through the library alone:
// agents x11, x12, x21, x22 with costs 5, 15, 20, 10 (ERRATUM 3: the printed costs are
// concave; these give the stated optimum (0.7, 0.3, 0.3, 0.7)), four constraints of rank 3,
// uncertain plants dx = (a + da) x + (b + db) u, the decentralized trigger and one LADRC
// observer per agent. Prints the converged states and the broadcast counts.
#include <cstdio>
#include <etopt/etopt.hpp>

int main() {
  using namespace etopt;
  const std::vector<std::string> names = {"x11", "x12", "x21", "x22"};
  const std::vector<Eigen::Triplet<double>> terms = {{0, 0, 1}, {0, 1, 1}, {1, 2, 1}, {1, 3, 1},
                                                     {2, 0, 1}, {2, 2, 1}, {3, 1, 1}, {3, 3, 1}};
  SparseMatrix C(4, 4);
  C.setFromTriplets(terms.begin(), terms.end());
  ProblemOptions options;
  options.cost_scale = 0.04;  // why: examples/resource_allocation/README.md
  Problem problem(
      {Cost::quadratic(5), Cost::quadratic(15), Cost::quadratic(20), Cost::quadratic(10)}, C,
      Eigen::VectorXd::Ones(4), options, names);
  const double a[] = {-2, -3, -4, -5}, b[] = {2, 3, 4, 5};
  const double da[] = {0.4, -0.6, 0.8, -1.0}, db[] = {0.2, -0.3, 0.4, -0.5};  // the unknown truth
  std::vector<Agent<LinearPlant>> agents;
  for (int i = 0; i < 4; ++i)
    agents.emplace_back(names[i], LinearPlant(a[i], b[i], da[i], db[i]),
                        LadrcObserver<double>({0.01, 2.0, 1.0, -5.0}), 0.0);
  const Index count = problem.n() + problem.m();
  Trigger<double> trigger(
      Trigger<double>::automatic(TriggerRule::decentralized, count,
                                 admissible_gamma(problem.M_lo(), problem.M_hi()),
                                 admissible_kappa(problem.M_lo(), problem.M_hi())),
      count);
  Driver<LinearPlant> driver(problem, Graph(4, {{0, 1}, {2, 3}, {0, 2}, {1, 3}}), trigger, agents);
  NullObserver quiet;
  driver.run(30.0, 0.0, quiet);
  double worst = 0.0;
  for (Index i = 0; i < problem.n(); ++i) {
    const AgentSample s = driver.sample(i, 30.0);
    worst = std::max(worst, std::abs(s.x - driver.optimum().x[i]));
    std::printf("%s: x = %.6f  y = %.6f  optimum = %.6f  broadcasts = %zu\n", names[i].c_str(), s.x,
                s.y, driver.optimum().x[i], driver.broadcasts(i));
  }
  std::printf("broadcasts: %zu in total\nconverged: %s (max |x - x*| = %.2e)\n",
              driver.broadcasts_total(), worst < 0.01 ? "yes" : "no", worst);
  return worst < 0.01 ? 0 : 1;
}
