// Tests of etopt/driver.hpp with the physical layer (ALGORITHM.md section 5): the paper's
// Example 1 with seeded random plant uncertainties (x -> y* up to O(eps), Theorem [thm.main]),
// a nonlinear plant p(x) = -x - 0.5 sin x with quartic costs against an independent bisection
// optimum, the one-way coupling of the layers, the observer-condition warnings at hand-computed
// plants, thread-count independence, and non-finite states reported with agent and time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "driver_util.hpp"
#include "etopt/driver.hpp"
#include "etopt/plant.hpp"
#include "test_util.hpp"

// Lowers the driver's id limit (instants, rounds and kink epochs restart after it), as in
// driver_test.cpp.
template <>
struct etopt::detail::DriverTestAccess<etopt::Driver<etopt::FunctionPlant>> {
  static void set_id_limit(etopt::Driver<etopt::FunctionPlant>& d, std::uint32_t limit) {
    d.id_limit_ = limit;
  }
  /// Each constraint's incremental residual updates since its last exact recompute (the
  /// field shares its place with a real agent's kink epoch).
  static std::vector<std::uint32_t> residual_updates(const etopt::Driver<etopt::FunctionPlant>& d) {
    std::vector<std::uint32_t> u;
    for (etopt::Index l = 0; l < d.m(); ++l)
      u.push_back(d.hot_[static_cast<std::size_t>(d.n() + l)].per.updates);
    return u;
  }
};

namespace {

using etopt::Agent;
using etopt::Driver;
using etopt::FunctionPlant;
using etopt::Index;
using etopt::LadrcObserver;
using etopt::LinearPlant;
using etopt::Trigger;
using etopt::TriggerRule;
using etopt_test::Recorder;

LadrcObserver<double> observer(double eps) {
  LadrcObserver<double>::Params p;
  p.eps = eps;
  return LadrcObserver<double>(p);
}

/// One agent per entry of x0 with the plant p(x) = -x, b = 1.5 and the model error
/// -1.2 x + 1.4 u (a FunctionPlant: the odeint path), eps = 0.02.
std::vector<Agent<FunctionPlant>> function_agents(const Eigen::VectorXd& x0) {
  std::vector<Agent<FunctionPlant>> agents;
  for (Index i = 0; i < x0.size(); ++i)
    agents.emplace_back(
        "f" + std::to_string(i),
        FunctionPlant([](double x, double) { return -x; }, 1.5,
                      [](double x, double u, double) { return -1.2 * x + 1.4 * u; }),
        observer(0.02), x0[i]);
  return agents;
}

/// Example 1's plants a = -2, -3, -4, -5, b = 2, 3, 4, 5 with uncertainties drawn from `seed`:
/// da uniform in [-0.5, 0.5] |a|, db uniform in [-0.2, 0.2] b (as examples/resource_allocation).
std::vector<Agent<LinearPlant>> example1_agents(std::uint64_t seed, double eps) {
  std::mt19937_64 rng(seed);
  const double a[] = {-2, -3, -4, -5}, b[] = {2, 3, 4, 5};
  const char* names[] = {"x11", "x12", "x21", "x22"};
  std::vector<Agent<LinearPlant>> agents;
  for (int i = 0; i < 4; ++i) {
    const double da = etopt_test::uniform(rng, -0.5, 0.5) * std::abs(a[i]);
    const double db = etopt_test::uniform(rng, -0.2, 0.2) * b[i];
    agents.emplace_back(names[i], LinearPlant(a[i], b[i], da, db), observer(eps), 0.0);
  }
  return agents;
}

/// Example 1 (cost scale 0.04) on those plants, decentralized rule with the uniform automatic
/// gamma.
Driver<LinearPlant> example1_driver(const etopt::DriverOptions& opt, std::uint64_t seed = 1,
                                    double eps = 0.01) {
  auto problem = etopt_test::example1_problem(0.04);
  const auto tp = Trigger<double>::automatic(
      TriggerRule::decentralized, 8, etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.1);
  return Driver<LinearPlant>(std::move(problem), etopt_test::example1_graph(),
                             Trigger<double>(tp, 8), example1_agents(seed, eps), opt);
}

struct Example1Run {
  Eigen::Vector4d x, y;
  std::vector<std::string> warnings;
};
Example1Run run_example1(std::uint64_t seed, double eps, double t_end, bool exact = true) {
  etopt::DriverOptions opt;
  opt.integrator.exact_linear = exact;
  auto d = example1_driver(opt, seed, eps);
  Recorder rec;
  d.run(t_end, 0.0, rec);
  Example1Run out;
  for (Index i = 0; i < 4; ++i) {
    const auto s = d.sample(i, t_end);
    out.x[i] = s.x;
    out.y[i] = s.y;
  }
  out.warnings = rec.warnings;
  return out;
}

TEST(DriverPhysical, Example1TrackingErrorShrinksWithEps) {
  // |x - y*| <= |y - y*| + |x - y|: the optimisation layer does not depend on eps, the tracking
  // part |x - y| is O(eps). At t = 20 (cost_scale 0.04) max|y - y*| ~ 8e-5.
  const double t_end = 20.0;
  const Eigen::Vector4d y_star = etopt_test::example1_optimum();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::vector<double> err, track;
    Eigen::Vector4d y_first;
    for (double eps : {0.02, 0.01, 0.005}) {
      const auto r = run_example1(seed, eps, t_end);
      err.push_back((r.x - y_star).cwiseAbs().maxCoeff());
      track.push_back((r.x - r.y).cwiseAbs().maxCoeff());
      if (eps == 0.02) y_first = r.y;
      EXPECT_EQ(r.y, y_first) << "y must not depend on the physical layer";
      EXPECT_LT((r.y - y_star).cwiseAbs().maxCoeff(), 1e-4);
      EXPECT_LE(err.back(), 0.02 * eps) << "seed " << seed << " eps " << eps;
    }
    std::printf("  seed %d: max|x - y*| = %.4e, %.4e, %.4e; max|x - y| = %.3e, %.3e, %.3e\n",
                static_cast<int>(seed), err[0], err[1], err[2], track[0], track[1], track[2]);
    for (std::size_t k = 1; k < err.size(); ++k) {
      EXPECT_LT(err[k], err[k - 1]) << "seed " << seed;
      // O(eps): halving eps roughly halves the tracking error.
      EXPECT_GT(track[k - 1] / track[k], 1.5) << "seed " << seed;
      EXPECT_LT(track[k - 1] / track[k], 2.5) << "seed " << seed;
    }
  }
}

TEST(DriverPhysical, ExactLinearPropagationAgreesWithTheOdeintPath) {
  const auto exact = run_example1(1, 0.01, 5.0, true);
  const auto stepped = run_example1(1, 0.01, 5.0, false);
  EXPECT_EQ(exact.y, stepped.y);
  EXPECT_LT((exact.x - stepped.x).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(DriverPhysical, KinksTotalIsOneKinkPerAgentAndInstantUnderUniformGamma) {
  // Uniform gamma: every instant is a broadcast of all 8 agents in one round (ALGORITHM.md
  // 4.1), so each real agent's rate changes once per instant - at t = 0 from 0 to g_i(0)
  // (the init broadcasts change no value) - and the count is the same whether the plants are
  // stepped, propagated in closed form or off.
  std::vector<std::size_t> kinks;
  for (int mode = 0; mode < 3; ++mode) {
    etopt::DriverOptions opt;
    opt.physical = mode != 0;
    opt.integrator.exact_linear = mode == 2;
    auto d = example1_driver(opt);
    Recorder rec;
    d.run(2.0, 0.0, rec);
    std::size_t instants = 0;
    for (std::size_t k = 0; k < rec.broadcasts.size(); ++k)
      if (k == 0 || rec.broadcasts[k].t != rec.broadcasts[k - 1].t) ++instants;
    ASSERT_EQ(rec.broadcasts.size(), 8 * instants) << "not every instant is all agents";
    EXPECT_GT(instants, 40u);
    EXPECT_EQ(d.kinks_total(), 4 * instants) << "mode " << mode;
    kinks.push_back(d.kinks_total());
  }
  EXPECT_EQ(kinks[0], kinks[1]);
  EXPECT_EQ(kinks[0], kinks[2]);
}

TEST(DriverPhysical, ObserverConditionIsWarnedForExactlyTheAgentsThatFailIt) {
  // (L_p + rho_b/|b|) k2 < L(2, 1) = 1 + sqrt 2 with L_p = |a|, rho_b = |db| <= 0.2 b:
  // x11 (|a| = 2, at most 2.2) holds; x12, x21, x22 (|a| >= 3) fail.
  const auto r = run_example1(1, 0.01, 0.1);
  std::vector<std::string> flagged;
  for (const auto& w : r.warnings)
    if (w.rfind("observer: ", 0) == 0) flagged.push_back(w.substr(10, 3));
  EXPECT_EQ(flagged, (std::vector<std::string>{"x12", "x21", "x22"}));
  // With the physical layer off no observer runs: no such warning.
  etopt::DriverOptions off;
  off.physical = false;
  auto d = example1_driver(off, 1, 0.01);
  for (const auto& w : d.warnings())
    EXPECT_EQ(w.find("observer"), std::string::npos) << w;
}

/// n agents on a path with the rows x_i + x_{i+1} = 1, f_i(z) = a(i) z^2, plant(i), x_i(0) =
/// x0(i), observers with eps = 0.01, the decentralized rule at the automatic gamma.
template <class A, class P, class X>
Driver<LinearPlant> linear_path_driver(Index n, A a, P plant, X x0,
                                       const etopt::DriverOptions& opt = {}) {
  std::vector<etopt::Cost> costs;
  std::vector<Eigen::Triplet<double>> terms;
  etopt::Graph graph(n);
  std::vector<Agent<LinearPlant>> agents;
  for (Index i = 0; i < n; ++i) {
    costs.push_back(etopt::Cost::quadratic(a(i)));
    if (i + 1 < n) {
      terms.emplace_back(i, i, 1.0);
      terms.emplace_back(i, i + 1, 1.0);
      graph.add_edge(i, i + 1);
    }
    agents.emplace_back("a" + std::to_string(i), plant(i), observer(0.01), x0(i));
  }
  etopt::SparseMatrix C(n - 1, n);
  C.setFromTriplets(terms.begin(), terms.end());
  etopt::Problem problem(std::move(costs), C, Eigen::VectorXd::Ones(n - 1));
  const Index count = problem.n() + problem.m();
  const auto tp =
      Trigger<double>::automatic(TriggerRule::decentralized, count,
                                 etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.1);
  return Driver<LinearPlant>(std::move(problem), graph, Trigger<double>(tp, count),
                             std::move(agents), opt);
}

TEST(DriverPhysical, ObserverConditionWarningsStayBoundedForManyFailingAgents) {
  // 12 agents on a path, x_i + x_{i+1} = 1; p(x) = -3x fails (L_p = 3) k2 = 3 >= L(2, 1) =
  // 1 + sqrt 2 for agents 0..9, p(x) = -x holds for agents 10, 11: the first
  // kListedObserverWarnings failing agents are named, the other 2 only counted.
  auto d = linear_path_driver(
      12, [](Index) { return 1.0; }, [](Index i) { return LinearPlant(i < 10 ? -3.0 : -1.0, 1.0); },
      [](Index) { return 0.0; });
  std::vector<std::string> named, counted;
  for (const auto& w : d.warnings()) {
    if (w.rfind("observer: ", 0) == 0) named.push_back(w.substr(10, w.find(':', 10) - 10));
    if (w.rfind("observer condition: ", 0) == 0) counted.push_back(w);
  }
  ASSERT_EQ(Driver<LinearPlant>::kListedObserverWarnings, 8);
  EXPECT_EQ(named, (std::vector<std::string>{"a0", "a1", "a2", "a3", "a4", "a5", "a6", "a7"}));
  ASSERT_EQ(counted.size(), 1u);
  EXPECT_NE(counted[0].find("2 more agent(s)"), std::string::npos) << counted[0];
  EXPECT_NE(counted[0].find("10 of 12"), std::string::npos) << counted[0];
}

// ---- nonlinear plant, quartic costs ----------------------------------------------------------

TEST(DriverPhysical, NonlinearPlantWithQuarticCostsConverges) {
  // f_i(z) = w_i ((z - c_i)^2 / 2 + (z - c_i)^4 / 12), f'' = w (1 + (z - c)^2) in
  // [w, 7.25 w] on [-2, 2]; one constraint x0 + x1 + x2 = 1 on a triangle. Truth: bisection on
  // the multiplier of f_i'(x_i) = -lambda.
  const double w[] = {0.5, 0.8, 1.0}, c[] = {-0.5, 0.2, 0.5};
  std::vector<etopt::Cost> costs;
  for (int i = 0; i < 3; ++i) {
    const double wi = w[i], ci = c[i];
    costs.push_back(etopt::Cost::smooth(
        [=](double z) {
          const double u = z - ci;
          return wi * (u * u / 2 + u * u * u * u / 12);
        },
        [=](double z) {
          const double u = z - ci;
          return wi * (u + u * u * u / 3);
        },
        {wi, 7.25 * wi},
        [=](double z) {
          const double u = z - ci;
          return wi * (1 + u * u);
        }));
  }
  etopt::ProblemOptions po;
  po.curvature_sample_lo = -2.0;
  po.curvature_sample_hi = 2.0;
  Eigen::MatrixXd C(1, 3);
  C << 1, 1, 1;
  const etopt::Problem problem(costs, etopt::SparseMatrix(C.sparseView()), Eigen::VectorXd::Ones(1),
                               po);
  auto x_of = [&](int i, double lambda) {  // f_i'(x) = -lambda, f_i' increasing
    double lo = -10, hi = 10;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi), u = mid - c[i];
      (w[i] * (u + u * u * u / 3) < -lambda ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  double lo = -10, hi = 10;  // sum x_i(lambda) decreases in lambda
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (x_of(0, mid) + x_of(1, mid) + x_of(2, mid) > 1.0 ? lo : hi) = mid;
  }
  const double lambda = 0.5 * (lo + hi);
  const Eigen::Vector3d y_star(x_of(0, lambda), x_of(1, lambda), x_of(2, lambda));

  auto p = [](double x, double) { return -x - 0.5 * std::sin(x); };
  std::vector<Agent<FunctionPlant>> agents;
  const double db[] = {0.2, -0.3, 0.1}, x0[] = {0.8, -0.6, 0.1};
  for (int i = 0; i < 3; ++i) {
    const double dbi = db[i];
    FunctionPlant plant(
        p, 2.0,
        [=](double x, double u, double t) {
          return p(x, t) + 0.2 * x - 0.1 * std::sin(2 * x) + (2.0 + dbi) * u;
        },
        1.5, 0.3);
    agents.emplace_back("n" + std::to_string(i), plant, observer(0.01), x0[i]);
  }
  const auto tp = Trigger<double>::automatic(
      TriggerRule::decentralized, 4, etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.1);
  Driver<FunctionPlant> d(problem, etopt::Graph(3, {{0, 1}, {1, 2}, {0, 2}}),
                          Trigger<double>(tp, 4), agents);
  Recorder rec;
  d.run(30.0, 1.0, rec);
  EXPECT_LT((d.optimum().x - y_star).cwiseAbs().maxCoeff(), 1e-9);  // Newton vs bisection
  double ex = 0.0, ey = 0.0;
  for (Index i = 0; i < 3; ++i) {
    const auto s = d.sample(i, 30.0);
    ex = std::max(ex, std::abs(s.x - y_star[i]));
    ey = std::max(ey, std::abs(s.y - y_star[i]));
  }
  std::printf("  nonlinear: max|y - y*| = %.3e, max|x - y*| = %.3e, %zu broadcasts\n", ey, ex,
              d.broadcasts_total());
  EXPECT_LT(ey, 1e-6);
  EXPECT_LT(ex, 1e-4);
  EXPECT_EQ(rec.sample_times.size(), 31u);
}

// ---- engineering properties of the physical layer ----------------------------------------------

/// Both runs broadcast as often and every sample of every real agent is bit-identical.
void expect_same_run(const Recorder& ref, const Recorder& other, Index n, const std::string& what) {
  ASSERT_EQ(other.broadcasts.size(), ref.broadcasts.size()) << what;
  ASSERT_EQ(other.samples.size(), ref.samples.size()) << what;
  for (std::size_t k = 0; k < ref.samples.size(); ++k)
    for (Index i = 0; i < n; ++i) {
      const auto &a = ref.samples[k][i], &b = other.samples[k][i];
      EXPECT_EQ(a.x, b.x) << what << ", sample " << k << ", agent " << i;
      EXPECT_EQ(a.e_hat, b.e_hat) << what;
      EXPECT_EQ(a.ebar_hat, b.ebar_hat) << what;
      EXPECT_EQ(a.u, b.u) << what;
      EXPECT_EQ(a.y, b.y) << what;
    }
}

// DriverOptions::kink_budget = 0 (the default) sizes the batches by the plants propagated in
// closed form - 4 kinks per such plant, at least 65 536 - and an explicit budget is kept; the
// larger batch changes no result (a plant stops only at its kinks, samples and t_end).
TEST(DriverPhysical, AutomaticKinkBudgetScalesWithClosedFormPlants) {
  const Index n = 20000;
  auto run = [&](std::size_t budget, bool exact_linear, Recorder& rec) {
    etopt::DriverOptions opt;
    opt.kink_budget = budget;
    opt.integrator.exact_linear = exact_linear;
    auto d = linear_path_driver(  // heterogeneous gamma; every broadcast kinks three plants
        n, [](Index i) { return 1.0 + 0.5 * static_cast<double>(i % 3); },
        [](Index) { return LinearPlant(-1.0, 1.0, 0.1, 0.05); },
        [](Index i) { return 0.1 * static_cast<double>(i % 7); }, opt);
    rec.keep_samples = true;
    d.run(0.15, 0.15, rec);
    return d.kink_budget();
  };
  Recorder automatic, fixed;
  EXPECT_EQ(run(0, true, automatic), 4u * static_cast<std::size_t>(n));  // 80 000 > 65 536
  EXPECT_EQ(run(std::size_t{1} << 16, true, fixed), std::size_t{1} << 16);
  // enough kinks (three per broadcast) for the fixed budget to batch more often than the automatic
  ASSERT_GT(3 * automatic.broadcasts.size(), 2u * 4u * static_cast<std::size_t>(n));
  ASSERT_EQ(automatic.broadcasts.size(), fixed.broadcasts.size());
  expect_same_run(automatic, fixed, n, "automatic against 65 536");
  Recorder odeint;
  EXPECT_EQ(run(0, false, odeint), std::size_t{1} << 16);  // no closed-form plant
  for (const auto& [budget, expected] :  // few agents: the floor; an explicit budget is kept
       std::vector<std::pair<std::size_t, std::size_t>>{{0, 1 << 16}, {1000, 1000}}) {
    etopt::DriverOptions opt;
    opt.kink_budget = budget;
    auto d = linear_path_driver(
        12, [](Index) { return 1.0; }, [](Index) { return LinearPlant(-1.0, 1.0); },
        [](Index) { return 0.0; }, opt);
    Recorder rec;
    d.run(0.1, 0.1, rec);
    EXPECT_EQ(d.kink_budget(), expected);
  }
}

// With a small kink_budget (or agent_kink_budget) the plants are advanced in many batches,
// which threads >= 2 run on workers while the optimisation layer goes on
// (Driver::start_batch). On the odeint path the plant's trajectory does not depend on where it
// is stopped, so every sample must be bit-identical for any budget and thread count.
TEST(DriverPhysical, ResultsDoNotDependOnTheThreadCountOrTheKinkBudget) {
  const auto r = etopt_test::random_instance(11);
  const Index N = r.n + r.m;
  auto run = [&](int threads, std::size_t budget, std::size_t agent_budget = 1 << 16,
                 std::uint32_t id_limit = 0) {
    const auto agents = function_agents(r.x0);
    etopt::DriverOptions opt;
    opt.threads = threads;
    opt.kink_budget = budget;
    opt.agent_kink_budget = agent_budget;
    const auto tp = Trigger<double>::automatic(TriggerRule::decentralized, N,
                                               etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.1);
    Driver<FunctionPlant> d(r.problem(), r.graph, Trigger<double>(tp, N), agents, opt);
    if (id_limit > 0)
      etopt::detail::DriverTestAccess<Driver<FunctionPlant>>::set_id_limit(d, id_limit);
    Recorder rec;
    rec.keep_samples = true;
    d.run(2.0, 0.5, rec);
    if (budget < 100) {
      EXPECT_GT(rec.broadcasts.size(), 20 * budget) << "too few to batch";
    }
    return rec;
  };
  const auto ref = run(1, std::size_t{1} << 16);
  ASSERT_EQ(ref.samples.size(), 5u);
  struct Case {
    int threads;
    std::size_t budget, agent_budget;
    std::uint32_t id_limit;  ///< 3: the kink epoch restarts every 3 batches (0: not lowered)
  };
  for (const auto& [threads, budget, agent_budget, id_limit] :
       std::vector<Case>{{2, 1 << 16, 1 << 16, 0},
                         {1, 5, 1 << 16, 0},
                         {2, 5, 1 << 16, 0},
                         {3, 5, 1 << 16, 0},
                         {2, 1, 1 << 16, 0},
                         {1, 1 << 16, 2, 0},
                         {2, 1 << 16, 3, 0},
                         {2, 4, 2, 0},
                         {1, 5, 1 << 16, 3},
                         {2, 4, 2, 3}}) {
    const auto other = run(threads, budget, agent_budget, id_limit);
    expect_same_run(ref, other, r.n,
                    std::to_string(threads) + " threads, budget " + std::to_string(budget) +
                        ", agent budget " + std::to_string(agent_budget) + ", id limit " +
                        std::to_string(id_limit));
  }
}

// A constraint's count of incremental residual updates (after as many as its row has members
// the residual is recomputed exactly) is kept where a real agent keeps its kink epoch. The epoch
// restarts every few batches here (id limit 3, a batch every 2 kinks); restarting it must
// clear the real agents' epochs only, so the counts end as on a run without restarts.
TEST(DriverPhysical, KinkEpochRestartsLeaveTheResidualUpdateCountsAlone) {
  etopt_test::RandomOptions o;
  o.n_lo = 20;
  o.n_hi = 30;
  const auto r = etopt_test::random_instance(101, o);
  const Index N = r.n + r.m;
  auto run = [&](std::uint32_t id_limit) {
    const auto agents = function_agents(r.x0);
    etopt::DriverOptions opt;
    opt.kink_budget = 2;
    // Agent-wise gamma: agents broadcast at instants of their own, so the counts do not all
    // cycle back to 0 together (as with one gamma for all).
    const auto tp = etopt_test::heterogeneous(7, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()),
                                              0.3, 0.9, 0.15);
    Driver<FunctionPlant> d(r.problem(), r.graph, Trigger<double>(tp, N), agents, opt);
    if (id_limit > 0)
      etopt::detail::DriverTestAccess<Driver<FunctionPlant>>::set_id_limit(d, id_limit);
    Recorder rec;
    d.run(1.0, 0.0, rec);
    EXPECT_GT(rec.broadcasts.size(), 100u) << "too few batches to restart the epoch";
    return etopt::detail::DriverTestAccess<Driver<FunctionPlant>>::residual_updates(d);
  };
  const auto ref = run(0), restarted = run(3);
  ASSERT_EQ(ref.size(), static_cast<std::size_t>(r.m));
  EXPECT_EQ(restarted, ref);
  EXPECT_GT(*std::max_element(ref.begin(), ref.end()), 0u) << "no incremental update to keep";
}

// The exact linear path restarts its closed form wherever the plant is stopped. A batch that
// the kink budget starts only works off the logged kinks (the plants stay at their last
// kink), so only kinks, samples, timed changes and t_end stop a plant: results do not depend
// on the budgets either, to the last bit (they did in the last bits while every batch also
// advanced its agents to the batch's time).
TEST(DriverPhysical, ExactPathResultsDoNotDependOnTheThreadCountOrTheKinkBudget) {
  // A sparse problem with agent-wise gamma: agents kink at instants of their own, so a batch
  // finds most of its agents' last kinks before the batch's time.
  const auto r = etopt_test::random_instance(11);
  const Index N = r.n + r.m;
  const auto tp =
      etopt_test::heterogeneous(5, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.3, 0.9, 0.15);
  auto run = [&](int threads, std::size_t budget, std::size_t agent_budget) {
    std::vector<Agent<LinearPlant>> agents;
    for (Index i = 0; i < r.n; ++i)
      agents.emplace_back("l" + std::to_string(i),
                          LinearPlant(-1.0 - 0.25 * static_cast<double>(i % 4), 1.5, 0.3, -0.2),
                          observer(0.02), r.x0[i]);
    etopt::DriverOptions opt;
    opt.threads = threads;
    opt.kink_budget = budget;
    opt.agent_kink_budget = agent_budget;
    Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N), agents, opt);
    Recorder rec;
    rec.keep_samples = true;
    d.run(2.0, 0.5, rec);
    for (Index i = 0; i < r.n; ++i)
      EXPECT_TRUE(d.agent(i).exact());
    return rec;
  };
  const auto ref = run(1, std::size_t{1} << 16, 64);
  ASSERT_EQ(ref.samples.size(), 5u);
  for (const auto& [threads, budget, agent_budget] :
       std::vector<std::tuple<int, std::size_t, std::size_t>>{{2, std::size_t{1} << 16, 64},
                                                              {1, 3, 64},
                                                              {2, 3, 64},
                                                              {3, 1, 64},
                                                              {1, 1 << 16, 2},
                                                              {2, 7, 3}}) {
    const auto other = run(threads, budget, agent_budget);
    EXPECT_GT(other.broadcasts.size(), 20 * std::min<std::size_t>(budget, 100))
        << "too few kinks to batch";
    expect_same_run(ref, other, r.n,
                    std::to_string(threads) + " threads, budget " + std::to_string(budget) +
                        ", agent budget " + std::to_string(agent_budget));
  }
}

// On a dense problem every agent kinks at every instant; agent_kink_budget, not kink_budget,
// then bounds each agent's logged kinks (which would otherwise grow with the time between
// samples). Watched from on_broadcast, where the log belongs to the optimisation thread.
TEST(DriverPhysical, AgentKinkBudgetBoundsEveryQueue) {
  struct Watch : Recorder {
    const Driver<LinearPlant>* d = nullptr;
    std::size_t longest = 0;
    void on_broadcast(const etopt::Broadcast& b) {
      Recorder::on_broadcast(b);
      for (Index i = 0; i < d->n(); ++i)
        longest = std::max(longest, d->pending_kinks(i));
    }
  };
  auto longest_queue = [](std::size_t agent_budget, int threads) {
    etopt::DriverOptions opt;
    opt.threads = threads;
    opt.agent_kink_budget = agent_budget;
    auto d = example1_driver(opt);
    Watch w;
    w.d = &d;
    d.run(3.0, 3.0, w);  // one sample, at t_end: only the budgets work the queues off
    EXPECT_GT(w.broadcasts.size(), 200u);
    return w.longest;
  };
  EXPECT_GT(longest_queue(1 << 16, 1), 40u);  // without the bound, queues grow to the sample
  for (int threads : {1, 2}) {
    EXPECT_LE(longest_queue(8, threads), 8u);
    EXPECT_LE(longest_queue(1, threads), 1u);
  }
}

TEST(DriverPhysical, NonFinitePlantStateNamesTheAgentAndTime) {
  const auto problem = etopt_test::example1_problem(0.04);
  std::vector<Agent<FunctionPlant>> agents;
  for (int i = 0; i < 4; ++i)
    agents.emplace_back(i == 2 ? "bad" : "ok" + std::to_string(i),
                        FunctionPlant([](double x, double) { return -x; }, 1.0,
                                      [i](double x, double u, double t) {
                                        return i == 2 && t > 0.3 ? NAN : -x + u;
                                      }),
                        observer(0.02), 0.0);
  const auto tp = Trigger<double>::automatic(
      TriggerRule::decentralized, 8, etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.1);
  Driver<FunctionPlant> d(problem, etopt_test::example1_graph(), Trigger<double>(tp, 8), agents);
  Recorder rec;
  try {
    d.run(1.0, 0.05, rec);
    ADD_FAILURE() << "no exception";
  } catch (const etopt::numerical_failure& e) {
    EXPECT_EQ(e.who(), "bad");
    EXPECT_GT(e.time(), 0.3);
    EXPECT_LT(e.time(), 0.4);
  }
  // Found inside a batch (kink_budget 2, no samples before t = 1): the same failure, reported
  // after the same broadcasts, on 1 and on 2 threads.
  std::vector<std::size_t> seen;
  for (int threads : {1, 2}) {
    etopt::DriverOptions opt;
    opt.threads = threads;
    opt.kink_budget = 2;
    Driver<FunctionPlant> b(problem, etopt_test::example1_graph(), Trigger<double>(tp, 8), agents,
                            opt);
    Recorder brec;
    try {
      b.run(1.0, 0.0, brec);
      ADD_FAILURE() << "no exception on " << threads << " threads";
    } catch (const etopt::numerical_failure& e) {
      EXPECT_EQ(e.who(), "bad");
      EXPECT_GT(e.time(), 0.3);
      EXPECT_LT(e.time(), 0.4);
    }
    seen.push_back(brec.broadcasts.size());
  }
  EXPECT_EQ(seen[0], seen[1]);
  EXPECT_GT(seen[0], 0u);
}

// The partitioned loop (threads >= 2) runs the lanes' plants on their threads: a plant that
// fails there is reported as with the serial loop - the same agent and time, after the same
// broadcasts and samples (at the next catch-up: here the sample after t = 0.3).
TEST(DriverPhysical, PlantFailureInAPartitionedRunIsTheSerialLoops) {
  const Index n = 300;
  std::vector<etopt::Cost> costs;
  std::vector<Eigen::Triplet<double>> terms;
  etopt::Graph graph(n);
  std::vector<Agent<FunctionPlant>> agents;
  for (Index i = 0; i < n; ++i) {
    costs.push_back(etopt::Cost::quadratic(1.0 + 0.5 * static_cast<double>(i % 3)));
    if (i + 1 < n) {
      terms.emplace_back(i, i, 1.0);
      terms.emplace_back(i, i + 1, 1.0);
      graph.add_edge(i, i + 1);
    }
    agents.emplace_back("a" + std::to_string(i),
                        FunctionPlant([](double x, double) { return -x; }, 1.0,
                                      [i](double x, double u, double t) {
                                        return i == 220 && t > 0.3 ? NAN : -x + u;
                                      }),
                        observer(0.02), 0.1 * static_cast<double>(i % 7));
  }
  etopt::SparseMatrix C(n - 1, n);
  C.setFromTriplets(terms.begin(), terms.end());
  const etopt::Problem problem(std::move(costs), C, Eigen::VectorXd::Ones(n - 1));
  const Index N = problem.n() + problem.m();
  const auto tp = etopt_test::heterogeneous(
      3, N, etopt::admissible_gamma(problem.M_lo(), problem.M_hi()), 0.2, 0.9, 0.5);
  std::vector<Recorder> recs(2);
  for (int k = 0; k < 2; ++k) {
    etopt::DriverOptions opt;
    opt.threads = k + 1;
    opt.partition = etopt::DriverOptions::Partition::always;
    opt.kink_budget = 50;
    Driver<FunctionPlant> d(problem, graph, Trigger<double>(tp, N), agents, opt);
    try {
      d.run(1.0, 0.1, recs[k]);
      ADD_FAILURE() << "no exception on " << k + 1 << " threads";
    } catch (const etopt::numerical_failure& e) {
      EXPECT_EQ(e.who(), "a220");
      EXPECT_GT(e.time(), 0.3);
      EXPECT_LT(e.time(), 0.4);
    }
    if (k == 1) {
      EXPECT_GT(d.partition_stats().phases, 0u);
    }
  }
  EXPECT_EQ(recs[0].sample_times, recs[1].sample_times);
  // Samples at 0, 0.1, 0.2: the steps to 0.3 already evaluate the plant just past it.
  EXPECT_EQ(recs[0].sample_times.size(), 3u);
  ASSERT_EQ(recs[0].broadcasts.size(), recs[1].broadcasts.size());
  for (std::size_t k = 0; k < recs[0].broadcasts.size(); ++k)
    ASSERT_TRUE(recs[0].broadcasts[k].t == recs[1].broadcasts[k].t &&
                recs[0].broadcasts[k].agent == recs[1].broadcasts[k].agent &&
                recs[0].broadcasts[k].value == recs[1].broadcasts[k].value)
        << "broadcast " << k;
}

}  // namespace
