// Tests of etopt/problem.hpp against independent truth: the paper's Example 1 (hand-derived
// optimum, rank, rho), a dense KKT solve on the raw data, bisection on the scalar multiplier
// for smooth costs, closed-form spectral radii and the formulas of [gamma_definition] /
// [def.kappa] at hand-computed points.
#include "etopt/problem.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace {

using etopt::Cost;
using etopt::Index;
using etopt::invalid_model;
using etopt::Problem;
using etopt::ProblemOptions;
using etopt::SparseMatrix;
using etopt_test::contains;
using etopt_test::dense_kkt;
using etopt_test::example1_optimum;
using etopt_test::example1_problem;
using etopt_test::invalid_model_message;

SparseMatrix sparse(const Eigen::MatrixXd& M) {
  SparseMatrix S = M.sparseView();
  S.makeCompressed();
  return S;
}

// ---- Example 1 --------------------------------------------------------------------------------

TEST(ProblemExample1, KktOptimumIsThePapersPoint) {
  const Problem p = example1_problem();
  const auto sol = p.optimum();
  for (Index i = 0; i < 4; ++i)
    EXPECT_NEAR(sol.x[i], example1_optimum()[i], 1e-12) << i;
  EXPECT_EQ(sol.iterations, 0);  // direct solve for quadratic costs
  // The multipliers the solver reports satisfy stationarity s f'(x) + C'^T mu = 0.
  const Eigen::VectorXd stat = Eigen::VectorXd(Eigen::MatrixXd(p.C()).transpose() * sol.mu) +
                               Eigen::Vector4d(10 * 0.7, 30 * 0.3, 40 * 0.3, 20 * 0.7);
  EXPECT_LT(stat.lpNorm<Eigen::Infinity>(), 1e-10);
}

TEST(ProblemExample1, RankThreeOfFourIsAWarningNotAnError) {
  const Problem p = example1_problem();
  EXPECT_EQ(p.rank(), 3);
  EXPECT_EQ(p.active_rows(), 4);
  EXPECT_FALSE(p.full_row_rank());
  ASSERT_EQ(p.warnings().size(), 1u);
  EXPECT_TRUE(contains(p.warnings()[0], "rank 3")) << p.warnings()[0];
  EXPECT_TRUE(contains(p.warnings()[0], "m = 4")) << p.warnings()[0];
  EXPECT_EQ(p.independent_rows().size(), 3u);
}

TEST(ProblemExample1, RhoOfCtCIsFourAndCIsHalvedByNormalisation) {
  // C^T C = 2 I + A(4-cycle); the all-ones vector gives the largest eigenvalue 2 + 2 = 4.
  const Problem p = example1_problem();
  EXPECT_NEAR(p.rho_CtC(), 4.0, 1e-12);
  EXPECT_NEAR(p.normalisation(), 2.0, 1e-12);
  const Eigen::MatrixXd C = Eigen::MatrixXd(p.C());
  const Eigen::MatrixXd raw = Eigen::MatrixXd(etopt_test::example1_C());
  EXPECT_LT((C - 0.5 * raw).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((p.d() - Eigen::Vector4d::Constant(0.5)).cwiseAbs().maxCoeff(), 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(C.transpose() * C);
  EXPECT_NEAR(es.eigenvalues().maxCoeff(), 1.0, 1e-12);
}

TEST(ProblemExample1, CostScaleKeepsTheMinimiserAndScalesTheCurvatureBounds) {
  const Problem p = example1_problem(0.04);
  const auto sol = p.optimum();
  for (Index i = 0; i < 4; ++i)
    EXPECT_NEAR(sol.x[i], example1_optimum()[i], 1e-12);
  EXPECT_NEAR(p.M_lo(), 0.04 * 10.0, 1e-15);  // f'' = 2 a, a in {5, 15, 20, 10}
  EXPECT_NEAR(p.M_hi(), 0.04 * 40.0, 1e-15);
  EXPECT_NEAR(p.grad(2, 0.5), 0.04 * 40.0 * 0.5, 1e-15);
}

TEST(ProblemExample1, InconsistentRhsIsRejectedNamingTheConstraint) {
  // Rows agent1 + agent2 and task1 + task2 both sum all four variables: 1 + 1 != 1 + 2.
  const std::string msg = invalid_model_message([] {
    example1_problem(1.0, {1.0, 1.0, 1.0, 2.0});
  });
  EXPECT_TRUE(contains(msg, "inconsistent")) << msg;
  // The rows' one dependency is v^T C = 0 with v = (1, 1, -1, -1) (agent1 + agent2 = task1 +
  // task2), so all four are involved; the row named first, l, is -(1 / v_l) sum_{k != l} v_k c_k
  // and needs the rhs d_l - (v^T d) / v_l.
  const Eigen::Vector4d d(1.0, 1.0, 1.0, 2.0), v(1.0, 1.0, -1.0, -1.0);
  const std::vector<std::string> names = {"agent1", "agent2", "task1", "task2"};
  try {
    example1_problem(1.0, d);
    ADD_FAILURE() << "no exception";
  } catch (const etopt::inconsistent_constraints& e) {
    auto rows = e.rows();
    ASSERT_EQ(rows.size(), 4u);
    const Index l = rows.front();
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "constraint " + names[static_cast<std::size_t>(l)] + " (rhs " +
                                   (d[l] == 2.0 ? "2" : "1") +
                                   ") is a combination of the "
                                   "constraints "))
        << what;
    const double required = d[l] - v.dot(d) / v[l];
    std::ostringstream req;
    req << required;
    EXPECT_TRUE(contains(what, "require rhs " + req.str() + " for it")) << what;
    std::sort(rows.begin(), rows.end());
    EXPECT_EQ(rows, (std::vector<std::ptrdiff_t>{0, 1, 2, 3}));
  }
  // One row twice another: the combination with its coefficient, the rhs it needs.
  std::vector<Cost> costs = {Cost::quadratic(1.0), Cost::quadratic(2.0)};
  SparseMatrix C(2, 2);
  C.insert(0, 0) = 1, C.insert(0, 1) = 1, C.insert(1, 0) = 2, C.insert(1, 1) = 2;
  const std::string two = invalid_model_message([&] {
    Problem(costs, C, Eigen::Vector2d(1.0, 3.0), {}, {"x", "y"}, {"r1", "r2"});
  });
  EXPECT_TRUE(contains(two,
                       "constraint r2 (rhs 3) is a combination of the constraint r1 (r2 = 2 "
                       "r1), whose right-hand side requires rhs 2 for it"))
      << two;
  // Consistent rhs (both pairs of rows sum to 2) are accepted.
  EXPECT_NO_THROW(example1_problem(1.0, {1.5, 0.5, 1.0, 1.0}));
  // with_rhs applies the same check.
  const Problem p = example1_problem();
  EXPECT_THROW(p.with_rhs(3, 2.0), invalid_model);
}

TEST(ProblemExample1, DisconnectingAnAgentDropsItsColumnKeepingD) {
  // Without x22: x11 + x12 = 1, x21 = 1, x11 + x21 = 1, x12 = 1 -> (0, 1, 1), consistent.
  const Problem p = example1_problem().without_agents({0, 0, 0, 1});
  EXPECT_FALSE(p.agent_active(3));
  EXPECT_NEAR(p.normalisation(), 2.0, 1e-12);  // not re-normalised
  Eigen::VectorXd fixed = Eigen::VectorXd::Zero(4);
  fixed[3] = 0.42;
  const auto sol = p.optimum(fixed);
  EXPECT_NEAR(sol.x[0], 0.0, 1e-12);
  EXPECT_NEAR(sol.x[1], 1.0, 1e-12);
  EXPECT_NEAR(sol.x[2], 1.0, 1e-12);
  EXPECT_EQ(sol.x[3], 0.42);
  EXPECT_EQ(p.rank(), 3);
  // Removing x11 and x12 empties row agent1, which is dropped.
  const Problem q = example1_problem(1.0, {0.0, 1.0, 0.5, 0.5}).without_agents({1, 1, 0, 0});
  EXPECT_FALSE(q.constraint_active(0));
  EXPECT_TRUE(q.constraint_active(1));
  EXPECT_EQ(q.active_rows(), 3);
  EXPECT_THROW(example1_problem().without_agents({1, 1, 1, 1}), invalid_model);
}

// ---- random problems against a dense KKT solve ------------------------------------------------

TEST(ProblemRandom, QuadraticOptimumMatchesDenseKkt) {
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const auto r = etopt_test::random_instance(seed);
    for (double scale : {1.0, 0.3}) {
      ProblemOptions opt;
      opt.cost_scale = scale;
      const Problem p = r.problem(opt);
      const auto sol = p.optimum();
      const Eigen::VectorXd truth = dense_kkt(r.a, r.b, r.C, r.d, scale);
      EXPECT_LT((sol.x - truth).lpNorm<Eigen::Infinity>(), 1e-10) << "seed " << seed;
      EXPECT_LT((r.C * sol.x - r.d).lpNorm<Eigen::Infinity>(), 1e-10) << "seed " << seed;
      // Stationarity in the normalised multipliers.
      Eigen::VectorXd g(r.n);
      for (Index i = 0; i < r.n; ++i)
        g[i] = scale * (2 * r.a[i] * sol.x[i] + r.b[i]);
      g += Eigen::MatrixXd(p.C()).transpose() * sol.mu;
      EXPECT_LT(g.lpNorm<Eigen::Infinity>(), 1e-9) << "seed " << seed;
      EXPECT_EQ(p.rank(), r.m);
      EXPECT_TRUE(p.warnings().empty());
      EXPECT_FALSE(p.first_missing_edge(r.graph).has_value()) << "seed " << seed;
    }
  }
}

TEST(ProblemRandom, RhoIsTheLargestSingularValueSquared) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto r = etopt_test::random_instance(seed);
    const Problem p = r.problem();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(r.C);
    const double s = svd.singularValues()[0];
    EXPECT_NEAR(p.rho_CtC(), s * s, 1e-12 * s * s) << "seed " << seed;
    EXPECT_NEAR((Eigen::MatrixXd(p.C()) - r.C / s).cwiseAbs().maxCoeff(), 0.0, 1e-14);
    EXPECT_NEAR(p.M_lo(), r.M_lo(), 1e-15);
    EXPECT_NEAR(p.M_hi(), r.M_hi(), 1e-15);
  }
}

TEST(ProblemRandom, TimedChangesMatchDenseKktOfTheChangedProblem) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    auto r = etopt_test::random_instance(seed);
    const Problem p = r.problem();
    // rhs: d_0 changes (one row of full-rank C: always consistent).
    const Problem q = p.with_rhs(0, r.d[0] + 0.7);
    EXPECT_NEAR(q.normalisation(), p.normalisation(), 0.0);
    Eigen::VectorXd d2 = r.d;
    d2[0] += 0.7;
    EXPECT_LT((q.optimum().x - dense_kkt(r.a, r.b, r.C, d2)).lpNorm<Eigen::Infinity>(), 1e-10);
    // cost: agent 1 gets a new quadratic.
    const Problem c = p.with_cost(1, Cost::quadratic(3.0, -2.0));
    auto a2 = r.a, b2 = r.b;
    a2[1] = 3.0, b2[1] = -2.0;
    EXPECT_LT((c.optimum().x - dense_kkt(a2, b2, r.C, r.d)).lpNorm<Eigen::Infinity>(), 1e-10);
    EXPECT_NEAR(c.M_hi(), std::max(r.M_hi(), 6.0), 1e-15);
  }
}

// ---- smooth costs: Newton against bisection on the multiplier -----------------------------

/// f(z) = w (log cosh(z - c) + k z^2 / 2): f'' = w (sech^2(z - c) + k) in [w k, w (1 + k)].
Cost logcosh_cost(double w, double c, double k) {
  return Cost::smooth([=](double z) { return w * (std::log(std::cosh(z - c)) + 0.5 * k * z * z); },
                      [=](double z) { return w * (std::tanh(z - c) + k * z); },
                      {w * k, w * (1.0 + k)},
                      [=](double z) {
                        const double s = 1.0 / std::cosh(z - c);
                        return w * (s * s + k);
                      });
}

/// Solves phi(z) = target for an increasing phi by bisection on [lo, hi].
template <class F>
double bisect_increasing(F phi, double target, double lo, double hi) {
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (phi(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(ProblemSmooth, NewtonAgreesWithBisectionOnTheScalarMultiplier) {
  // min sum_i f_i(x_i) s.t. sum_i c_i x_i = D. Stationarity f_i'(x_i) = -c_i lambda; x_i(lambda)
  // by bisection on the increasing f_i', lambda by bisection on sum_i c_i x_i(lambda) = D
  // (decreasing in lambda).
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const int n = etopt_test::uniform_int(rng, 2, 8);
    std::vector<Cost> costs;
    std::vector<double> w, c, k, coef;
    Eigen::MatrixXd C(1, n);
    for (int i = 0; i < n; ++i) {
      w.push_back(etopt_test::uniform(rng, 0.5, 2.0));
      c.push_back(etopt_test::uniform(rng, -2.0, 2.0));
      k.push_back(etopt_test::uniform(rng, 0.1, 1.0));
      coef.push_back(etopt_test::uniform(rng, 0.5, 2.0));
      C(0, i) = coef.back();
      costs.push_back(logcosh_cost(w.back(), c.back(), k.back()));
    }
    const double D = etopt_test::uniform(rng, -3.0, 3.0);
    const Problem p(costs, sparse(C), Eigen::VectorXd::Constant(1, D));
    const auto sol = p.optimum();
    EXPECT_GT(sol.iterations, 0);

    auto x_of = [&](int i, double lambda) {
      auto df = [&](double z) { return w[i] * (std::tanh(z - c[i]) + k[i] * z); };
      return bisect_increasing(df, -coef[i] * lambda, -1e3, 1e3);
    };
    auto total = [&](double lambda) {  // decreasing in lambda
      double s = 0;
      for (int i = 0; i < n; ++i)
        s += coef[i] * x_of(i, lambda);
      return -s;
    };
    const double lambda = bisect_increasing(total, -D, -1e3, 1e3);
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(sol.x[i], x_of(i, lambda), 1e-9) << "trial " << trial;
    // The normalised multiplier is lambda * sqrt(rho) (rho = |c|^2 for a single row).
    EXPECT_NEAR(sol.mu[0], lambda * p.normalisation(), 1e-8);
    EXPECT_NEAR(p.normalisation(), C.norm(), 1e-12);
  }
}

TEST(ProblemSmooth, MixedQuadraticAndQuarticCostsMatchBisection) {
  // f_0 = (z - 1)^2 (quadratic), f_1 = z^2 / 2 + z^4 / 12 (f'' = 1 + z^2 in [1, 5] on [-2, 2]).
  ProblemOptions opt;
  opt.curvature_sample_lo = -2.0;
  opt.curvature_sample_hi = 2.0;
  std::vector<Cost> costs{Cost::quadratic(1.0, -2.0),
                          Cost::smooth([](double z) { return z * z / 2 + z * z * z * z / 12; },
                                       [](double z) { return z + z * z * z / 3; }, {1.0, 5.0})};
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 1.0;
  const Problem p(costs, sparse(C), Eigen::VectorXd::Constant(1, 2.0), opt);
  // x0 = 2 - x1 and 2 (x0 - 1) = x1 + x1^3 / 3  ->  2 - 2 x1 = x1 + x1^3 / 3.
  const double x1 = bisect_increasing([](double z) { return 3 * z + z * z * z / 3; }, 2.0, -5, 5);
  const auto sol = p.optimum();
  EXPECT_NEAR(sol.x[1], x1, 1e-10);
  EXPECT_NEAR(sol.x[0], 2.0 - x1, 1e-10);
}

TEST(ProblemSmooth, ContradictedCurvatureBoundsAreInvalidModel) {
  // f = z^4: f'' = 12 z^2 is not in [1, 2] (it is 0 at z = 0 and 1200 at z = 10).
  std::vector<Cost> costs{Cost::smooth([](double z) { return z * z * z * z; },
                                       [](double z) { return 4 * z * z * z; }, {1.0, 2.0}),
                          Cost::quadratic(1.0)};
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 1.0;
  const std::string msg = invalid_model_message([&] {
    Problem(costs, sparse(C), Eigen::VectorXd::Ones(1), {}, {"quartic", "quad"});
  });
  EXPECT_TRUE(contains(msg, "quartic")) << msg;
  EXPECT_TRUE(contains(msg, "contradicts")) << msg;
  // The same cost with honest bounds on a declared operating region is accepted.
  ProblemOptions opt;
  opt.curvature_sample_lo = -1.0;
  opt.curvature_sample_hi = 1.0;
  std::vector<Cost> ok{Cost::smooth([](double z) { return z * z + z * z * z * z; },
                                    [](double z) { return 2 * z + 4 * z * z * z; }, {2.0, 14.0}),
                       Cost::quadratic(1.0)};
  EXPECT_NO_THROW(Problem(ok, sparse(C), Eigen::VectorXd::Ones(1), opt));
  // A cost change is checked too.
  const Problem p(ok, sparse(C), Eigen::VectorXd::Ones(1), opt);
  EXPECT_THROW(p.with_cost(1, costs[0]), invalid_model);
}

// ---- validation -----------------------------------------------------------------------------

TEST(ProblemValidation, SizeAndValueErrorsNameWhatIsWrong) {
  std::vector<Cost> costs{Cost::quadratic(1.0), Cost::quadratic(2.0)};
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 1.0;
  const Eigen::VectorXd d = Eigen::VectorXd::Ones(1);
  EXPECT_TRUE(
      contains(invalid_model_message([&] { Problem({Cost::quadratic(1.0)}, sparse(C), d); }),
               "expected n = 1"));
  EXPECT_TRUE(
      contains(invalid_model_message([&] { Problem(costs, sparse(C), Eigen::VectorXd::Ones(2)); }),
               "expected m = 1"));
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(2, 2);
  Z(0, 0) = 1.0;
  EXPECT_TRUE(
      contains(invalid_model_message([&] {
                 Problem(costs, sparse(Z), Eigen::VectorXd::Ones(2), {}, {}, {"r0", "empty"});
               }),
               "constraint empty has no nonzero"));
  Eigen::MatrixXd N = C;
  N(0, 1) = std::nan("");
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         Problem(costs, sparse(N), d, {}, {"a", "b"});
                       }),
                       "coefficient of b"));
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         Problem(costs, sparse(C), Eigen::VectorXd::Constant(1, INFINITY));
                       }),
                       "not finite"));
  ProblemOptions bad;
  bad.cost_scale = 0.0;
  EXPECT_TRUE(
      contains(invalid_model_message([&] { Problem(costs, sparse(C), d, bad); }), "cost_scale"));
  EXPECT_THROW(Problem(costs, sparse(C), d, {}, {"only_one"}), invalid_model);
  const Problem p(costs, sparse(C), d);
  EXPECT_THROW(p.with_rhs(1, 0.0), invalid_model);
  EXPECT_THROW(p.with_rhs(0, NAN), invalid_model);
  EXPECT_THROW(p.with_cost(2, Cost::quadratic(1.0)), invalid_model);
  EXPECT_THROW(p.without_agents({1}), invalid_model);
}

TEST(ProblemValidation, DefaultNamesAreUsed) {
  std::vector<Cost> costs{Cost::quadratic(1.0), Cost::quadratic(2.0)};
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 1.0;
  const Problem p(costs, sparse(C), Eigen::VectorXd::Ones(1));
  EXPECT_EQ(p.agent_name(1), "agent1");
  EXPECT_EQ(p.constraint_name(0), "row0");
}

TEST(ProblemCompatibility, FirstMissingEdgeNamesTheRowAndPair) {
  const Problem p = example1_problem();
  EXPECT_FALSE(p.first_missing_edge(etopt_test::example1_graph()).has_value());
  // Without the edge x11-x21 row task1 (index 2) is not covered.
  const etopt::Graph g(4, {{0, 1}, {2, 3}, {1, 3}});
  const auto miss = p.first_missing_edge(g);
  ASSERT_TRUE(miss.has_value());
  EXPECT_EQ(std::get<0>(*miss), 2);
  EXPECT_EQ(std::get<1>(*miss), 0);
  EXPECT_EQ(std::get<2>(*miss), 2);
  EXPECT_THROW(p.first_missing_edge(etopt::Graph(3)), invalid_model);
  // A disconnected agent's row entries no longer count.
  EXPECT_FALSE(p.without_agents({0, 0, 1, 0}).first_missing_edge(g).has_value());
}

TEST(ProblemRho, LanczosOnALargePathIncidence) {
  // m = 2000 rows x_k + x_{k+1} = 1 (n = 2001): C C^T = 2 I + A(path of m), so
  // rho = 2 + 2 cos(pi / (m + 1)). Above kDenseRhoRows (300) rows the estimate is Lanczos's.
  const Index m = 2000, n = m + 1;
  SparseMatrix C(m, n);
  std::vector<Eigen::Triplet<double>> t;
  for (Index k = 0; k < m; ++k)
    t.emplace_back(k, k, 1.0), t.emplace_back(k, k + 1, 1.0);
  C.setFromTriplets(t.begin(), t.end());
  std::vector<Cost> costs(static_cast<std::size_t>(n), Cost::quadratic(1.0));
  const Problem p(costs, C, Eigen::VectorXd::Ones(m));
  const double rho = 2.0 + 2.0 * std::cos(M_PI / static_cast<double>(m + 1));
  EXPECT_NEAR(p.rho_CtC(), rho, 1e-6 * rho);
  // The normalised C' = C / normalisation() must satisfy rho(C'^T C') <= 1 (the proof needs it):
  // normalisation()^2 >= the true rho, though the estimate may lie below it.
  EXPECT_GE(p.normalisation() * p.normalisation(), rho);
  // ... and not by much (the margin is 1e-6 relative).
  EXPECT_LE(p.normalisation() * p.normalisation(), rho * (1 + 2e-6));
}

// ---- the admissible parameter bounds -----------------------------------------------------

TEST(ProblemBounds, AdmissibleGammaAndKappaAtHandComputedPoints) {
  // M_lo = M_hi = 1: min{1/12, 1 / (2 * 8 * 3)} = 1/48; kappa < min{1/2, 2/8}.
  EXPECT_NEAR(etopt::admissible_gamma(1.0, 1.0), std::sqrt(1.0 / 48.0), 1e-15);
  EXPECT_NEAR(etopt::admissible_kappa(1.0, 1.0), 0.25, 1e-15);
  // M_lo = 0.5, M_hi = 2: 0.25 / (2 * 11 * 4) = 1/352.
  EXPECT_NEAR(etopt::admissible_gamma(0.5, 2.0), std::sqrt(1.0 / 352.0), 1e-15);
  EXPECT_NEAR(etopt::admissible_kappa(0.5, 2.0), 1.0 / 11.0, 1e-15);
  // Large curvature: the 1/12 and 1/2 caps bind.
  EXPECT_NEAR(etopt::admissible_gamma(100.0, 100.0), std::sqrt(1.0 / 12.0), 1e-15);
  EXPECT_NEAR(etopt::admissible_kappa(100.0, 100.0), 0.5, 1e-15);
}

TEST(ProblemValidation, OptionsAndIndicesAreChecked) {
  auto with = [](ProblemOptions o) {
    return invalid_model_message([&] {
      std::vector<Cost> costs = {Cost::quadratic(1.0), Cost::quadratic(2.0)};
      SparseMatrix C(1, 2);
      C.insert(0, 0) = 1, C.insert(0, 1) = 1;
      Problem(costs, C, Eigen::VectorXd::Ones(1), o);
    });
  };
  for (const double tol : {-1.0, 0.0, std::nan("")}) {
    ProblemOptions o;
    o.feasibility_tol = tol;
    EXPECT_TRUE(contains(with(o), "feasibility_tol")) << tol;
  }
  ProblemOptions o;
  o.curvature_sample_lo = 5.0, o.curvature_sample_hi = -5.0;
  EXPECT_TRUE(contains(with(o), "curvature_sample = [5, -5]: expected finite lo < hi"));
  const Problem p = example1_problem();
  EXPECT_TRUE(
      contains(invalid_model_message([&] { p.cost(9); }), "cost(9): index out of range [0, 4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { p.cost(-1); }), "cost(-1)"));
}

}  // namespace
