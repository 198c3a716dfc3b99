// Tests of etopt/driver.hpp, event semantics (ALGORITHM.md 4.1-4.3), on the optimisation layer
// alone. Truth is independent of the driver: a reference model replays each recorded broadcast
// log and recomputes every instant from the closed form (linear in t between events), the
// cascade by its own fixed-point iteration; the paper's Claims 1 and 2; the IMPORTANT
// consequence (uniform gamma = periodic sampling); the periodic and centralized rules against
// their discrete-time recurrences / closed forms, and the continuous rule against the matrix
// exponential of the linear primal-dual flow.
#include "etopt/driver.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "driver_util.hpp"
#include "test_util.hpp"

// The id restart test lowers the Driver's 32-bit instant / round id limit.
template <>
struct etopt::detail::DriverTestAccess<etopt::Driver<etopt::LinearPlant>> {
  static void set_id_limit(etopt::Driver<etopt::LinearPlant>& d, std::uint32_t limit) {
    d.id_limit_ = limit;
  }
  /// The partitioned loop moves its cut every `phases` phases, whatever the lanes' times.
  static void move_cut_every(etopt::Driver<etopt::LinearPlant>& d, std::size_t phases) {
    d.recut_test_ = phases;
  }
};

namespace {

using etopt::Broadcast;
using etopt::BroadcastCause;
using etopt::Driver;
using etopt::DriverOptions;
using etopt::Index;
using etopt::LinearPlant;
using etopt::Trigger;
using etopt::TriggerRule;
using etopt_test::Recorder;

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v)
    s += x + "\n";
  return s;
}

etopt_test::RandomOptions mid_sized() {
  etopt_test::RandomOptions o;
  o.n_lo = 20;
  o.n_hi = 30;
  return o;
}

// ---- closed-form instants: the bisection agrees with the reference over > 1000 broadcasts ------

struct ClosedFormCase {
  bool predict_roots;
  double event_tol;
  TriggerRule rule;
};

class ClosedForm : public ::testing::TestWithParam<ClosedFormCase> {};

TEST_P(ClosedForm, EveryInstantMatchesTheReferenceModel) {
  const auto param = GetParam();
  const auto r = etopt_test::random_instance(101, mid_sized());
  const auto problem = r.problem();
  const Index N = r.n + r.m;
  // Small r_min: most instants are threshold broadcasts, still with some cascades.
  auto tp =
      etopt_test::heterogeneous(7, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.3, 0.9, 0.15);
  tp.rule = param.rule;
  tp.threshold = param.rule == TriggerRule::mixed ? 1e-3 : 0.0;
  DriverOptions opt = etopt_test::optimisation_only(param.event_tol);
  opt.predict_roots = param.predict_roots;
  Driver<LinearPlant> driver(problem, r.graph, Trigger<double>(tp, N),
                             etopt_test::plain_agents(r.x0), opt);
  Recorder rec;
  driver.run(3.0, 0.0, rec);
  ASSERT_TRUE(etopt_test::log_invariant_errors(rec.broadcasts, N).empty())
      << join(etopt_test::log_invariant_errors(rec.broadcasts, N));

  etopt_test::Reference ref(problem, r.graph, tp, true, param.event_tol);
  const auto rep = ref.replay(rec.broadcasts, 3.0);
  EXPECT_TRUE(rep.errors.empty()) << join(rep.errors);
  EXPECT_GE(rep.threshold_checked, 2000u);
  EXPECT_GE(rep.tight, rep.threshold_checked * 95 / 100) << "rounding slack rarely below event_tol";
  EXPECT_GT(rep.sync, 0u);  // heterogeneous gamma: the sync rule acts
  EXPECT_GE(rep.max_round, 2);
  EXPECT_LT(rep.max_value_dev, 1e-12);
  // Every change of a real agent's rate, counted from the rates the reference recomputes
  // after each round (at least one per real agent's broadcast, more where cascades go on).
  EXPECT_EQ(driver.kinks_total(), rep.rate_changes);
  EXPECT_GT(rep.rate_changes, static_cast<std::size_t>(r.n));
  RecordProperty("broadcasts", static_cast<int>(rec.broadcasts.size()));
  std::printf(
      "  %zu broadcasts, %zu instants, %zu threshold checked (%zu tight), %zu sync, "
      "%zu cascade threshold, max round %d, max |T - P| = %.3g\n",
      rec.broadcasts.size(), rep.instants, rep.threshold_checked, rep.tight, rep.sync,
      rep.cascade_threshold, rep.max_round, rep.max_dev);
}

INSTANTIATE_TEST_SUITE_P(Driver, ClosedForm,
                         ::testing::Values(ClosedFormCase{true, 1e-12, TriggerRule::decentralized},
                                           ClosedFormCase{false, 1e-12, TriggerRule::decentralized},
                                           ClosedFormCase{true, 1e-9, TriggerRule::decentralized},
                                           ClosedFormCase{false, 1e-9, TriggerRule::decentralized},
                                           ClosedFormCase{true, 1e-12, TriggerRule::mixed}),
                         [](const auto& info) {
                           return std::string(info.param.predict_roots ? "predicted"
                                                                       : "bisection") +
                                  (info.param.event_tol < 1e-10 ? "_tol12_" : "_tol9_") +
                                  etopt::to_string(info.param.rule);
                         });

TEST(ClosedFormBattery, ReferenceAgreesAcrossRulesFormsAndLagrangians) {
  // 10 random problems each: absolute, mixed, the paper_literal form (e^2 >= gamma g^2) and
  // the regular Lagrangian, all with heterogeneous gamma.
  struct Case {
    TriggerRule rule;
    etopt::TriggerForm form;
    etopt::Lagrangian lagrangian;
    double threshold;
  };
  const std::vector<Case> cases{
      {TriggerRule::absolute, etopt::TriggerForm::proof, etopt::Lagrangian::augmented, 1e-3},
      {TriggerRule::mixed, etopt::TriggerForm::proof, etopt::Lagrangian::augmented, 1e-4},
      {TriggerRule::decentralized, etopt::TriggerForm::paper_literal, etopt::Lagrangian::augmented,
       0},
      {TriggerRule::decentralized, etopt::TriggerForm::proof, etopt::Lagrangian::regular, 0}};
  std::size_t checked = 0;
  for (const auto& c : cases)
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const auto r = etopt_test::random_instance(seed);
      const Index N = r.n + r.m;
      double bound = etopt::admissible_gamma(r.M_lo(), r.M_hi());
      if (c.form == etopt::TriggerForm::paper_literal) bound *= bound;  // beta = sqrt(gamma)
      auto tp = etopt_test::heterogeneous(seed + 100, N, bound);
      tp.rule = c.rule;
      tp.form = c.form;
      tp.threshold = c.threshold;
      auto opt = etopt_test::optimisation_only();
      opt.lagrangian = c.lagrangian;
      Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                            etopt_test::plain_agents(r.x0), opt);
      Recorder rec;
      d.run(2.0, 0.0, rec);
      EXPECT_TRUE(etopt_test::log_invariant_errors(rec.broadcasts, N).empty());
      etopt_test::Reference ref(r.problem(), r.graph, tp,
                                c.lagrangian == etopt::Lagrangian::augmented, 1e-12);
      const auto rep = ref.replay(rec.broadcasts, 2.0);
      EXPECT_TRUE(rep.errors.empty()) << etopt::to_string(c.rule) << " seed " << seed << "\n"
                                      << join(rep.errors);
      checked += rep.threshold_checked;
    }
  EXPECT_GT(checked, 1000u);
}

// ---- Claim 1 ---------------------------------------------------------------------------------

/// Every interval (t_k, t_{k+1}) of an agent whose next broadcast is a round-1 threshold and in
/// which no G^a-neighbour broadcast: Claim 1 says t_{k+1} - t_k = gamma_a.
struct Claim1Stats {
  std::size_t intervals = 0;
  double max_dev = 0.0;
};
Claim1Stats claim1(const std::vector<Broadcast>& log, const std::vector<std::vector<Index>>& nb,
                   const std::vector<double>& gamma) {
  Claim1Stats st;
  const auto N = nb.size();
  std::vector<double> last(N, -1.0), last_any_nb(N, -1.0);
  for (const auto& b : log) {
    const auto a = static_cast<std::size_t>(b.agent);
    if (last[a] >= 0 && b.cause == BroadcastCause::threshold && b.round == 1 &&
        last_any_nb[a] <= last[a]) {
      ++st.intervals;
      st.max_dev = std::max(st.max_dev, std::abs(b.t - last[a] - gamma[a]));
    }
    last[a] = b.t;
    for (Index c : nb[a])
      last_any_nb[static_cast<std::size_t>(c)] = b.t;
  }
  return st;
}

TEST(DriverClaim1, AnAgentHearingNothingRebroadcastsExactlyGammaLater) {
  // Example 1 (cost_scale 0.04): x11 is fast (gamma = 0.2 b), everybody else slow
  // (0.9 b) with r_min = 0.1 b < 0.2 b so nobody syncs to x11. Until a slow agent fires,
  // x11 broadcasts at exactly k * gamma_x11.
  const auto problem = etopt_test::example1_problem(0.04);
  const double b = etopt::admissible_gamma(problem.M_lo(), problem.M_hi());
  auto tp = Trigger<double>::automatic(TriggerRule::decentralized, 8, b, 0.1);
  for (auto& g : tp.gamma)
    g = 0.9 * b;
  for (auto& r : tp.r_min)
    r = 0.1 * b;
  tp.gamma[0] = 0.2 * b;
  tp.r_min[0] = 0.05 * b;
  const double tol = 1e-12;
  Driver<LinearPlant> driver(problem, etopt_test::example1_graph(), Trigger<double>(tp, 8),
                             etopt_test::plain_agents(Eigen::Vector4d(0.1, 0.9, 0.4, 0.2)),
                             etopt_test::optimisation_only(tol));
  Recorder rec;
  driver.run(0.85 * b, 0.0, rec);
  std::vector<double> t0;
  for (const auto& br : rec.broadcasts)
    if (br.t > 0) {
      EXPECT_EQ(br.agent, 0) << "only x11 may broadcast before 0.85 gamma_slow, got " << br.agent
                             << " at " << br.t;
      EXPECT_EQ(br.cause, BroadcastCause::threshold);
      t0.push_back(br.t);
    }
  ASSERT_EQ(t0.size(), 4u);  // 0.2, 0.4, 0.6, 0.8 x b
  for (std::size_t k = 0; k < t0.size(); ++k)
    EXPECT_NEAR(t0[k], static_cast<double>(k + 1) * 0.2 * b, (k + 1) * tol);
}

TEST(DriverClaim1, HoldsOnEveryQuietIntervalOfARandomRun) {
  const auto r = etopt_test::random_instance(202, mid_sized());
  const Index N = r.n + r.m;
  const auto tp =
      etopt_test::heterogeneous(3, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.2, 0.9, 0.3);
  const double tol = 1e-12;
  Driver<LinearPlant> driver(r.problem(), r.graph, Trigger<double>(tp, N),
                             etopt_test::plain_agents(r.x0), etopt_test::optimisation_only(tol));
  Recorder rec;
  driver.run(4.0, 0.0, rec);
  const auto nb = etopt_test::augmented_neighbours(r.graph, r.C);
  const auto st = claim1(rec.broadcasts, nb, tp.gamma);
  EXPECT_GE(st.intervals, 100u);
  EXPECT_LE(st.max_dev, tol) << "over " << st.intervals << " quiet intervals";
}

// ---- cascade semantics -------------------------------------------------------------------------

TEST(DriverCascade, OneThresholdBroadcastSyncsTheChainAtTheSameInstant) {
  // Path x0 - x1 - x2 - x3, rows x0 + x1 = 1, x1 + x2 = 1, x2 + x3 = 1 (virtual agents 4, 5, 6).
  // x0 is fast (gamma_0 = 0.2 b); the others have gamma = 0.9 b and r_min = 0.8 b > gamma_0, so
  // x0's threshold broadcast at gamma_0 makes its G^a-neighbours x1 and row 0 sync (round 2),
  // then theirs: x2 and row 1 (round 3), then x3 and row 2 (round 4) - all at t = gamma_0.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(3, 4);
  C << 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 1, 1;
  std::vector<double> a{0.5, 0.6, 0.7, 0.8}, bq{0.0, 0.0, 0.0, 0.0};
  std::vector<etopt::Cost> costs;
  for (double ai : a)
    costs.push_back(etopt::Cost::quadratic(ai));
  const etopt::Problem problem(costs, etopt::SparseMatrix(C.sparseView()), Eigen::Vector3d::Ones());
  const etopt::Graph path(4, {{0, 1}, {1, 2}, {2, 3}});
  const double b = etopt::admissible_gamma(problem.M_lo(), problem.M_hi());
  auto tp = Trigger<double>::automatic(TriggerRule::decentralized, 7, b, 0.1);
  for (auto& g : tp.gamma)
    g = 0.9 * b;
  for (auto& r : tp.r_min)
    r = 0.8 * b;
  tp.gamma[0] = 0.2 * b;
  tp.r_min[0] = 0.1 * b;
  const double tol = 1e-12;
  Driver<LinearPlant> driver(problem, path, Trigger<double>(tp, 7),
                             etopt_test::plain_agents(Eigen::Vector4d(0.9, -0.3, 0.4, 0.8)),
                             etopt_test::optimisation_only(tol));
  Recorder rec;
  driver.run(0.3 * b, 0.0, rec);
  std::vector<Broadcast> first;
  for (const auto& br : rec.broadcasts)
    if (br.t > 0) first.push_back(br);
  struct E {
    Index agent;
    BroadcastCause cause;
    int round;
  };
  const std::vector<E> expected{{0, BroadcastCause::threshold, 1}, {1, BroadcastCause::sync, 2},
                                {4, BroadcastCause::sync, 2},      {2, BroadcastCause::sync, 3},
                                {5, BroadcastCause::sync, 3},      {3, BroadcastCause::sync, 4},
                                {6, BroadcastCause::sync, 4}};
  ASSERT_EQ(first.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(first[k].t, first[0].t) << "one instant";
    EXPECT_EQ(first[k].agent, expected[k].agent) << k;
    EXPECT_EQ(first[k].cause, expected[k].cause) << k;
    EXPECT_EQ(first[k].round, expected[k].round) << k;
    EXPECT_EQ(first[k].is_virtual, expected[k].agent >= 4);
  }
  EXPECT_NEAR(first[0].t, 0.2 * b, tol);
  // The same run replayed by the reference model (including the later repetitions).
  driver.run(3.0, 0.0, rec);
  etopt_test::Reference ref(problem, path, tp, true, tol);
  const auto rep = ref.replay(rec.broadcasts, 3.0);
  EXPECT_TRUE(rep.errors.empty()) << join(rep.errors);
  EXPECT_GE(rep.max_round, 4);
}

// ---- Claim 2 -----------------------------------------------------------------------------------

TEST(DriverClaim2, NoBroadcastBeforeMinRminAfterAnAllAgentBroadcast) {
  // All-agent broadcasts: init at t = 0 and every scenario instant. After each, every e is 0, so
  // the first broadcast is at t_a + min_a gamma_a (Claim 1) > t_a + min_a r_min_a (Claim 2).
  const auto r = etopt_test::random_instance(303, mid_sized());
  const Index N = r.n + r.m;
  const auto tp =
      etopt_test::heterogeneous(5, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.3, 0.9, 0.8);
  const double tol = 1e-12;
  Driver<LinearPlant> driver(r.problem(), r.graph, Trigger<double>(tp, N),
                             etopt_test::plain_agents(r.x0), etopt_test::optimisation_only(tol));
  driver.schedule(etopt::ScenarioChange::rhs_value(0.7, 0, r.d[0] + 0.5));
  driver.schedule(etopt::ScenarioChange::rhs_scale(1.3, r.m - 1, 0.5));
  driver.schedule(etopt::ScenarioChange::cost_change(1.9, 0, etopt::Cost::quadratic(0.6, 0.3)));
  Recorder rec;
  driver.run(2.5, 0.0, rec);
  const double min_rmin = *std::min_element(tp.r_min.begin(), tp.r_min.end());
  const double min_gamma = *std::min_element(tp.gamma.begin(), tp.gamma.end());
  const auto instants = etopt_test::group_instants(rec.broadcasts);
  int all_agent = 0;
  for (std::size_t k = 0; k + 1 < instants.size(); ++k) {
    const auto& in = instants[k];
    if (in.rounds.size() != 1 || static_cast<Index>(in.rounds[0].size()) != N) continue;
    const auto cause = in.rounds[0][0].cause;
    if (cause != BroadcastCause::init && cause != BroadcastCause::scenario) continue;
    ++all_agent;
    const double next = instants[k + 1].t;
    EXPECT_GE(next, in.t + min_rmin) << "Claim 2 after t = " << in.t;
    EXPECT_NEAR(next, in.t + min_gamma, tol + 1e-15 * in.t) << "Claim 1 after t = " << in.t;
  }
  EXPECT_EQ(all_agent, 4);  // init + three scenario instants
}

// ---- uniform gamma is periodic sampling (the IMPORTANT consequence of 4.1) -------------------

// Uniform gamma: every agent fires at every instant, so the decentralized driver's instants are
// the periodic rule's (a different code path: one all-agent round per period), broadcast for
// broadcast in index order, with the same values.
void expect_periodic_sampling(const etopt_test::RandomInstance& r) {
  const Index N = r.n + r.m;
  const double bound = etopt::admissible_gamma(r.M_lo(), r.M_hi());
  const auto dec = Trigger<double>::automatic(TriggerRule::decentralized, N, bound, 0.1);
  auto per = Trigger<double>::automatic(TriggerRule::periodic, N, bound, 0.1);
  per.period = dec.gamma[0];
  const double tol = 1e-12, t_end = 10.0;
  Driver<LinearPlant> a(r.problem(), r.graph, Trigger<double>(dec, N),
                        etopt_test::plain_agents(r.x0), etopt_test::optimisation_only(tol));
  Driver<LinearPlant> p(r.problem(), r.graph, Trigger<double>(per, N),
                        etopt_test::plain_agents(r.x0), etopt_test::optimisation_only(tol));
  Recorder ra, rp;
  ra.keep_samples = rp.keep_samples = true;
  a.run(t_end, 0.25, ra);
  p.run(t_end, 0.25, rp);
  const auto ia = etopt_test::group_instants(ra.broadcasts);
  const auto ip = etopt_test::group_instants(rp.broadcasts);
  ASSERT_EQ(ia.size(), ip.size());
  ASSERT_GT(ia.size(), 100u);
  double max_dt = 0.0, max_dv = 0.0;
  for (std::size_t k = 1; k < ia.size(); ++k) {
    ASSERT_EQ(ia[k].rounds.size(), 1u) << "no cascade with uniform gamma, t = " << ia[k].t;
    ASSERT_EQ(static_cast<Index>(ia[k].rounds[0].size()), N) << "all agents fire together";
    ASSERT_EQ(static_cast<Index>(ip[k].rounds[0].size()), N);
    max_dt = std::max(max_dt, std::abs(ia[k].t - ip[k].t) / static_cast<double>(k));
    for (Index j = 0; j < N; ++j) {
      EXPECT_EQ(ia[k].rounds[0][j].cause, BroadcastCause::threshold);
      EXPECT_EQ(ip[k].rounds[0][j].cause, BroadcastCause::periodic);
      max_dv = std::max(max_dv, std::abs(ia[k].rounds[0][j].value - ip[k].rounds[0][j].value));
    }
  }
  EXPECT_LE(max_dt, tol) << "instant drift per period";
  EXPECT_LT(max_dv, 1e-9);
  ASSERT_EQ(ra.samples.size(), rp.samples.size());
  for (std::size_t k = 0; k < ra.samples.size(); ++k)
    for (Index i = 0; i < r.n; ++i) {
      EXPECT_NEAR(ra.samples[k][i].y, rp.samples[k][i].y, 1e-9);
    }
}

TEST(DriverUniformGamma, DecentralizedIsPeriodicSamplingWithPeriodGamma) {
  expect_periodic_sampling(etopt_test::random_instance(404));
}

// The same with 120+ agents: an instant then takes the event queue's bulk paths (every agent
// out of the queue and back at once, the firing set sorted by a sweep instead of std::sort).
TEST(DriverUniformGamma, ALargeNetworkIsPeriodicSamplingToo) {
  etopt_test::RandomOptions o;
  o.n_lo = o.n_hi = 120;
  const auto r = etopt_test::random_instance(405, o);
  ASSERT_GE(r.n + r.m, 120);
  expect_periodic_sampling(r);
}

TEST(DriverHeterogeneousGamma, SyncFiresAndTheCascadeRuns) {
  const auto r = etopt_test::random_instance(404);
  const Index N = r.n + r.m;
  const auto tp = etopt_test::heterogeneous(9, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
  Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                        etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
  Recorder rec;
  d.run(5.0, 0.0, rec);
  std::size_t sync = 0, partial = 0;
  int max_round = 0;
  for (const auto& b : rec.broadcasts) {
    sync += b.cause == BroadcastCause::sync;
    max_round = std::max(max_round, b.round);
  }
  for (const auto& in : etopt_test::group_instants(rec.broadcasts)) {
    std::size_t count = 0;
    for (const auto& round : in.rounds)
      count += round.size();
    partial += static_cast<Index>(count) < N;
  }
  EXPECT_GT(sync, 0u);
  EXPECT_GE(max_round, 2);
  EXPECT_GT(partial, 0u) << "not every instant is an all-agent broadcast";
  etopt_test::Reference ref(r.problem(), r.graph, tp, true, 1e-12);
  const auto rep = ref.replay(rec.broadcasts, 5.0);
  EXPECT_TRUE(rep.errors.empty()) << join(rep.errors);
}

TEST(DriverHeterogeneousGamma, CascadeRoundsTakeRootsWithinEventTol) {
  // "Trigger roots closer than event_tol to t* belong to the instant t*" holds in every round:
  // a rate changed in round k can put an agent's root just after T, and it fires in round
  // k + 1. With a coarse event_tol such roots are common; the reference model asks for them.
  const auto r = etopt_test::random_instance(404);
  const Index N = r.n + r.m;
  for (const double tol : {1e-5, 1e-4}) {
    const auto tp = etopt_test::heterogeneous(9, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
    Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                          etopt_test::plain_agents(r.x0), etopt_test::optimisation_only(tol));
    Recorder rec;
    d.run(5.0, 0.0, rec);
    etopt_test::Reference ref(r.problem(), r.graph, tp, true, tol);
    const auto rep = ref.replay(rec.broadcasts, 5.0);
    EXPECT_TRUE(rep.errors.empty()) << "event_tol " << tol << ": " << join(rep.errors);
    EXPECT_GT(rep.cascade_threshold, 0u) << "event_tol " << tol;
  }
}

TEST(DriverHeterogeneousGamma, SyncHearsOnlyNeighboursWhenCIsIncompatible) {
  // Example 1 without the edge x11 - x21 (require_compatibility: false): row task1 couples two
  // agents that are not G^a-neighbours, so a broadcast of x11 changes x21's rate (through
  // task1's residual) without x21 hearing it. Rule (i) counts only G^a-neighbours' broadcasts:
  // x21 may then fire by the threshold rule, never by sync. The reference model's G^a comes
  // from the graph and C's sparsity.
  const auto p = etopt_test::example1_problem(0.04);
  const etopt::Graph g(4, {{0, 1}, {2, 3}, {1, 3}});
  const Index N = p.n() + p.m();
  DriverOptions lax = etopt_test::optimisation_only();
  lax.require_compatibility = false;
  std::size_t sync = 0, checked = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto tp = etopt_test::heterogeneous(seed, N, etopt::admissible_gamma(p.M_lo(), p.M_hi()));
    Driver<LinearPlant> d(p, g, Trigger<double>(tp, N),
                          etopt_test::plain_agents(Eigen::Vector4d(0.9, 0.2, 0.6, 0.1)), lax);
    Recorder rec;
    d.run(20.0, 0.0, rec);
    for (const auto& b : rec.broadcasts)
      sync += b.cause == BroadcastCause::sync;
    etopt_test::Reference ref(p, g, tp, true, 1e-12);
    const auto rep = ref.replay(rec.broadcasts, 20.0);
    checked += rep.threshold_checked;
    EXPECT_TRUE(rep.errors.empty()) << "seed " << seed << ": " << join(rep.errors);
  }
  EXPECT_GT(sync, 0u) << "the runs exercise the sync rule";
  EXPECT_GT(checked, 1000u);
}

// ---- periodic, centralized and continuous rules against their own truths ------------------------

/// Rates g(y~, mu~) and residuals C' y~ - d' computed here from dense data.
void rates(const etopt::Problem& p, const Eigen::VectorXd& y, const Eigen::VectorXd& mu, bool aug,
           Eigen::VectorXd& g, Eigen::VectorXd& res) {
  const Eigen::MatrixXd C(p.C());
  res = C * y - p.d();
  g.resize(p.n());
  for (Index i = 0; i < p.n(); ++i)
    g[i] = -p.grad(i, y[i]);
  if (aug) g -= C.transpose() * res;
  g -= C.transpose() * mu;
}

TEST(DriverPeriodic, BroadcastValuesFollowTheSampledDataRecurrence) {
  // y_{k+1} = y_k + T g(y_k, mu_k), mu_{k+1} = mu_k + T (C' y_k - d'), instants k T exactly.
  const auto r = etopt_test::random_instance(505);
  const auto problem = r.problem();
  const Index N = r.n + r.m;
  auto tp = Trigger<double>::automatic(TriggerRule::periodic, N, 0.05, 0.1);
  tp.period = 0.03;
  Driver<LinearPlant> d(problem, r.graph, Trigger<double>(tp, N), etopt_test::plain_agents(r.x0),
                        etopt_test::optimisation_only());
  Recorder rec;
  d.run(6.0, 0.0, rec);
  const auto inst = etopt_test::group_instants(rec.broadcasts);
  ASSERT_EQ(inst.size(), 201u);  // t = 0, 0.03, ..., 6.0
  Eigen::VectorXd y = r.x0, mu = Eigen::VectorXd::Zero(r.m), g, res;
  double max_dev = 0.0;
  for (std::size_t k = 0; k < inst.size(); ++k) {
    EXPECT_NEAR(inst[k].t, 0.03 * static_cast<double>(k), 1e-12);
    ASSERT_EQ(static_cast<Index>(inst[k].rounds[0].size()), N);
    for (Index a = 0; a < N; ++a) {
      const double v = a < r.n ? y[a] : mu[a - r.n];
      max_dev = std::max(max_dev, std::abs(inst[k].rounds[0][a].value - v));
      EXPECT_EQ(inst[k].rounds[0][a].cause,
                k == 0 ? BroadcastCause::init : BroadcastCause::periodic);
    }
    rates(problem, y, mu, true, g, res);
    y += tp.period * g;
    mu += tp.period * res;
  }
  EXPECT_LT(max_dev, 1e-10);
}

TEST(DriverCentralized, InstantsFollowTheClosedFormOfTheorem31) {
  // After a common broadcast at t every e is tau (g, r), so the rule fires at
  // tau = sqrt(h / A): A = (2 + M_hi)/kappa |g|^2 + 3/(2 kappa) |r|^2,
  // h = (1 - 2 kappa) |r|^2 + (M_lo - (5 + 3 M_hi) kappa / 2) |g|^2.
  const auto r = etopt_test::random_instance(606);
  const auto problem = r.problem();
  const Index N = r.n + r.m;
  const auto tp = Trigger<double>::automatic(TriggerRule::centralized, N, 0.05,
                                             etopt::admissible_kappa(r.M_lo(), r.M_hi()));
  const double tol = 1e-12;
  Driver<LinearPlant> d(problem, r.graph, Trigger<double>(tp, N), etopt_test::plain_agents(r.x0),
                        etopt_test::optimisation_only(tol));
  Recorder rec;
  d.run(5.0, 0.0, rec);
  const auto inst = etopt_test::group_instants(rec.broadcasts);
  ASSERT_GT(inst.size(), 20u);
  const double k = tp.kappa, Ml = r.M_lo(), Mh = r.M_hi();
  double max_dev = 0.0;
  for (std::size_t q = 0; q + 1 < inst.size(); ++q) {
    ASSERT_EQ(static_cast<Index>(inst[q].rounds[0].size()), N);
    Eigen::VectorXd y(r.n), mu(r.m), g, res;
    for (Index a = 0; a < N; ++a)
      (a < r.n ? y[a] : mu[a - r.n]) = inst[q].rounds[0][a].value;
    rates(problem, y, mu, true, g, res);
    const double A = (2 + Mh) / k * g.squaredNorm() + 1.5 / k * res.squaredNorm();
    const double h =
        (1 - 2 * k) * res.squaredNorm() + (Ml - (5 + 3 * Mh) * k / 2) * g.squaredNorm();
    ASSERT_GT(h, 0.0);
    max_dev = std::max(max_dev, std::abs(inst[q + 1].t - (inst[q].t + std::sqrt(h / A))));
    if (q > 0) {
      EXPECT_EQ(inst[q].rounds[0][0].cause, BroadcastCause::central);
    }
  }
  EXPECT_LE(max_dev, tol + 1e-14);
}

/// The augmented primal-dual flow of quadratic costs as one matrix on [y; mu; 1]: d/dt [y; mu]
/// = J [y; mu] + c with J = [[-H - C'^T C', -C'^T], [C', 0]], c = [-q + C'^T d'; -d']
/// (s f'(y) = H y + q), for the normalised C' of problem and the normalised right-hand side d.
Eigen::MatrixXd primal_dual_flow(const etopt_test::RandomInstance& r, const etopt::Problem& problem,
                                 const Eigen::VectorXd& d) {
  const Index n = r.n, m = r.m, N = n + m;
  const Eigen::MatrixXd C(problem.C());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(N + 1, N + 1);
  for (Index i = 0; i < n; ++i) {
    M(i, i) = -2 * r.a[i];
    M(i, N) = -r.b[i];
  }
  M.block(0, 0, n, n) -= C.transpose() * C;
  M.block(0, n, n, m) = -C.transpose();
  M.block(0, N, n, 1) += C.transpose() * d;
  M.block(n, 0, m, n) = C;
  M.block(n, N, m, 1) = -d;
  return M;
}

/// The continuous baseline on r, integrated at 1e-10 / 1e-12.
Driver<LinearPlant> continuous_driver(const etopt_test::RandomInstance& r,
                                      const etopt::Problem& problem) {
  DriverOptions opt = etopt_test::optimisation_only();
  opt.integrator.rel_tol = 1e-10;
  opt.integrator.abs_tol = 1e-12;
  const Index N = r.n + r.m;
  const auto tp = Trigger<double>::automatic(TriggerRule::continuous, N, 0.05, 0.1);
  return Driver<LinearPlant>(problem, r.graph, Trigger<double>(tp, N),
                             etopt_test::plain_agents(r.x0), opt);
}

TEST(DriverContinuous, FollowsTheMatrixExponentialOfThePrimalDualFlow) {
  // The flow's matrix exponential (primal_dual_flow) is the truth. Only init broadcasts are
  // logged.
  const auto r = etopt_test::random_instance(707);
  const auto problem = r.problem();
  const Index n = r.n, m = r.m, N = n + m;
  const Eigen::MatrixXd M = primal_dual_flow(r, problem, problem.d());
  auto d = continuous_driver(r, problem);
  Recorder rec;
  rec.keep_samples = true;
  d.run(8.0, 0.5, rec);
  for (const auto& b : rec.broadcasts)
    EXPECT_EQ(b.cause, BroadcastCause::init);
  EXPECT_EQ(static_cast<Index>(rec.broadcasts.size()), N);
  ASSERT_EQ(rec.sample_times.size(), 17u);
  Eigen::VectorXd z0(N + 1);
  z0 << r.x0, Eigen::VectorXd::Zero(m), 1.0;
  double max_dev = 0.0;
  for (std::size_t k = 0; k < rec.sample_times.size(); ++k) {
    const Eigen::VectorXd z = (M * rec.sample_times[k]).exp() * z0;
    for (Index i = 0; i < n; ++i) {
      max_dev = std::max(max_dev, std::abs(rec.samples[k][i].y - z[i]));
    }
    for (Index l = 0; l < m; ++l) {
      max_dev = std::max(max_dev, std::abs(rec.mus[k][l] - z[n + l]));
    }
  }
  EXPECT_LT(max_dev, 1e-7);
}

TEST(DriverContinuous, AScenarioChangeRestartsTheFlowFromTheIntegratedState) {
  // The flow of the test above with d'_0 scaled by 1.5 at t = 4: every agent and constraint
  // broadcasts its integrated state once then (cause scenario), and the state goes on as the
  // matrix exponential of the changed flow from there.
  const auto r = etopt_test::random_instance(707);
  const auto problem = r.problem();
  const Index n = r.n, m = r.m, N = n + m;
  Eigen::VectorXd changed = problem.d();
  changed[0] *= 1.5;
  const Eigen::MatrixXd before = primal_dual_flow(r, problem, problem.d()),
                        after = primal_dual_flow(r, problem, changed);
  auto d = continuous_driver(r, problem);
  d.schedule(etopt::ScenarioChange::rhs_scale(4.0, 0, 1.5));
  Recorder rec;
  rec.keep_samples = true;
  d.run(8.0, 0.5, rec);
  Eigen::VectorXd z0(N + 1);
  z0 << r.x0, Eigen::VectorXd::Zero(m), 1.0;
  const Eigen::VectorXd z4 = (before * 4.0).exp() * z0;
  ASSERT_EQ(static_cast<Index>(rec.broadcasts.size()), 2 * N);
  double max_dev = 0.0;
  for (Index k = 0; k < N; ++k) {
    const auto& b = rec.broadcasts[static_cast<std::size_t>(N + k)];
    EXPECT_EQ(rec.broadcasts[static_cast<std::size_t>(k)].cause, BroadcastCause::init);
    EXPECT_EQ(b.cause, BroadcastCause::scenario);
    EXPECT_EQ(b.t, 4.0);
    EXPECT_EQ(b.agent, k);
    max_dev = std::max(max_dev, std::abs(b.value - z4[k]));
  }
  ASSERT_EQ(rec.sample_times.size(), 17u);
  for (std::size_t k = 0; k < rec.sample_times.size(); ++k) {
    const double t = rec.sample_times[k];
    const Eigen::VectorXd z = t <= 4.0 ? Eigen::VectorXd((before * t).exp() * z0)
                                       : Eigen::VectorXd((after * (t - 4.0)).exp() * z4);
    for (Index i = 0; i < n; ++i)
      max_dev = std::max(max_dev, std::abs(rec.samples[k][i].y - z[i]));
    for (Index l = 0; l < m; ++l)
      max_dev = std::max(max_dev, std::abs(rec.mus[k][l] - z[n + l]));
  }
  EXPECT_LT(max_dev, 1e-7);
  // The change matters at this accuracy: the unchanged flow ends elsewhere.
  const Eigen::VectorXd unchanged = (before * 8.0).exp() * z0;
  double moved = 0.0;
  for (Index i = 0; i < n; ++i)
    moved = std::max(moved, std::abs(rec.samples.back()[i].y - unchanged[i]));
  EXPECT_GT(moved, 1e-3);
}

// ---- the 32-bit instant and round ids restart before they wrap -------------------------------

TEST(DriverIdRestart, RestartedIdsKeepEveryInstantExact) {
  // With the ids' limit lowered to 5 they restart every few instants and rounds (next_id()
  // clears the records' old ids); a stale mark taken for a current one would drop an agent
  // from a cascade or from the rescheduling. Every instant must still match the reference.
  const auto r = etopt_test::random_instance(101, mid_sized());
  const auto problem = r.problem();
  const Index N = r.n + r.m;
  const auto tp =
      etopt_test::heterogeneous(7, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.3, 0.9, 0.15);
  Driver<LinearPlant> driver(problem, r.graph, Trigger<double>(tp, N),
                             etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
  etopt::detail::DriverTestAccess<Driver<LinearPlant>>::set_id_limit(driver, 5);
  Recorder rec;
  driver.run(3.0, 0.0, rec);
  ASSERT_TRUE(etopt_test::log_invariant_errors(rec.broadcasts, N).empty())
      << join(etopt_test::log_invariant_errors(rec.broadcasts, N));
  etopt_test::Reference ref(problem, r.graph, tp, true, 1e-12);
  const auto rep = ref.replay(rec.broadcasts, 3.0);
  EXPECT_TRUE(rep.errors.empty()) << join(rep.errors);
  EXPECT_GE(rep.instants, 1000u) << "the ids restarted a few hundred times";
  EXPECT_GE(rep.max_round, 2) << "cascades: the round id restarted inside instants too";
}

// ---- the partitioned loop (DriverOptions::partition, threads >= 2) ---------------------------

/// A chain: n agents on a path, rows x_i + x_{i+1} = d_i, f_i(z) = a_i z^2 / 2 + b_i z with
/// drawn a_i, b_i, d_i and x_i(0), the decentralized rule with drawn gamma and r_min (W3's
/// shape: instants at few agents each, cascades through neighbours, far-apart instants within
/// event_tol now and then).
struct Chain {
  etopt::Problem problem;
  etopt::Graph graph;
  Eigen::VectorXd x0;
  Trigger<double>::Params tp;
};
Chain chain(Index n, std::uint64_t seed, bool uniform_gamma = false) {
  std::mt19937_64 rng(seed);
  std::vector<etopt::Cost> costs;
  std::vector<Eigen::Triplet<double>> terms;
  etopt::Graph graph(n);
  Eigen::VectorXd x0(n), d(n - 1);
  for (Index i = 0; i < n; ++i) {
    costs.push_back(etopt::Cost::quadratic(etopt_test::uniform(rng, 1.0, 3.0),
                                           etopt_test::uniform(rng, -1.0, 1.0)));
    x0[i] = etopt_test::uniform(rng, -1.0, 1.0);
    if (i + 1 < n) {
      terms.emplace_back(i, i, 1.0);
      terms.emplace_back(i, i + 1, 1.0);
      graph.add_edge(i, i + 1);
      d[i] = etopt_test::uniform(rng, 0.5, 1.5);
    }
  }
  etopt::SparseMatrix C(n - 1, n);
  C.setFromTriplets(terms.begin(), terms.end());
  etopt::Problem problem(std::move(costs), C, d);
  const Index N = problem.n() + problem.m();
  const double bound = etopt::admissible_gamma(problem.M_lo(), problem.M_hi());
  auto tp = uniform_gamma ? Trigger<double>::automatic(TriggerRule::decentralized, N, bound, 0.1)
                          : etopt_test::heterogeneous(seed + 1, N, bound, 0.2, 0.9, 0.5);
  return {std::move(problem), graph, x0, tp};
}

/// A Recorder that the partitioned loop may call on a worker (broadcasts_on_any_thread): it
/// notes on which threads its calls came and whether two ever overlapped.
struct AnyThreadRecorder : Recorder {
  static constexpr bool broadcasts_on_any_thread = true;
  struct Seen {
    std::atomic<int> inside{0};
    std::atomic<bool> overlapped{false};
    std::atomic<std::size_t> elsewhere{0};  ///< broadcasts on another thread than caller
    std::atomic<bool> sample_elsewhere{false};
  };
  std::thread::id caller = std::this_thread::get_id();
  std::unique_ptr<Seen> seen = std::make_unique<Seen>();
  void on_broadcast(const Broadcast& b) {
    if (seen->inside.fetch_add(1) != 0) seen->overlapped = true;
    if (std::this_thread::get_id() != caller) ++seen->elsewhere;
    Recorder::on_broadcast(b);
    seen->inside.fetch_sub(1);
  }
  void on_sample(double t, etopt::SampleView& view) {
    if (std::this_thread::get_id() != caller) seen->sample_elsewhere = true;
    Recorder::on_sample(t, view);
  }
};

template <class Rec = Recorder>
struct PartitionRun {
  Rec rec;
  etopt::PartitionStats stats;
  std::size_t kinks = 0;
};
template <class Rec = Recorder>
PartitionRun<Rec> partition_run(const Chain& c, int threads, DriverOptions opt, double t_end,
                                double output_dt, std::uint32_t id_limit = 0,
                                bool move_cut = false) {
  opt.threads = threads;
  opt.partition = DriverOptions::Partition::always;
  const Index N = c.problem.n() + c.problem.m();
  std::vector<etopt::Agent<LinearPlant>> agents;
  for (Index i = 0; i < c.problem.n(); ++i)
    agents.emplace_back("a" + std::to_string(i), LinearPlant(-1.0, 1.0, 0.1, 0.05),
                        etopt::LadrcObserver<double>(), c.x0[i]);
  Driver<LinearPlant> d(c.problem, c.graph, Trigger<double>(c.tp, N), std::move(agents), opt);
  if (id_limit > 0) etopt::detail::DriverTestAccess<Driver<LinearPlant>>::set_id_limit(d, id_limit);
  if (move_cut) etopt::detail::DriverTestAccess<Driver<LinearPlant>>::move_cut_every(d, 8);
  PartitionRun<Rec> r;
  r.rec.keep_samples = true;
  d.run(t_end, output_dt, r.rec);
  r.stats = d.partition_stats();
  r.kinks = d.kinks_total();
  return r;
}

/// Every broadcast (all fields) and every sample (all fields, every agent and multiplier) equal.
template <class RecA, class RecB>
void expect_identical(const PartitionRun<RecA>& ref, const PartitionRun<RecB>& other,
                      const std::string& what) {
  ASSERT_EQ(other.rec.broadcasts.size(), ref.rec.broadcasts.size()) << what;
  for (std::size_t k = 0; k < ref.rec.broadcasts.size(); ++k) {
    const auto &a = ref.rec.broadcasts[k], &b = other.rec.broadcasts[k];
    ASSERT_TRUE(a.t == b.t && a.agent == b.agent && a.is_virtual == b.is_virtual &&
                a.cause == b.cause && a.value == b.value && a.round == b.round)
        << what << ": broadcast " << k << " differs (t " << a.t << " / " << b.t << ", agent "
        << a.agent << " / " << b.agent << ")";
  }
  ASSERT_EQ(other.rec.samples.size(), ref.rec.samples.size()) << what;
  EXPECT_EQ(other.rec.sample_times, ref.rec.sample_times) << what;
  for (std::size_t k = 0; k < ref.rec.samples.size(); ++k) {
    for (std::size_t i = 0; i < ref.rec.samples[k].size(); ++i) {
      const auto &a = ref.rec.samples[k][i], &b = other.rec.samples[k][i];
      auto same = [](double u, double v) { return u == v || (std::isnan(u) && std::isnan(v)); };
      ASSERT_TRUE(same(a.x, b.x) && same(a.y, b.y) && same(a.y_tilde, b.y_tilde) &&
                  same(a.u, b.u) && same(a.e_hat, b.e_hat) && same(a.ebar_hat, b.ebar_hat))
          << what << ": sample " << k << ", agent " << i;
    }
    EXPECT_EQ(other.rec.mus[k], ref.rec.mus[k]) << what << ": sample " << k;
  }
  EXPECT_EQ(other.kinks, ref.kinks) << what;
}

// Two lanes side by side, rolled back where they met: the serial loop's broadcasts and samples
// bit for bit, on 2 and 3 threads, and with the ids restarting often. (Fewer agents than here
// meet the zone between the lanes too often for the loop to pay; it then leaves, below.)
TEST(Partition, SameBroadcastsAndSamplesAsTheSerialLoop) {
  const Chain c = chain(4000, 5);
  const auto opt = etopt_test::optimisation_only();
  const auto serial = partition_run(c, 1, opt, 0.6, 0.1);
  EXPECT_EQ(serial.stats.runs, 0u) << "one thread: the serial loop";
  ASSERT_GT(serial.rec.broadcasts.size(), 100000u);
  for (const auto& [threads, id_limit] :
       std::vector<std::pair<int, std::uint32_t>>{{2, 0}, {3, 0}, {2, 40}}) {
    const auto other = partition_run(c, threads, opt, 0.6, 0.1, id_limit);
    const std::string what =
        std::to_string(threads) + " threads, id limit " + std::to_string(id_limit);
    EXPECT_EQ(other.stats.runs, 1u) << what;
    EXPECT_GT(other.stats.phases, 10u) << what << ": at least one phase per sample interval";
    EXPECT_GT(other.stats.kept_instants, id_limit == 0 ? 1000u : 0u) << what;
    EXPECT_GT(other.stats.whole_instants, 0u) << what;
    expect_identical(serial, other, what);
  }
}

// The cut between the lanes moves where one lane is slower (balance_lanes()); here it moves
// every 8 phases, back and forth, with the plants off and on: the same broadcasts, samples and
// kinks as the serial loop.
TEST(Partition, MovingTheCutKeepsTheResults) {
  const Chain c = chain(4000, 5);
  for (bool physical : {false, true}) {
    const auto opt = physical ? DriverOptions{} : etopt_test::optimisation_only();
    const auto serial = partition_run(c, 1, opt, 0.3, 0.1);
    const auto moved = partition_run(c, 2, opt, 0.3, 0.1, 0, true);
    const std::string what = physical ? "plants on" : "plants off";
    EXPECT_GT(moved.stats.recuts, 2u) << what;
    EXPECT_EQ(moved.stats.runs, 1u) << what;
    EXPECT_GT(moved.stats.kept_instants, 1000u) << what;
    expect_identical(serial, moved, what);
    // (Without the test's hook it moves only after 256 phases, more than this run has.)
    EXPECT_LT(moved.stats.phases, 256u) << what;
  }
}

// An observer that lets its broadcasts come on any thread gets the same calls in the same
// order, never two at once, and its samples still on the calling thread.
TEST(Partition, AnObserverOnAnyThreadSeesTheSameCallsInOrder) {
  const Chain c = chain(4000, 5);
  const auto opt = etopt_test::optimisation_only();
  const auto serial = partition_run(c, 1, opt, 0.6, 0.1);
  const auto other = partition_run<AnyThreadRecorder>(c, 2, opt, 0.6, 0.1);
  EXPECT_EQ(other.stats.runs, 1u);
  EXPECT_GT(other.stats.kept_instants, 1000u);
  EXPECT_FALSE(other.rec.seen->overlapped.load());
  EXPECT_FALSE(other.rec.seen->sample_elsewhere.load());
  expect_identical(serial, other, "broadcasts on any thread");
  // (Which thread ends its lane first is the scheduler's: not asserted, only reported.)
  std::printf("broadcasts on a worker: %zu of %zu\n", other.rec.seen->elsewhere.load(),
              other.rec.broadcasts.size());
}

// Under one gamma for all agents every instant is every agent's, a border instant: no lane
// instant is kept, the whole queue runs them (in stretches that grow while phases keep
// nothing), with the same results.
TEST(Partition, UniformGammaRunsOnTheWholeQueue) {
  const Chain c = chain(300, 9, true);
  const auto opt = etopt_test::optimisation_only();
  const auto serial = partition_run(c, 1, opt, 2.0, 0.5);
  const auto other = partition_run(c, 2, opt, 2.0, 0.5);
  EXPECT_EQ(other.stats.kept_instants, 0u);
  EXPECT_GT(other.stats.whole_instants, other.stats.phases) << "stretches, not a phase each";
  expect_identical(serial, other, "uniform gamma");
}

// With the physical layer on, the plants of each lane go through their kinks on its thread:
// closed-form and odeint plants, every sample bit for bit, and the same kink count.
TEST(Partition, PlantsGiveTheSameSamples) {
  const Chain c = chain(300, 13);
  for (bool exact : {true, false}) {
    DriverOptions opt;
    opt.integrator.exact_linear = exact;
    opt.kink_budget = 500;  // many batches per lane
    const auto serial = partition_run(c, 1, opt, 1.5, 0.1);
    const auto other = partition_run(c, 2, opt, 1.5, 0.1);
    const std::string what = exact ? "closed form" : "odeint";
    EXPECT_GT(other.stats.kept_instants, 0u) << what;
    expect_identical(serial, other, what);
  }
}

struct Stop {};
/// Throws Stop at its budget's broadcast.
struct Stopping : Recorder {
  std::size_t budget = 0;
  void on_broadcast(const Broadcast& b) {
    Recorder::on_broadcast(b);
    if (broadcasts.size() == budget) throw Stop{};
  }
};
/// The same, on a worker where the phase's broadcasts reach it there.
struct StoppingAnywhere : Stopping {
  static constexpr bool broadcasts_on_any_thread = true;
};

// An observer that stops the run (etopt_sim's broadcast budget) sees the same broadcasts and
// samples as with the serial loop: the lanes' broadcasts reach it in the serial order, also
// where it throws on a worker.
TEST(Partition, AnObserverThatStopsTheRunSeesTheSameBroadcasts) {
  const Chain c = chain(300, 17);
  auto stopped_run = [&](auto& obs, int threads) {
    DriverOptions opt = etopt_test::optimisation_only();
    opt.threads = threads;
    opt.partition = DriverOptions::Partition::always;
    const Index N = c.problem.n() + c.problem.m();
    Driver<LinearPlant> d(c.problem, c.graph, Trigger<double>(c.tp, N),
                          etopt_test::plain_agents(c.x0), opt);
    obs.budget = 30011;
    EXPECT_THROW(d.run(5.0, 0.05, obs), Stop);
  };
  std::vector<Stopping> seen(2);
  for (int k = 0; k < 2; ++k)
    stopped_run(seen[k], k + 1);
  StoppingAnywhere anywhere;
  stopped_run(anywhere, 2);
  for (const Stopping* s : std::vector<const Stopping*>{&seen[1], &anywhere}) {
    ASSERT_EQ(s->broadcasts.size(), 30011u);
    EXPECT_EQ(s->sample_times, seen[0].sample_times);
    for (std::size_t k = 0; k < seen[0].broadcasts.size(); ++k)
      ASSERT_TRUE(seen[0].broadcasts[k].t == s->broadcasts[k].t &&
                  seen[0].broadcasts[k].agent == s->broadcasts[k].agent &&
                  seen[0].broadcasts[k].value == s->broadcasts[k].value)
          << "broadcast " << k;
  }
}

}  // namespace
