// Tests of etopt/driver.hpp: validation of the model (messages naming what is wrong), the
// warnings it reports, output sampling, timed changes (ALGORITHM.md 4.5) against the dense KKT
// optimum of the changed problem and hand-derived optima, and the measured limit of the paper's
// admissible gamma bound (the stability warning of ALGORITHM.md 4.1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "driver_util.hpp"
#include "etopt/driver.hpp"
#include "etopt/plant.hpp"
#include "test_util.hpp"

namespace {

using etopt::BroadcastCause;
using etopt::Driver;
using etopt::DriverOptions;
using etopt::Index;
using etopt::invalid_model;
using etopt::LinearPlant;
using etopt::ScenarioChange;
using etopt::Trigger;
using etopt::TriggerRule;
using etopt_test::contains;
using etopt_test::invalid_model_message;
using etopt_test::Recorder;

Trigger<double> auto_trigger(const etopt::Problem& p,
                             TriggerRule rule = TriggerRule::decentralized) {
  const Index N = p.n() + p.m();
  return Trigger<double>(
      Trigger<double>::automatic(rule, N, etopt::admissible_gamma(p.M_lo(), p.M_hi()),
                                 etopt::admissible_kappa(p.M_lo(), p.M_hi())),
      N);
}

const Eigen::Vector4d kZero = Eigen::Vector4d::Zero();

// ---- validation -------------------------------------------------------------------------------

TEST(DriverValidation, SizeConnectivityAndOptionErrors) {
  const auto p = etopt_test::example1_problem(0.04);
  const auto g = etopt_test::example1_graph();
  const auto agents = etopt_test::plain_agents(kZero);
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         Driver<LinearPlant>(p, g, auto_trigger(p),
                                             etopt_test::plain_agents(Eigen::Vector3d::Zero()));
                       }),
                       "expected n = 4"));
  EXPECT_TRUE(
      contains(invalid_model_message([&] {
                 Driver<LinearPlant>(p, etopt::Graph(4, {{0, 1}, {2, 3}}), auto_trigger(p), agents);
               }),
               "not connected"));
  DriverOptions bad;
  bad.event_tol = 0.0;
  EXPECT_TRUE(contains(
      invalid_model_message([&] { Driver<LinearPlant>(p, g, auto_trigger(p), agents, bad); }),
      "event_tol"));
  bad = DriverOptions{};
  bad.threads = 0;
  EXPECT_TRUE(contains(
      invalid_model_message([&] { Driver<LinearPlant>(p, g, auto_trigger(p), agents, bad); }),
      "threads"));
  // A trigger built for the wrong number of agents.
  const auto wrong =
      Trigger<double>(Trigger<double>::automatic(TriggerRule::decentralized, 5, 0.05, 0.1), 5);
  EXPECT_TRUE(contains(invalid_model_message([&] { Driver<LinearPlant>(p, g, wrong, agents); }),
                       "expected n + m = 8"));
  Driver<LinearPlant> d(p, g, auto_trigger(p), agents, etopt_test::optimisation_only());
  EXPECT_THROW(d.schedule(ScenarioChange::rhs_value(0.0, 0, 1.0)), invalid_model);
  EXPECT_THROW(d.schedule(ScenarioChange::rhs_value(NAN, 0, 1.0)), invalid_model);
  EXPECT_THROW(d.set_traced({4}), invalid_model);
  etopt::NullObserver quiet;
  d.run(1.0, 0.0, quiet);
  EXPECT_THROW(d.run(1.0, 0.0, quiet), invalid_model);  // t_end must exceed the current time
  EXPECT_TRUE(contains(invalid_model_message([&] { d.run(2.0, NAN, quiet); }), "output_dt = nan"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.run(2.0, 1e-300, quiet); }),
                       "more than 2^53 sample times"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.run(2.0, INFINITY, quiet); }),
                       "output_dt = inf: expected a finite number"));
  EXPECT_EQ(d.time(), 1.0) << "refused before anything ran";
  // From inside run() the driver's own readers, schedule() and run() refuse (time() is not the
  // instant being handled; the observer's view is).
  struct Meddler : etopt::NullObserver {
    Driver<LinearPlant>* d = nullptr;
    std::vector<std::string> said;
    void on_sample(double t, etopt::SampleView& v) {
      if (t == 0.0) return;
      for (auto f : std::vector<std::function<void()>>{
               [&] { d->sample(0, t); }, [&] { d->mu(0, t); },
               [&] { d->schedule(ScenarioChange::rhs_scale(t + 1.0, 0, 1.0)); },
               [&] { d->run(t + 1.0, 0.0, *this); }})
        said.push_back(invalid_model_message(f));
      EXPECT_EQ(v.agent(0).y, v.agent(0).y);  // the view works
    }
  } meddler;
  meddler.d = &d;
  d.run(1.5, 0.5, meddler);
  ASSERT_EQ(meddler.said.size(), 4u);
  for (const auto& w : {"sample()", "mu()", "schedule()", "run()"})
    EXPECT_TRUE(std::any_of(meddler.said.begin(), meddler.said.end(), [&](const std::string& m) {
      return contains(m, std::string("driver: ") + w + " inside run()");
    })) << w;
  EXPECT_EQ(d.time(), 1.5);
  d.schedule(ScenarioChange::rhs_scale(2.0, 0, 1.0));  // after the run: accepted again
}

TEST(DriverValidation, OptionsGraphSizeAndEmptyProblem) {
  const auto p = etopt_test::example1_problem(0.04);
  const auto g = etopt_test::example1_graph();
  const auto agents = etopt_test::plain_agents(kZero);
  auto message = [&](const DriverOptions& o) {
    return invalid_model_message([&] { Driver<LinearPlant>(p, g, auto_trigger(p), agents, o); });
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double tol : {-1.0, 0.0, nan}) {
    DriverOptions o;
    o.integrator.rel_tol = tol;
    EXPECT_TRUE(contains(message(o), "rel_tol")) << tol;
    o = DriverOptions{};
    o.integrator.abs_tol = tol;
    EXPECT_TRUE(contains(message(o), "abs_tol")) << tol;
  }
  DriverOptions o;
  o.integrator.max_dt = -1.0;
  EXPECT_TRUE(contains(message(o), "max_dt = -1 must be finite and >= 0"));
  o = DriverOptions{};
  o.integrator.state_bound = 0.0;
  EXPECT_TRUE(contains(message(o), "integrator: state_bound = 0"));
  for (const double b : {-1.0, nan}) {
    o = DriverOptions{};
    o.state_bound = b;
    EXPECT_TRUE(contains(message(o), "state_bound")) << b;
  }
  o = DriverOptions{};
  o.max_broadcast_rate = nan;
  EXPECT_TRUE(contains(message(o), "max_broadcast_rate = nan"));
  // A graph of the wrong size is named as such (not as a column count of C).
  EXPECT_TRUE(
      contains(invalid_model_message([&] {
                 Driver<LinearPlant>(p, etopt::Graph(3, {{0, 1}, {1, 2}}), auto_trigger(p), agents);
               }),
               "driver: graph has 3 nodes, expected n = 4"));
  // No agents at all: the problem says so.
  EXPECT_TRUE(contains(invalid_model_message([] {
                         etopt::Problem({}, etopt::SparseMatrix(0, 0), Eigen::VectorXd(0));
                       }),
                       "no agent"));
}

TEST(DriverValidation, StateIsReadAtTimeAndIndicesAreChecked) {
  const auto p = etopt_test::example1_problem(0.04);
  auto make = [&] {
    return Driver<LinearPlant>(p, etopt_test::example1_graph(), auto_trigger(p),
                               etopt_test::plain_agents(Eigen::Vector4d(0.1, 0.2, 0.3, 0.4)));
  };
  auto d = make(), fresh = make();
  etopt::NullObserver quiet;
  d.run(2.0, 0.0, quiet);
  // Before or after time(): the plants cannot be stepped back, and stepping one ahead would
  // change the rest of the run. Refused, with no side effect (the continued run is unchanged).
  for (const double t : {1.5, 3.0})
    EXPECT_TRUE(contains(invalid_model_message([&] { d.sample(0, t); }),
                         "expected the driver's time() = 2"))
        << t;
  EXPECT_TRUE(contains(invalid_model_message([&] { d.mu(0, 1.0); }), "time() = 2"));
  EXPECT_EQ(d.sample(0).x, d.sample(0, 2.0).x);
  d.run(4.0, 0.0, quiet);
  fresh.run(4.0, 0.0, quiet);
  for (Index i = 0; i < 4; ++i) {
    EXPECT_EQ(d.sample(i).x, fresh.sample(i).x);
    EXPECT_EQ(d.sample(i).y, fresh.sample(i).y);
  }
  // Indices: every accessor names itself and the range.
  EXPECT_TRUE(contains(invalid_model_message([&] { d.sample(7); }),
                       "driver: sample(7): index out of range [0, 4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.sample(-1); }), "sample(-1)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.broadcasts(99); }),
                       "broadcasts(99): index out of range [0, 8)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.min_interval(8); }), "min_interval(8)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.mu(5, 4.0); }), "mu(5)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.mu_tilde(4); }), "mu_tilde(4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.agent(4); }), "agent(4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.virtual_agent(4); }), "virtual_agent(4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.agent_active(4); }), "agent_active(4)"));
  EXPECT_TRUE(
      contains(invalid_model_message([&] { d.constraint_active(-2); }), "constraint_active(-2)"));
  EXPECT_TRUE(contains(invalid_model_message([&] { d.pending_kinks(4); }), "pending_kinks(4)"));
  EXPECT_EQ(d.broadcasts(7), fresh.broadcasts(7));  // the last valid index
}

TEST(DriverValidation, ScheduleRefusesWhatCouldNotBeAppliedAndTheDriverGoesOn) {
  const auto p = etopt_test::example1_problem(0.04);
  Driver<LinearPlant> d(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  EXPECT_TRUE(
      contains(invalid_model_message([&] { d.schedule(ScenarioChange::rhs_value(1.0, 4, 5.0)); }),
               "constraint index 4 out of range (m = 4)"));
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         d.schedule(
                             ScenarioChange::cost_change(1.0, -1, etopt::Cost::quadratic(1)));
                       }),
                       "agent index -1 out of range (n = 4)"));
  ScenarioChange no_cost = ScenarioChange::cost_change(1.0, 0, etopt::Cost::quadratic(1));
  no_cost.cost.reset();
  EXPECT_TRUE(contains(invalid_model_message([&] { d.schedule(no_cost); }), "without a cost"));
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         d.schedule(ScenarioChange::disconnect(1.0, {2, 9}));
                       }),
                       "agent index 9 out of range"));
  etopt::NullObserver quiet;
  d.run(5.0, 0.0, quiet);  // none of them was kept: the run goes on
  EXPECT_EQ(d.time(), 5.0);
  // A change in the past (or at the present instant) cannot be applied.
  EXPECT_TRUE(
      contains(invalid_model_message([&] { d.schedule(ScenarioChange::rhs_value(2.0, 0, 6.0)); }),
               "not after the driver's time 5"));
  EXPECT_THROW(d.schedule(ScenarioChange::rhs_value(5.0, 0, 1.0)), invalid_model);
  d.schedule(ScenarioChange::rhs_scale(6.0, 0, 1.0));  // after time(): accepted
  d.run(7.0, 0.0, quiet);
  EXPECT_EQ(d.time(), 7.0);
}

TEST(DriverValidation, IncompatibleConstraintsNameThePairAndTheWayOut) {
  // Without the edge x11 - x21 row task1 couples two non-neighbours.
  const auto p = etopt_test::example1_problem(0.04);
  const etopt::Graph g(4, {{0, 1}, {2, 3}, {1, 3}});
  const auto agents = etopt_test::plain_agents(kZero);
  const std::string msg = invalid_model_message(
      [&] { Driver<LinearPlant>(p, g, auto_trigger(p), agents, etopt_test::optimisation_only()); });
  EXPECT_TRUE(contains(msg, "task1")) << msg;
  EXPECT_TRUE(contains(msg, "x11")) << msg;
  EXPECT_TRUE(contains(msg, "x21")) << msg;
  EXPECT_TRUE(contains(msg, "lagrangian: regular")) << msg;
  // Allowed as a warning.
  DriverOptions lax = etopt_test::optimisation_only();
  lax.require_compatibility = false;
  Driver<LinearPlant> d(p, g, auto_trigger(p), agents, lax);
  Recorder rec;
  d.run(0.1, 0.0, rec);
  EXPECT_TRUE(rec.warned("compatibility"));
  // The regular Lagrangian needs no compatibility, and still converges (to 1e-4 by t = 60).
  DriverOptions reg = etopt_test::optimisation_only();
  reg.lagrangian = etopt::Lagrangian::regular;
  Driver<LinearPlant> r(p, g, auto_trigger(p), agents, reg);
  Recorder rr;
  r.run(60.0, 0.0, rr);
  EXPECT_FALSE(rr.warned("compatibility"));
  for (Index i = 0; i < 4; ++i)
    EXPECT_NEAR(r.sample(i, 60.0).y, etopt_test::example1_optimum()[i], 1e-4);
}

// ---- warnings ------------------------------------------------------------------------------

TEST(DriverWarnings, RankGammaAndKappaAboveTheirBoundsAreReported) {
  const auto p = etopt_test::example1_problem(0.04);
  const auto g = etopt_test::example1_graph();
  {
    Driver<LinearPlant> d(p, g, auto_trigger(p), etopt_test::plain_agents(kZero),
                          etopt_test::optimisation_only());
    Recorder rec;
    d.run(0.1, 0.0, rec);
    EXPECT_TRUE(rec.warned("rank 3")) << "Example 1 is rank-deficient";
    EXPECT_FALSE(rec.warned("gamma:"));
    EXPECT_FALSE(rec.warned("stability"));
    EXPECT_EQ(rec.warnings, d.warnings());
  }
  {
    auto tp = Trigger<double>::automatic(TriggerRule::decentralized, 8,
                                         etopt::admissible_gamma(p.M_lo(), p.M_hi()), 0.1);
    tp.gamma[5] = 1.5 * etopt::admissible_gamma(p.M_lo(), p.M_hi());
    Driver<LinearPlant> d(p, g, Trigger<double>(tp, 8), etopt_test::plain_agents(kZero),
                          etopt_test::optimisation_only());
    Recorder rec;
    d.run(0.1, 0.0, rec);
    EXPECT_TRUE(rec.warned("above the admissible bound")) << "gamma";
    EXPECT_TRUE(rec.warned("agent2")) << "names the largest (row agent2 = virtual agent 5)";
  }
  {
    auto tp = Trigger<double>::automatic(TriggerRule::centralized, 8, 0.05, 0.1);
    tp.kappa = 0.49;
    Driver<LinearPlant> d(p, g, Trigger<double>(tp, 8), etopt_test::plain_agents(kZero),
                          etopt_test::optimisation_only());
    EXPECT_TRUE(std::any_of(d.warnings().begin(), d.warnings().end(),
                            [](const std::string& w) { return contains(w, "kappa"); }));
  }
}

TEST(DriverWarnings, ThePapersGammaBoundIsNotSufficientForStiffCosts) {
  // Example 1 at cost_scale 1: M_lo = 10, M_hi = 40, the admissible bound of
  // [gamma_definition] is 0.0976 and gamma = 0.9 x bound = 0.0878 satisfies it, but
  // gamma (M_hi + 1) = 3.6 > 2: periodic sampling of the stiffest agent is unstable. The
  // driver warns before the run and stops with numerical_failure once y explodes.
  const auto p = etopt_test::example1_problem(1.0);
  Driver<LinearPlant> d(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  EXPECT_LT(d.trigger().gamma(0), d.gamma_bound());
  EXPECT_NEAR(d.gamma_bound(), std::sqrt(100.0 / (2.0 * 125.0 * 42.0)), 1e-12);
  Recorder rec;
  EXPECT_THROW(d.run(20.0, 0.0, rec), etopt::numerical_failure);
  EXPECT_TRUE(rec.warned("stability")) << "the stability warning must precede the failure";
  EXPECT_FALSE(rec.warned("gamma:")) << "gamma is within the paper's bound";
  // With cost_scale 0.04 (gamma (M_hi + 1) = 0.11) the same run converges.
  const auto q = etopt_test::example1_problem(0.04);
  Driver<LinearPlant> ok(q, etopt_test::example1_graph(), auto_trigger(q),
                         etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  Recorder rok;
  ok.run(20.0, 0.0, rok);
  EXPECT_FALSE(rok.warned("stability"));
  for (Index i = 0; i < 4; ++i)
    EXPECT_NEAR(ok.sample(i, 20.0).y, etopt_test::example1_optimum()[i], 1e-4);
}

// ---- rates for an Agent on its own -------------------------------------------------------------

TEST(ProblemRates, AreTheDriversRatesForItsBroadcastValues) {
  // After a run, every agent's and constraint's rate in force is g(y~, mu~) of the broadcast
  // values in force; Problem::primal_rates / dual_rates give the same from those values, and
  // agree with the formula written densely here (ALGORITHM.md 3).
  for (const bool augmented : {true, false}) {
    const auto r = etopt_test::random_instance(41);
    const Index N = r.n + r.m;
    const auto tp = etopt_test::heterogeneous(5, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
    DriverOptions o = etopt_test::optimisation_only();
    o.lagrangian = augmented ? etopt::Lagrangian::augmented : etopt::Lagrangian::regular;
    Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                          etopt_test::plain_agents(r.x0), o);
    etopt::NullObserver quiet;
    d.run(0.7, 0.0, quiet);
    Eigen::VectorXd yt(r.n), mt(r.m);
    for (Index i = 0; i < r.n; ++i)
      yt[i] = d.agent(i).tilde();
    for (Index l = 0; l < r.m; ++l)
      mt[l] = d.mu_tilde(l);
    const auto& p = d.problem();
    const Eigen::VectorXd g = p.primal_rates(yt, mt, augmented), h = p.dual_rates(yt);
    const Eigen::MatrixXd Cn(p.C());
    const Eigen::VectorXd res = Cn * yt - p.d();
    for (Index i = 0; i < r.n; ++i) {
      double dense = -2.0 * r.a[static_cast<std::size_t>(i)] * yt[i] -
                     r.b[static_cast<std::size_t>(i)] - Cn.col(i).dot(mt);
      if (augmented) dense -= Cn.col(i).dot(res);
      EXPECT_NEAR(g[i], d.agent(i).rate(), 1e-12 * (1.0 + std::abs(g[i]))) << i;
      EXPECT_NEAR(g[i], dense, 1e-12 * (1.0 + std::abs(dense))) << i;
    }
    for (Index l = 0; l < r.m; ++l) {
      EXPECT_NEAR(h[l], d.virtual_agent(l).rate(), 1e-12 * (1.0 + std::abs(h[l]))) << l;
      EXPECT_NEAR(h[l], res[l], 1e-15) << l;
    }
  }
  const auto p = etopt_test::example1_problem();
  EXPECT_TRUE(contains(invalid_model_message([&] {
                         p.primal_rates(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(4));
                       }),
                       "expected n = 4 and m = 4"));
}

// ---- sampling, continuation, Zeno ---------------------------------------------------------

TEST(DriverSampling, SamplesOnTheGridIncludingTEndAndShowTheLastBroadcast) {
  const auto r = etopt_test::random_instance(21);
  const Index N = r.n + r.m;
  const auto tp = etopt_test::heterogeneous(2, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
  Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                        etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
  Recorder rec;
  rec.keep_samples = true;
  d.run(1.05, 0.1, rec);
  ASSERT_EQ(rec.sample_times.size(), 12u);  // 0, 0.1, ..., 1.0, 1.05
  EXPECT_EQ(rec.sample_times.back(), 1.05);
  for (std::size_t k = 0; k + 1 < rec.sample_times.size(); ++k)
    EXPECT_NEAR(rec.sample_times[k], 0.1 * static_cast<double>(k), 1e-12);
  // y~ in a sample is the value of the agent's latest broadcast at or before the sample time,
  // and y moves on the straight line from it with the rate in force.
  for (std::size_t k = 0; k < rec.sample_times.size(); ++k) {
    const double t = rec.sample_times[k];
    for (Index i = 0; i < r.n; ++i) {
      double last = std::numeric_limits<double>::quiet_NaN();
      for (const auto& b : rec.broadcasts)
        if (b.agent == i && b.t <= t) last = b.value;
      EXPECT_EQ(rec.samples[k][i].y_tilde, last) << "t = " << t << " agent " << i;
      EXPECT_EQ(rec.samples[k][i].x, rec.samples[k][i].y) << "optimisation layer only";
    }
  }
  // y and mu in a sample against their flow integrated from the broadcast log alone: between
  // two instants every y~ and mu~ is constant, so dy_i/dt = g_i(y~, mu~) and dmu_l/dt =
  // C'_l y~ - d'_l are too ([decentral.dynamic], with the normalised C', d'); an agent's
  // broadcast value restarts its own integral.
  const auto prob = r.problem();
  const Eigen::MatrixXd Cn(prob.C());
  const Eigen::VectorXd& dn = prob.d();
  for (std::size_t k = 0; k < rec.sample_times.size(); ++k) {
    const double t = rec.sample_times[k];
    Eigen::VectorXd tilde = Eigen::VectorXd::Zero(N), state = Eigen::VectorXd::Zero(N);
    double t_prev = 0.0;
    auto flow = [&](double until) {
      const Eigen::VectorXd y = tilde.head(r.n), mu = tilde.tail(r.m);
      const Eigen::VectorXd residual = Cn * y - dn;
      const Eigen::VectorXd rows = Cn.transpose() * (residual + mu);
      for (Index i = 0; i < r.n; ++i)
        state[i] += (until - t_prev) * (-prob.grad(i, y[i]) - rows[i]);
      state.tail(r.m) += (until - t_prev) * residual;
      t_prev = until;
    };
    for (const auto& b : rec.broadcasts) {
      if (b.t > t) break;
      flow(b.t);
      tilde[b.agent] = b.value;
      state[b.agent] = b.value;
    }
    flow(t);
    for (Index i = 0; i < r.n; ++i)
      EXPECT_NEAR(rec.samples[k][i].y, state[i], 1e-12 * (1.0 + std::abs(state[i])))
          << "t = " << t << " agent " << i;
    for (Index l = 0; l < r.m; ++l)
      EXPECT_NEAR(rec.mus[k][static_cast<std::size_t>(l)], state[r.n + l],
                  1e-12 * (1.0 + std::abs(state[r.n + l])))
          << "t = " << t << " constraint " << l;
  }
  // Continuing a run gives the same broadcasts as one long run.
  d.run(3.0, 0.0, rec);
  Driver<LinearPlant> once(r.problem(), r.graph, Trigger<double>(tp, N),
                           etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
  Recorder ro;
  once.run(3.0, 0.0, ro);
  ASSERT_EQ(ro.broadcasts.size(), rec.broadcasts.size());
  for (std::size_t k = 0; k < ro.broadcasts.size(); ++k) {
    EXPECT_EQ(ro.broadcasts[k].t, rec.broadcasts[k].t);
    EXPECT_EQ(ro.broadcasts[k].agent, rec.broadcasts[k].agent);
    EXPECT_EQ(ro.broadcasts[k].value, rec.broadcasts[k].value);
  }
  // Counters agree with the log: broadcasts per agent, and the minimum inter-broadcast time.
  std::vector<std::size_t> count(static_cast<std::size_t>(N), 0);
  std::vector<double> last(static_cast<std::size_t>(N), -1.0),
      min_gap(static_cast<std::size_t>(N), std::numeric_limits<double>::infinity());
  for (const auto& b : ro.broadcasts) {
    const auto a = static_cast<std::size_t>(b.agent);
    if (last[a] >= 0) min_gap[a] = std::min(min_gap[a], b.t - last[a]);
    last[a] = b.t;
    ++count[a];
  }
  std::size_t total = 0;
  for (Index a = 0; a < N; ++a) {
    EXPECT_EQ(once.broadcasts(a), count[static_cast<std::size_t>(a)]);
    EXPECT_EQ(once.min_interval(a), min_gap[static_cast<std::size_t>(a)]);
    EXPECT_GT(once.min_interval(a), 0.0) << "no Zeno behaviour";
    total += count[static_cast<std::size_t>(a)];
  }
  EXPECT_EQ(once.broadcasts_total(), total);
}

TEST(DriverSampling, PeriodicInstantsAndSamplesMeetAtTheSameDecimalTimes) {
  // Period 0.1 and output_dt 0.01: instant k at the double nearest k / 10, sample j at the
  // double nearest j / 100 (detail/grid.hpp), so every instant is a sample time, shows its new
  // value there, and 0.3 is 0.3 (3 x 0.1 would be 0.30000000000000004).
  const auto p = etopt_test::example1_problem(0.04);
  auto tp = Trigger<double>::automatic(TriggerRule::periodic, 8,
                                       etopt::admissible_gamma(p.M_lo(), p.M_hi()), 0.1);
  tp.period = 0.1;
  Driver<LinearPlant> d(p, etopt_test::example1_graph(), Trigger<double>(tp, 8),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  Recorder rec;
  rec.keep_samples = true;
  d.run(1.0, 0.01, rec);
  ASSERT_EQ(rec.sample_times.size(), 101u);
  EXPECT_EQ(rec.sample_times[30], 0.3);
  EXPECT_EQ(rec.sample_times[35], 0.35);
  std::size_t instants = 0;
  for (const auto& b : rec.broadcasts) {
    if (b.agent != 0 || b.cause != BroadcastCause::periodic) continue;
    ++instants;
    const auto at = std::find(rec.sample_times.begin(), rec.sample_times.end(), b.t);
    ASSERT_NE(at, rec.sample_times.end()) << "instant " << b.t << " is no sample time";
    const auto k = static_cast<std::size_t>(at - rec.sample_times.begin());
    EXPECT_EQ(b.t, static_cast<double>(k / 10) / 10.0) << "the double nearest k / 10";
    EXPECT_EQ(rec.samples[k][0].y_tilde, b.value) << "t = " << b.t;
  }
  EXPECT_EQ(instants, 10u);
}

TEST(DriverSampling, AContinuedRunKeepsInstantsBeyondTheFirstHorizon) {
  // Mixed rule with a large c_abs: tau = gamma + c / |g| is ~4 s, beyond the first run's
  // horizon (0.1 s). Continuing to t = 20 must give the broadcasts of one run to 20.
  const auto p = etopt_test::example1_problem(0.04);
  auto tp = Trigger<double>::automatic(TriggerRule::mixed, 8,
                                       etopt::admissible_gamma(p.M_lo(), p.M_hi()), 0.1);
  tp.threshold = 2.0;
  auto make = [&] {
    return Driver<LinearPlant>(p, etopt_test::example1_graph(), Trigger<double>(tp, 8),
                               etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  };
  auto once = make(), twice = make();
  Recorder r1, r2;
  once.run(20.0, 0.0, r1);
  twice.run(0.1, 0.0, r2);
  twice.run(20.0, 0.0, r2);
  ASSERT_GT(r1.broadcasts.size(), 8u);
  EXPECT_GT(r1.broadcasts[8].t, 1.1) << "the first instant is beyond the first horizon + 1";
  ASSERT_EQ(r2.broadcasts.size(), r1.broadcasts.size());
  for (std::size_t k = 0; k < r1.broadcasts.size(); ++k) {
    EXPECT_EQ(r2.broadcasts[k].t, r1.broadcasts[k].t);
    EXPECT_EQ(r2.broadcasts[k].agent, r1.broadcasts[k].agent);
  }
}

// ---- timed changes ----------------------------------------------------------------------------

TEST(DriverScenario, RhsAndCostChangesConvergeToTheChangedOptimum) {
  const auto r = etopt_test::random_instance(31);
  const Index N = r.n + r.m;
  const double t1 = 1.0, t2 = 2.0, t_end = 2.0 + 30.0 / r.rate;
  const auto tp = etopt_test::heterogeneous(4, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()));
  Driver<LinearPlant> d(r.problem(), r.graph, Trigger<double>(tp, N),
                        etopt_test::plain_agents(r.x0), etopt_test::optimisation_only());
  d.schedule(ScenarioChange::rhs_scale(t1, 0, 1.5));
  // f_1 = 0.9 z^2 - 0.4 z: curvature 1.8 stays inside [M_lo, M_hi] of [0.5, 2].
  d.schedule(ScenarioChange::cost_change(t2, 1, etopt::Cost::quadratic(0.9, -0.4)));
  struct Obs : Recorder {
    std::vector<double> at;
    std::vector<double> y0_before;
    void on_scenario(double t, etopt::SampleView& v, const ScenarioChange&) {
      at.push_back(t);
      y0_before.push_back(v.agent(0).y);
    }
  } rec;
  d.run(t_end, 0.0, rec);
  EXPECT_EQ(rec.at, (std::vector<double>{t1, t2}));
  Eigen::VectorXd d2 = r.d;
  d2[0] *= 1.5;
  auto a2 = r.a, b2 = r.b;
  a2[1] = 0.9, b2[1] = -0.4;
  const Eigen::VectorXd truth = etopt_test::dense_kkt(a2, b2, r.C, d2);
  EXPECT_LT((d.optimum().x - truth).lpNorm<Eigen::Infinity>(), 1e-10);
  double err = 0.0;
  for (Index i = 0; i < r.n; ++i)
    err = std::max(err, std::abs(d.sample(i, t_end).y - truth[i]));
  EXPECT_LT(err, 1e-6);
  // Every agent broadcast once at each change, cause scenario, and the value it sent is the
  // state the observer saw just before.
  for (double t : {t1, t2}) {
    std::size_t k = 0;
    for (const auto& b : rec.broadcasts)
      if (b.t == t) {
        ++k;
        EXPECT_EQ(b.cause, BroadcastCause::scenario);
        if (b.agent == 0) {
          EXPECT_EQ(b.value, rec.y0_before[t == t1 ? 0 : 1]);
        }
      }
    EXPECT_EQ(static_cast<Index>(k), N) << "t = " << t;
  }
}

TEST(DriverScenario, AStifferCostWarnsThatGammaIsAboveTheNewBoundAndKeepsIt) {
  // Example 1 at cost_scale 0.04: f'' = 0.4, 1.2, 1.6, 0.8, so M_lo = 0.4, M_hi = 1.6, bound 1/21
  // and gamma auto 0.9 / 21. x22's new cost 50 z^2 has f'' = 100 x 0.04 = 4 = M_hi (M_lo stays
  // x11's 0.4), so the bound falls to sqrt(0.16 / (2 (5 + 12) (4 + 2))) = 0.4 / sqrt(204) =
  // 0.028006, below every gamma.
  const auto p = etopt_test::example1_problem(0.04);
  const double new_bound = 0.4 / std::sqrt(204.0), gamma = 0.9 / 21.0;
  for (const double a : {50.0, 20.0}) {  // 20 z^2: f'' = 1.6 = M_hi, the bound stays 1/21
    Driver<LinearPlant> d(p, etopt_test::example1_graph(), auto_trigger(p),
                          etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
    auto change = ScenarioChange::cost_change(1.0, 3, etopt::Cost::quadratic(a));
    change.label = "stiffer x22";
    d.schedule(change);
    Recorder rec;
    d.run(3.0, 0.0, rec);
    std::size_t warned = 0;
    std::string all;
    for (const auto& w : rec.warnings) {
      warned += contains(w, "the new cost of x22 lowers the admissible gamma bound");
      all += w + "\n";
    }
    if (a == 20.0) {
      EXPECT_EQ(warned, 0u) << all;
      continue;
    }
    ASSERT_EQ(warned, 1u) << all;
    std::string w;
    for (const auto& x : rec.warnings)
      if (contains(x, "lowers the admissible")) w = x;
    EXPECT_EQ(w.rfind("stiffer x22: the new cost of x22", 0), 0u) << w;
    std::ostringstream b, g;
    b.precision(6), g.precision(6);
    b << new_bound, g << gamma;
    EXPECT_TRUE(contains(w, b.str().substr(0, 6))) << w << " (bound " << b.str() << ")";
    EXPECT_TRUE(contains(w, "gamma is kept")) << w;
    EXPECT_TRUE(contains(w, g.str().substr(0, 6))) << w << " (gamma " << g.str() << ")";
    // Kept: with one gamma for all, every agent broadcasts at the change (cause scenario) and
    // then all together gamma later (ALGORITHM.md 4.1: periodic sampling with period gamma).
    double next = -1.0;
    for (const auto& x : rec.broadcasts)
      if (x.t > 1.0) {
        next = x.t;
        break;
      }
    EXPECT_NEAR(next, 1.0 + gamma, 1e-9);
  }
}

TEST(DriverScenario, SimultaneousChangesAreOneInstantAndChecked) {
  // Example 1: rows agent1 and task1 both to 1.2 keeps C x = d consistent (both pairs of rows
  // sum to 2.2); the optimum of 5 x11^2 + ... then follows from the dense KKT solve.
  const auto p = etopt_test::example1_problem(0.04);
  Driver<LinearPlant> d(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  d.schedule(ScenarioChange::rhs_value(1.0, 0, 1.2));
  d.schedule(ScenarioChange::rhs_value(1.0, 2, 1.2));
  Recorder rec;
  d.run(31.0, 0.0, rec);
  std::size_t at_change = 0;
  for (const auto& b : rec.broadcasts)
    at_change += b.t == 1.0;
  EXPECT_EQ(at_change, 8u) << "one instant: every agent and constraint once";
  const auto& a = etopt_test::example1_cost_a();
  const Eigen::VectorXd truth =
      etopt_test::dense_kkt(a, {0, 0, 0, 0}, Eigen::MatrixXd(etopt_test::example1_C()),
                            Eigen::Vector4d(1.2, 1.0, 1.2, 1.0));
  for (Index i = 0; i < 4; ++i)
    EXPECT_NEAR(d.sample(i, 31.0).y, truth[i], 1e-5);
  // One change alone makes C x = d inconsistent: an error naming the scenario instant.
  Driver<LinearPlant> e(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  e.schedule(ScenarioChange::rhs_value(1.0, 0, 1.2));
  Recorder re;
  const std::string msg = invalid_model_message([&] { e.run(2.0, 0.0, re); });
  // Named by the change (its default label), then what is wrong.
  EXPECT_EQ(msg.rfind("scenario change at t = 1: constraints are inconsistent", 0), 0u) << msg;
  // Two changes at one instant: both labels, in schedule order.
  Driver<LinearPlant> f(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  auto first = ScenarioChange::rhs_value(1.0, 0, 1.2);
  first.label = "entry A";
  auto second = ScenarioChange::rhs_scale(1.0, 1, 1.0);
  second.label = "entry B";
  f.schedule(first);
  f.schedule(second);
  Recorder rf;
  const std::string both = invalid_model_message([&] { f.run(2.0, 0.0, rf); });
  EXPECT_EQ(both.rfind("the scenario changes at t = 1 (entry A, entry B): constraints are "
                       "inconsistent",
                       0),
            0u)
      << both;
}

TEST(DriverScenario, DisconnectFreezesTheAgentAndTheOthersReachTheReducedOptimum) {
  // Example 1 without x22: x11 + x12 = 1, x21 = 1, x11 + x21 = 1, x12 = 1 -> (0, 1, 1). The
  // reduced flow's slowest mode decays at 0.15 / s (its linearisation), hence t_end = 100.
  const auto p = etopt_test::example1_problem(0.04);
  Driver<LinearPlant> d(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  d.schedule(ScenarioChange::disconnect(2.0, {3}));
  Recorder rec;
  rec.keep_samples = true;
  d.run(100.0, 1.0, rec);
  EXPECT_FALSE(d.agent_active(3));
  const double frozen = rec.samples[2][3].y;  // t = 2
  for (std::size_t k = 2; k < rec.samples.size(); ++k)
    EXPECT_EQ(rec.samples[k][3].y, frozen);
  for (const auto& b : rec.broadcasts) {
    if (b.t > 2.0) {
      EXPECT_NE(b.agent, 3) << "a disconnected agent does not broadcast";
    }
  }
  EXPECT_NEAR(d.sample(0, 100.0).y, 0.0, 1e-5);
  EXPECT_NEAR(d.sample(1, 100.0).y, 1.0, 1e-5);
  EXPECT_NEAR(d.sample(2, 100.0).y, 1.0, 1e-5);
  EXPECT_EQ(d.optimum().x[3], frozen);
  // Removing x11 and x22 leaves x12 and x21 without an edge.
  Driver<LinearPlant> e(p, etopt_test::example1_graph(), auto_trigger(p),
                        etopt_test::plain_agents(kZero), etopt_test::optimisation_only());
  auto change = ScenarioChange::disconnect(1.0, {0, 3});
  change.label = "the big outage";
  e.schedule(change);
  Recorder re;
  const std::string msg = invalid_model_message([&] { e.run(2.0, 0.0, re); });
  EXPECT_TRUE(contains(msg, "the big outage")) << msg;
  EXPECT_TRUE(contains(msg, "disconnected")) << msg;
}

TEST(DriverScenario, ADisconnectionThatMakesTheRowsInconsistentKeepsTheirNames) {
  // x1 + x2 = 1 and x1 + x2 + x3 = 2: without x3 the rows contradict each other.
  std::vector<etopt::Cost> costs(3, etopt::Cost::quadratic(1.0));
  etopt::SparseMatrix C(2, 3);
  C.insert(0, 0) = 1, C.insert(0, 1) = 1;
  C.insert(1, 0) = 1, C.insert(1, 1) = 1, C.insert(1, 2) = 1;
  const etopt::Problem p(costs, C, Eigen::Vector2d(1.0, 2.0), {}, {"x1", "x2", "x3"},
                         {"pair", "all"});
  Driver<LinearPlant> d(p, etopt::Graph(3, {{0, 1}, {1, 2}, {0, 2}}), auto_trigger(p),
                        etopt_test::plain_agents(Eigen::Vector3d::Zero()),
                        etopt_test::optimisation_only());
  auto change = ScenarioChange::disconnect(1.0, {2});
  change.label = "x3 leaves";
  d.schedule(change);
  etopt::NullObserver quiet;
  try {
    d.run(2.0, 0.0, quiet);
    ADD_FAILURE() << "no exception";
  } catch (const etopt::inconsistent_constraints& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("x3 leaves: constraints are inconsistent: constraint ", 0), 0u) << what;
    auto rows = e.rows();
    std::sort(rows.begin(), rows.end());
    EXPECT_EQ(rows, (std::vector<std::ptrdiff_t>{0, 1}));
  }
}

}  // namespace
