// Property battery of etopt/driver.hpp: over 50 seeded random strictly convex problems (n from 3
// to 30, compatible random constraint rows, connected graph) the optimisation layer alone
// converges to the KKT optimum - from a dense KKT solve on the raw data, independent of the
// library - to 1e-6 under the decentralized, centralized, periodic and continuous rules and
// under the regular Lagrangian.
//
// The costs have f'' in [0.5, 2], so gamma (M_hi + 1) < 2 and the theory's regime holds (with a
// uniform gamma the rule is periodic sampling with period gamma, which is unstable for stiff
// costs: ALGORITHM.md 4.1). t_end is set from the slowest mode of the linearised continuous
// flow (test_util.hpp), the dual dynamics being slow.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "driver_util.hpp"
#include "etopt/driver.hpp"
#include "test_util.hpp"

namespace {

using etopt::Driver;
using etopt::Index;
using etopt::LinearPlant;
using etopt::Trigger;
using etopt::TriggerRule;

struct Config {
  TriggerRule rule;
  etopt::Lagrangian lagrangian;
  const char* name;
};

class Convergence : public ::testing::TestWithParam<Config> {};

TEST_P(Convergence, FiftyRandomProblemsReachTheKktOptimum) {
  const Config c = GetParam();
  const bool regular = c.lagrangian == etopt::Lagrangian::regular;
  const auto start = std::chrono::steady_clock::now();
  double worst = 0.0;
  std::size_t broadcasts = 0;
  int n_max = 0, n_min = 1000;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    const auto r = etopt_test::random_instance(seed);
    n_max = std::max<int>(n_max, static_cast<int>(r.n));
    n_min = std::min<int>(n_min, static_cast<int>(r.n));
    const double rate = regular ? etopt_test::slowest_rate(r.curvature(), r.C, false) : r.rate;
    const double t_end = 30.0 / rate + 5.0;
    const Index N = r.n + r.m;
    const auto tp =
        Trigger<double>::automatic(c.rule, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()),
                                   etopt::admissible_kappa(r.M_lo(), r.M_hi()));
    auto opt = etopt_test::optimisation_only();
    opt.lagrangian = c.lagrangian;
    Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                          etopt_test::plain_agents(r.x0), opt);
    etopt::NullObserver quiet;
    d.run(t_end, 0.0, quiet);
    double err = 0.0;
    for (Index i = 0; i < r.n; ++i)
      err = std::max(err, std::abs(d.sample(i, t_end).y - r.x_star[i]));
    worst = std::max(worst, err);
    broadcasts += d.broadcasts_total();
    EXPECT_LT(err, 1e-6) << c.name << ": seed " << seed << " (n = " << r.n << ", m = " << r.m
                         << ", t_end = " << t_end << ")";
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %s: n in [%d, %d], worst max|y - y*| = %.2e, %zu broadcasts, %.2f s\n", c.name,
              n_min, n_max, worst, broadcasts, secs);
  EXPECT_EQ(n_min, 3);
  EXPECT_GE(n_max, 25);
}

INSTANTIATE_TEST_SUITE_P(
    Driver, Convergence,
    ::testing::Values(Config{TriggerRule::decentralized, etopt::Lagrangian::augmented,
                             "decentralized"},
                      Config{TriggerRule::centralized, etopt::Lagrangian::augmented, "centralized"},
                      Config{TriggerRule::periodic, etopt::Lagrangian::augmented, "periodic"},
                      Config{TriggerRule::continuous, etopt::Lagrangian::augmented, "continuous"},
                      Config{TriggerRule::decentralized, etopt::Lagrangian::regular, "regular"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ConvergenceHeterogeneous, DecentralizedWithHeterogeneousGammaAlsoConverges) {
  // Heterogeneous gamma (sync rule and cascades active), 20 of the problems.
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = etopt_test::random_instance(seed);
    const Index N = r.n + r.m;
    const double t_end = 30.0 / r.rate + 5.0;
    const auto tp = etopt_test::heterogeneous(seed, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
    Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                          etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
    etopt::NullObserver quiet;
    d.run(t_end, 0.0, quiet);
    double err = 0.0;
    for (Index i = 0; i < r.n; ++i)
      err = std::max(err, std::abs(d.sample(i, t_end).y - r.x_star[i]));
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "seed " << seed;
  }
  std::printf("  heterogeneous: worst max|y - y*| = %.2e\n", worst);
}

// The driver stores its lists and queue with agent i and constraint i side by side and the
// longer kind's rest after them (Driver::Topology) where rows are about as many as agents, and
// in id order where a few rows couple many agents: more rows than agents (a constraints' rest),
// somewhat fewer (an agents' rest) and far fewer (no pairs) exercise the three maps. Each must
// reach the dense KKT optimum, optimisation layer alone and with closed-form plants.
TEST(ConvergenceShapes, MoreRowsThanAgentsFewerAndFarFewerReachTheKktOptimum) {
  struct Shape {
    Index n;
    std::vector<Eigen::Triplet<double>> entries;
    std::vector<double> d;
    Index independent;  ///< rows 0 .. independent - 1 have full rank (slowest_rate needs it)
  };
  const std::vector<Shape> shapes = {
      // n = 4, m = 5, rank 3: rows 3 and 4 repeat row 0 and add rows 0 and 1
      {4,
       {{0, 0, 1},
        {0, 1, 1},
        {1, 1, 1},
        {1, 2, 1},
        {2, 2, 1},
        {2, 3, 1},
        {3, 0, 2},
        {3, 1, 2},
        {4, 0, 1},
        {4, 1, 2},
        {4, 2, 1}},
       {1, 1, 1, 2, 2},
       3},
      // n = 5, m = 3: a chain with a gap
      {5, {{0, 0, 1}, {0, 1, 1}, {1, 2, 1}, {1, 3, 1}, {2, 3, 1}, {2, 4, 1}}, {1, 1, 1}, 3},
      // n = 7, m = 2: two balances over overlapping groups
      {7,
       {{0, 0, 1}, {0, 1, 1}, {0, 2, 1}, {0, 3, 1}, {1, 3, 1}, {1, 4, 1}, {1, 5, 1}, {1, 6, 1}},
       {2, 1.5},
       2},
  };
  for (const auto& shape : shapes) {
    const Index n = shape.n, m = static_cast<Index>(shape.d.size());
    etopt::SparseMatrix C(m, n);
    C.setFromTriplets(shape.entries.begin(), shape.entries.end());
    std::vector<double> a, b, curvature;
    std::vector<etopt::Cost> costs;
    for (Index i = 0; i < n; ++i) {
      a.push_back(0.3 + 0.1 * static_cast<double>(i));
      b.push_back(0.2 * static_cast<double>(i % 3) - 0.2);
      curvature.push_back(2.0 * a.back());
      costs.push_back(etopt::Cost::quadratic(a.back(), b.back()));
    }
    const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(shape.d.data(), m);
    const Eigen::VectorXd truth = etopt_test::dense_kkt(a, b, Eigen::MatrixXd(C), d);
    std::vector<std::pair<Index, Index>> edges;
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        edges.emplace_back(i, j);
    const etopt::Graph graph(n, edges);
    const Eigen::MatrixXd basis = Eigen::MatrixXd(C).topRows(shape.independent);
    // (the repeated rows scale C down - C' = C / sqrt(rho(C^T C)) - so the flow of the full C
    // is slower than that of its basis: five times the battery's horizon)
    const double t_end = 150.0 / etopt_test::slowest_rate(curvature, basis) + 5.0;
    for (bool physical : {false, true}) {
      etopt::Problem problem(costs, C, d);
      const auto tp =
          Trigger<double>::automatic(TriggerRule::decentralized, n + m,
                                     etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.1);
      auto opt = physical ? etopt::DriverOptions{} : etopt_test::optimisation_only();
      Driver<LinearPlant> d_run(std::move(problem), graph, Trigger<double>(tp, n + m),
                                etopt_test::plain_agents(Eigen::VectorXd::Zero(n)), opt);
      etopt::NullObserver quiet;
      d_run.run(t_end, 0.0, quiet);
      for (Index i = 0; i < n; ++i) {
        const auto s = d_run.sample(i, t_end);
        EXPECT_NEAR(s.y, truth[i], 1e-6)
            << "n = " << n << ", m = " << m << ", physical " << physical << ", agent " << i;
        // The plant has tracked y (its observer has long settled: y has been still for most of
        // the run); without the physical layer x is y.
        EXPECT_NEAR(s.x, truth[i], 1e-6)
            << "x: n = " << n << ", m = " << m << ", physical " << physical << ", agent " << i;
      }
    }
  }
}

}  // namespace
