// Tests of etopt/agent.hpp (and the plant models of etopt/plant.hpp it drives): the
// optimisation-layer line, and the physical layer's dense-output stepping against independent
// solutions of the same closed loop - the matrix exponential of the linear closed loop
// (LinearPlant, including kinks of g), and a fixed-step RK4 of the nonlinear closed loop
// (FunctionPlant p(x) = -x - 0.5 sin x). Non-finite states are reported with agent and time.
#include "etopt/agent.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "etopt/plant.hpp"

namespace {

using etopt::Agent;
using etopt::FunctionPlant;
using etopt::IntegratorSettings;
using etopt::LadrcObserver;
using etopt::LinearPlant;
using Obs = LadrcObserver<double>;

Obs ladrc(double eps, double k1 = 2.0, double k2 = 1.0, double alpha = -5.0) {
  Obs::Params p;
  p.eps = eps, p.k1 = k1, p.k2 = k2, p.alpha = alpha;
  return Obs(p);
}

IntegratorSettings tight() {
  IntegratorSettings s;
  s.rel_tol = 1e-11;
  s.abs_tol = 1e-13;
  return s;
}

/// The closed loop of [dynamic] + [e_definition] + [controller] for p(x) = a x, written out by
/// hand on z = [x, e^, ebar^, y, 1] (the last entry carries the constant g):
///   u = ((alpha - a) e^ - ebar^) / b
///   x'    = (a + da) x + (b + db) u
///   e^'   = alpha e^ + (k1/eps)(x - y - e^)      (ebar^ + a e^ + b u cancel to alpha e^)
///   ebar^' = (k2/eps^2)(x - y - e^)
///   y'    = g
Eigen::Matrix<double, 5, 5> closed_loop(double a, double b, double da, double db, double eps,
                                        double k1, double k2, double alpha, double g) {
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  const double bt = b + db;
  M(0, 0) = a + da;
  M(0, 1) = bt * (alpha - a) / b;
  M(0, 2) = -bt / b;
  M(1, 0) = k1 / eps;
  M(1, 1) = alpha - k1 / eps;
  M(1, 3) = -k1 / eps;
  M(2, 0) = k2 / (eps * eps);
  M(2, 1) = -k2 / (eps * eps);
  M(2, 3) = -k2 / (eps * eps);
  M(3, 4) = g;
  return M;
}

// The memory target of issue 5 (<= 2 KiB per agent at 1e5 agents with odeint plants, the
// stepper on the heap) had ~50 B to spare with a 384-byte agent: one more member that pushes
// the agent to seven cache lines costs 64 B per agent. bench/README.md measures the total.
static_assert(sizeof(Agent<LinearPlant, Obs>) <= 384,
              "Agent<LinearPlant> grew beyond six cache lines (see bench/README.md, peak RSS)");

TEST(Agent, StartsAsAlgorithmOneSaysAndKeepsTheBroadcastLine) {
  Agent<LinearPlant> a("x11", LinearPlant(-2.0, 2.0), ladrc(0.01), 0.4);
  EXPECT_EQ(a.name(), "x11");
  EXPECT_EQ(a.y(0.0), 0.4);
  EXPECT_EQ(a.tilde(), 0.4);
  EXPECT_EQ(a.state()[0], 0.4);  // x(0)
  EXPECT_EQ(a.state()[1], 0.0);  // e^(0)
  EXPECT_EQ(a.state()[2], 0.0);  // ebar^(0)
  EXPECT_EQ(a.state()[3], 0.4);  // y(0) = x(0)
  EXPECT_FALSE(a.physical());
  a.set_rate(0.0, -1.5);
  EXPECT_DOUBLE_EQ(a.y(0.2), 0.1);
  EXPECT_DOUBLE_EQ(a.error(0.2), -0.3);
  EXPECT_DOUBLE_EQ(a.broadcast(0.2), 0.1);
  EXPECT_EQ(a.error(0.2), 0.0);
  EXPECT_EQ(a.last_broadcast(), 0.2);
  EXPECT_EQ(a.broadcasts(), 1u);
  EXPECT_EQ(a.rate(), -1.5);
  // A kink before the line's last change (the broadcast at 0.2) is refused, and changes nothing.
  EXPECT_THROW(a.set_rate(0.1, 2.0), etopt::invalid_model);
  EXPECT_EQ(a.rate(), -1.5);
  EXPECT_DOUBLE_EQ(a.y(0.3), 0.1 - 0.15);
  // Without the physical layer the "plant" is the line itself.
  const auto& s = a.advance_to(1.0);
  EXPECT_DOUBLE_EQ(s[0], a.y(1.0));
  EXPECT_DOUBLE_EQ(s[3], a.y(1.0));
  a.reset_line(1.0, 3.0);
  EXPECT_EQ(a.y(2.0), 3.0);
  EXPECT_THROW(Agent<LinearPlant>("bad", LinearPlant(-1, 1), ladrc(0.01), NAN),
               etopt::invalid_model);
}

class AgentLinear : public ::testing::TestWithParam<bool> {};

TEST_P(AgentLinear, ClosedLoopMatchesTheMatrixExponentialAcrossKinks) {
  // GetParam(): exact_linear (closed-form propagation) or the general odeint path.
  const double a = -3.0, b = 3.0, da = 0.9, db = -0.4, eps = 0.02, k1 = 2, k2 = 1, alpha = -5;
  Agent<LinearPlant> agent("x12", LinearPlant(a, b, da, db), ladrc(eps, k1, k2, alpha), 0.5);
  IntegratorSettings settings = tight();
  settings.exact_linear = GetParam();
  agent.enable_physical(settings, 0.0);
  EXPECT_TRUE(agent.physical());
  EXPECT_EQ(agent.exact(), GetParam());
  // g = 0.8 on [0, 0.3), -1.2 on [0.3, 0.55), 0.05 after.
  const std::vector<std::pair<double, double>> kinks{{0.0, 0.8}, {0.3, -1.2}, {0.55, 0.05}};
  agent.set_rate(0.0, 0.8);
  Eigen::Matrix<double, 5, 1> z;
  z << 0.5, 0.0, 0.0, 0.5, 1.0;
  double t_seg = 0.0, g = 0.8;
  std::size_t next_kink = 1;
  double max_err = 0.0;
  for (double t = 0.01; t <= 1.5 + 1e-12; t += 0.01) {
    if (next_kink < kinks.size() && t >= kinks[next_kink].first - 1e-12) {
      const double tk = kinks[next_kink].first;
      z = (closed_loop(a, b, da, db, eps, k1, k2, alpha, g) * (tk - t_seg)).exp() * z;
      t_seg = tk;
      g = kinks[next_kink].second;
      agent.set_rate(tk, g);
      ++next_kink;
    }
    const Eigen::Matrix<double, 5, 1> zt =
        (closed_loop(a, b, da, db, eps, k1, k2, alpha, g) * (t - t_seg)).exp() * z;
    const auto s = agent.advance_to(t);
    for (int k = 0; k < 4; ++k)
      max_err = std::max(max_err, std::abs(s[k] - zt[k]) / (1 + std::abs(zt[k])));
    ASSERT_NEAR(s[3], agent.y(t), 1e-15);
  }
  EXPECT_LT(max_err, GetParam() ? 1e-12 : 1e-8);
  // The plant tracks the ramp y with an O(eps) lag (the lumped disturbance contains p(y),
  // itself a ramp, which a single extended state follows with a constant error).
  const auto s = agent.advance_to(1.5);
  EXPECT_LT(std::abs(s[0] - s[3]), eps);
  EXPECT_GT(agent.steps(), 0u);
  if (GetParam())
    EXPECT_EQ(agent.rhs_evaluations(), 0u);
  else
    EXPECT_GT(agent.rhs_evaluations(), agent.steps());
}

INSTANTIATE_TEST_SUITE_P(Paths, AgentLinear, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "exact" : "odeint"; });

TEST(Agent, ManyKinksOnTheOdeintPathStayExactAndRestartWithoutRejections) {
  // 200 kinks of g every 0.0137 (W2's interval), g = 0.3 sin(0.1 k) (consecutive kinks alike,
  // as in W2's dispatch), on the odeint path against the matrix exponential of the closed
  // loop. The stepper restarts at each kink with the step the law proposed after the previous
  // kink's first step; the interval's last step size, used before, was rejected once per kink
  // (the kink excites the observer error at the time scale eps). Counted from the right-hand
  // side evaluations: every try of dopri5 costs 6 (FSAL), every restart 1.
  const double a = -1.2, b = 1.5, da = 0.2, db = 0.1, eps = 0.005, k1 = 2, k2 = 1, alpha = -5;
  Agent<LinearPlant> agent("w2", LinearPlant(a, b, da, db), ladrc(eps, k1, k2, alpha), 0.3);
  IntegratorSettings settings;
  settings.rel_tol = settings.abs_tol = 1e-8;  // W2's tolerances
  settings.exact_linear = false;
  agent.enable_physical(settings, 0.0);
  ASSERT_FALSE(agent.exact());
  Eigen::Matrix<double, 5, 1> z;
  z << 0.3, 0.0, 0.0, 0.3, 1.0;
  const int kinks = 200;
  const double h = 0.0137;
  double max_err = 0.0;
  for (int k = 0; k < kinks; ++k) {
    const double t = k * h, g = 0.3 * std::sin(0.1 * k);
    agent.set_rate(t, g);
    const auto s = agent.advance_to(t + h);
    z = (closed_loop(a, b, da, db, eps, k1, k2, alpha, g) * h).exp() * z;
    for (int c = 0; c < 4; ++c)
      max_err = std::max(max_err, std::abs(s[c] - z[c]) / (1 + std::abs(z[c])));
  }
  EXPECT_LT(max_err, 1e-6);
  const double restarts = kinks + 1;  // enable_physical's initialize and one per kink
  const double tries = (static_cast<double>(agent.rhs_evaluations()) - restarts) / 6.0;
  const double rejected = tries - static_cast<double>(agent.steps());
  EXPECT_GE(rejected, -1.0);
  EXPECT_LT(rejected / kinks, 0.3) << "tries " << tries << ", accepted " << agent.steps();
}

/// LadrcObserver without its closed_loop(): Agent then calls control() and derivatives().
struct ObserverWithoutClosedLoop {
  Obs o;
  template <class Plant>
  double control(const Plant& p, double y, double eh, double eb, double t) const {
    return o.control(p, y, eh, eb, t);
  }
  template <class Plant>
  void derivatives(const Plant& p, double x, double y, double eh, double eb, double u, double t,
                   double& de, double& db) const {
    o.derivatives(p, x, y, eh, eb, u, t, de, db);
  }
  double eps() const { return o.eps(); }
};

TEST(Agent, AnObserverWithoutClosedLoopGivesTheSameTrajectory) {
  // closed_loop() substitutes the law into the observer analytically; control() followed by
  // derivatives() computes the cancelling terms. The same closed loop: the two agents agree to
  // the integration tolerance (here 1e-11).
  const double a = -3.0, b = 3.0, da = 0.9, db = -0.4, eps = 0.02;
  IntegratorSettings settings = tight();
  settings.exact_linear = false;
  Agent<LinearPlant> with("a", LinearPlant(a, b, da, db), ladrc(eps), 0.5);
  Agent<LinearPlant, ObserverWithoutClosedLoop> without("a", LinearPlant(a, b, da, db),
                                                        ObserverWithoutClosedLoop{ladrc(eps)}, 0.5);
  with.enable_physical(settings, 0.0);
  without.enable_physical(settings, 0.0);
  for (int k = 0; k < 20; ++k) {
    const double t = 0.05 * k, g = std::sin(1.0 + k);
    with.set_rate(t, g);
    without.set_rate(t, g);
    const auto s = with.advance_to(t + 0.05);
    const auto r = without.advance_to(t + 0.05);
    for (int c = 0; c < 4; ++c)
      ASSERT_NEAR(s[c], r[c], 1e-9 * (1 + std::abs(r[c]))) << c;
  }
}

TEST(Agent, AnsweringTheSameTimeTwiceDoesNotStepAgain) {
  Agent<LinearPlant> agent("x", LinearPlant(-1.0, 1.0), ladrc(0.05), 0.0);
  agent.enable_physical({}, 0.0);
  agent.set_rate(0.0, 1.0);
  const auto s1 = agent.advance_to(0.5);
  const std::size_t steps = agent.steps();
  const auto s2 = agent.advance_to(0.5);
  EXPECT_EQ(agent.steps(), steps);
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(s1[k], s2[k]);
}

/// Two copies of one agent with the physical layer on (exact: the closed-form path).
std::pair<Agent<LinearPlant>, Agent<LinearPlant>> physical_twins(bool exact) {
  IntegratorSettings s;
  s.exact_linear = exact;
  Agent<LinearPlant> a("x", LinearPlant(-2.0, 1.5, 0.3, -0.1), ladrc(0.05), 0.2);
  Agent<LinearPlant> b = a;
  a.enable_physical(s, 0.0);
  b.enable_physical(s, 0.0);
  return {std::move(a), std::move(b)};
}

TEST(Agent, TakenKinksAdvancedElsewhereGiveTheSameStateAsAdvanceTo) {
  // take_kinks() + advance_through() (the Driver's batches) against advance_to() on a twin,
  // on both paths; set_rate() after take_kinks() queues on the agent, not in the taken queue.
  for (bool exact : {true, false}) {
    auto [a, b] = physical_twins(exact);
    const double rates[] = {1.0, -0.5, 0.25, 2.0, -1.0};
    for (int k = 0; k < 3; ++k) {
      a.set_rate(0.1 * k, rates[k]);
      b.set_rate(0.1 * k, rates[k]);
    }
    Agent<LinearPlant>::KinkQueue taken{{9.0, 9.0, 9.0}};  // old contents are dropped
    a.take_kinks(taken);
    EXPECT_EQ(taken.size(), 3u);
    EXPECT_EQ(a.pending_kinks(), 0u);
    a.set_rate(0.35, rates[3]);  // a new kink while the taken ones are not yet worked off
    EXPECT_EQ(a.pending_kinks(), 1u);
    a.advance_through(taken, 0.3);
    EXPECT_TRUE(taken.empty());
    b.advance_to(0.3);
    b.set_rate(0.35, rates[3]);
    a.set_rate(0.5, rates[4]);
    b.set_rate(0.5, rates[4]);
    const auto sa = a.advance_to(0.8), sb = b.advance_to(0.8);
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(sa[k], sb[k]) << (exact ? "exact" : "odeint") << " component " << k;
    EXPECT_EQ(a.exact(), exact);
  }
}

TEST(Agent, KinksKeptByTheCallerGiveTheSameStateAsQueuedOnes) {
  // The Driver's kink log: set_line_rate() queues nothing, the caller keeps {t, y(t), g} and
  // hands them to advance_through(first, last, t) - the same state, bit for bit, as set_rate()
  // + advance_to() on a twin, on both paths, with two kinks at one instant among them.
  for (bool exact : {true, false}) {
    auto [a, b] = physical_twins(exact);
    const double times[] = {0.0, 0.1, 0.1, 0.25, 0.4};
    const double rates[] = {1.0, -0.5, 0.75, 2.0, -1.0};
    std::vector<Agent<LinearPlant>::Kink> kept;
    for (int k = 0; k < 5; ++k) {
      a.set_line_rate(times[k], rates[k]);
      kept.push_back({times[k], a.y(times[k]), rates[k]});
      b.set_rate(times[k], rates[k]);
      if (k == 2) {  // a first batch at 0.2, as the Driver's
        a.advance_through(kept.data(), kept.data() + kept.size(), 0.2);
        kept.clear();
        b.advance_to(0.2);
      }
    }
    EXPECT_EQ(a.pending_kinks(), 0u);
    EXPECT_EQ(b.pending_kinks(), 2u);
    const auto sa = a.advance_through(kept.data(), kept.data() + kept.size(), 0.7);
    const auto sb = b.advance_to(0.7);
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(sa[k], sb[k]) << (exact ? "exact" : "odeint") << " component " << k;
    EXPECT_GT(a.steps(), 4u);
    EXPECT_EQ(a.steps(), b.steps());
    // The queued path itself against an independent reference: after the last kink y is the
    // line from (0.4, y(0.4)) with slope -1.
    EXPECT_DOUBLE_EQ(sa[3], a.y(0.4) - 1.0 * 0.3);
  }
}

TEST(Agent, NonlinearClosedLoopMatchesAnIndependentRk4) {
  // p(x) = -x - 0.5 sin x (nominal), truth p(x) + 0.3 x + (b + db) u with b = 2, db = 0.25.
  const double b = 2.0, db = 0.25, eps = 0.02, k1 = 2, k2 = 1, alpha = -5;
  auto p = [](double x, double) { return -x - 0.5 * std::sin(x); };
  FunctionPlant plant(
      p, b, [=](double x, double u, double t) { return p(x, t) + 0.3 * x + (b + db) * u; }, 1.5,
      0.25);
  Agent<FunctionPlant> agent("nl", plant, ladrc(eps, k1, k2, alpha), 1.0);
  agent.enable_physical(tight(), 0.0);
  const double g = -0.7;
  agent.set_rate(0.0, g);
  // Hand-written closed loop on [x, e^, ebar^, y].
  auto rhs = [&](const std::array<double, 4>& s) {
    const double x = s[0], eh = s[1], ebar = s[2], y = s[3];
    const double pbar = p(eh + y, 0) - p(y, 0);
    const double u = (alpha * eh - ebar - pbar) / b;
    const double innov = x - y - eh;
    return std::array<double, 4>{p(x, 0) + 0.3 * x + (b + db) * u,
                                 ebar + pbar + (k1 / eps) * innov + b * u,
                                 (k2 / (eps * eps)) * innov, g};
  };
  std::array<double, 4> s{1.0, 0.0, 0.0, 1.0};
  const double h = 1e-5;
  for (int check = 1; check <= 10; ++check) {
    const double target = 0.1 * check;
    for (int step = 0; step < 10000; ++step) {
      auto add = [](const std::array<double, 4>& a, const std::array<double, 4>& d, double c) {
        return std::array<double, 4>{a[0] + c * d[0], a[1] + c * d[1], a[2] + c * d[2],
                                     a[3] + c * d[3]};
      };
      const auto k1v = rhs(s), k2v = rhs(add(s, k1v, h / 2)), k3v = rhs(add(s, k2v, h / 2)),
                 k4v = rhs(add(s, k3v, h));
      for (int k = 0; k < 4; ++k)
        s[k] += h / 6 * (k1v[k] + 2 * k2v[k] + 2 * k3v[k] + k4v[k]);
    }
    const auto a = agent.advance_to(target);
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(a[k], s[k], 1e-7 * (1 + std::abs(s[k]))) << k << " t " << target;
    EXPECT_NEAR(agent.control(a, target),
                (alpha * a[1] - a[2] - (p(a[1] + a[3], 0) - p(a[3], 0))) / b, 1e-12);
  }
}

TEST(Agent, NonFiniteStateIsReportedWithAgentAndTime) {
  FunctionPlant plant([](double x, double) { return -x; }, 1.0,
                      [](double x, double u, double t) {
                        return t > 0.5 ? std::numeric_limits<double>::quiet_NaN() : -x + u;
                      });
  Agent<FunctionPlant> agent("boom", plant, ladrc(0.05), 0.0);
  agent.enable_physical({}, 0.0);
  agent.set_rate(0.0, 1.0);
  try {
    agent.advance_to(1.0);
    ADD_FAILURE() << "no exception";
  } catch (const etopt::numerical_failure& e) {
    EXPECT_EQ(e.who(), "boom");
    EXPECT_GT(e.time(), 0.5);
    EXPECT_LT(e.time(), 0.6);
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
}

}  // namespace
