// Tests of etopt/trigger.hpp: the rule predicates at hand-computed points (tie rule, forms,
// absolute / mixed), closed_form_root against a brute-force scan of the predicate along
// e(tau) = e0 + s tau, the centralized coefficients at a hand-computed point, and validation.
#include "etopt/trigger.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using etopt::invalid_model;
using etopt::TriggerForm;
using etopt::TriggerRule;
using T = etopt::Trigger<double>;

T make(TriggerRule rule, std::vector<double> gamma, std::vector<double> r_min,
       double threshold = 0.0, TriggerForm form = TriggerForm::proof) {
  T::Params p;
  p.rule = rule;
  p.form = form;
  p.gamma = std::move(gamma);
  p.r_min = std::move(r_min);
  p.threshold = threshold;
  p.kappa = 0.1;
  p.period = 0.5;
  const auto agents = static_cast<etopt::Index>(p.gamma.size());
  return T(p, agents);
}

std::string message(const T::Params& p, etopt::Index agents, std::vector<std::string> names = {}) {
  try {
    T t(p, agents, names);
  } catch (const invalid_model& e) {
    return e.what();
  }
  return "no exception";
}

TEST(Trigger, RelativeRuleWithTheTieRuleAtHandPoints) {
  const T t = make(TriggerRule::decentralized, {0.1, 0.3}, {0.05, 0.1});
  EXPECT_DOUBLE_EQ(t.threshold(0, -2.0), 0.2);
  EXPECT_TRUE(t.fires(0, 0.2, 2.0));  // equality with e != 0 fires
  EXPECT_TRUE(t.fires(0, -0.2, 2.0));
  EXPECT_FALSE(t.fires(0, 0.19, 2.0));
  EXPECT_FALSE(t.fires(0, 0.0, 0.0));    // e = 0 never fires, even at threshold 0
  EXPECT_TRUE(t.fires(0, 1e-300, 0.0));  // g = 0 and e != 0: threshold 0 is reached
  EXPECT_TRUE(t.fires(1, 0.3, 1.0));
  EXPECT_FALSE(t.fires(1, 0.29, 1.0));
  EXPECT_EQ(t.gamma(1), 0.3);
  EXPECT_EQ(t.r_min(1), 0.1);
  EXPECT_TRUE(t.uses_threshold_family());
}

TEST(Trigger, PaperLiteralFormComparesESquaredWithGammaGSquared) {
  // e^2 >= gamma g^2 with gamma = 0.04, g = 1: |e| >= 0.2 (ERRATUM 1's printed form).
  const T t = make(TriggerRule::decentralized, {0.04}, {0.02}, 0.0, TriggerForm::paper_literal);
  EXPECT_TRUE(t.fires(0, 0.2 + 1e-15, 1.0));
  EXPECT_FALSE(t.fires(0, 0.199, 1.0));
  EXPECT_NEAR(t.threshold(0, 3.0), 0.6, 1e-15);
}

TEST(Trigger, LocalConstantsAreEachAgentsBetaAndRMin) {
  // beta = gamma in the proof form, sqrt(gamma) in the paper-literal one, 0 for the absolute
  // rule (threshold c alone); the rules taking them by value agree with the indexed ones.
  const T proof = make(TriggerRule::decentralized, {0.1, 0.3}, {0.05, 0.1});
  EXPECT_EQ(proof.local(1).beta, 0.3);
  EXPECT_EQ(proof.local(1).r_min, 0.1);
  const T literal =
      make(TriggerRule::decentralized, {0.04}, {0.02}, 0.0, TriggerForm::paper_literal);
  EXPECT_NEAR(literal.local(0).beta, 0.2, 1e-16);
  const T absolute = make(TriggerRule::absolute, {0.1}, {0.05}, 0.5);
  EXPECT_EQ(absolute.local(0).beta, 0.0);
  EXPECT_DOUBLE_EQ(absolute.threshold(absolute.local(0), 100.0), 0.5);
  const auto k = proof.local(0);
  EXPECT_TRUE(proof.fires(k, 0.2, 2.0));
  EXPECT_FALSE(proof.fires(k, 0.19, 2.0));
  EXPECT_TRUE(proof.sync_fires(k, 0.05, 1e-9));
  EXPECT_FALSE(proof.sync_fires(k, 0.0501, 1e-9));
  EXPECT_DOUBLE_EQ(proof.closed_form_root(k, 0.1, 1.0), 0.0);  // 0.1 >= 0.1 |1|: now
  EXPECT_DOUBLE_EQ(proof.closed_form_root(k, 0.0, 2.0), 0.1);  // 2 tau = 0.1 x 2
}

TEST(Trigger, AbsoluteAndMixedThresholds) {
  const T abs = make(TriggerRule::absolute, {0.1}, {0.05}, 0.01);
  EXPECT_DOUBLE_EQ(abs.threshold(0, 100.0), 0.01);  // independent of g
  EXPECT_TRUE(abs.fires(0, -0.01, 5.0));
  EXPECT_FALSE(abs.fires(0, 0.0099, 0.0));
  const T mixed = make(TriggerRule::mixed, {0.1}, {0.05}, 0.01);
  EXPECT_DOUBLE_EQ(mixed.threshold(0, 2.0), 0.21);
  EXPECT_TRUE(mixed.fires(0, 0.2100001, -2.0));
  EXPECT_FALSE(mixed.fires(0, 0.2099999, -2.0));
}

TEST(Trigger, SyncRuleIsTheHalfOpenIntervalShiftedByEventTol) {
  const T t = make(TriggerRule::decentralized, {0.1}, {0.05});
  const double tol = 1e-12;
  EXPECT_FALSE(t.sync_fires(0, 0.0, tol));  // own broadcast at this instant
  EXPECT_FALSE(t.sync_fires(0, tol, tol));
  EXPECT_TRUE(t.sync_fires(0, 2 * tol, tol));
  EXPECT_TRUE(t.sync_fires(0, 0.05, tol));
  EXPECT_TRUE(t.sync_fires(0, 0.05 + 0.5 * tol, tol));
  EXPECT_FALSE(t.sync_fires(0, 0.05 + 2 * tol, tol));
  EXPECT_FALSE(t.sync_fires(0, -0.01, tol));
}

/// First tau in [0, horizon] at which fires(e0 + s tau) by a scan of `steps` points and
/// bisection of the bracket; +inf if none.
double brute_force_root(const T& t, etopt::Index a, double e0, double s, double horizon) {
  auto fires = [&](double tau) { return t.fires(a, e0 + s * tau, s); };
  if (fires(0.0)) return 0.0;
  const int steps = 4000;
  double prev = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double tau = horizon * k / steps;
    if (fires(tau)) {
      double lo = prev, hi = tau;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (fires(mid) ? hi : lo) = mid;
      }
      return hi;
    }
    prev = tau;
  }
  return std::numeric_limits<double>::infinity();
}

TEST(Trigger, ClosedFormRootMatchesBruteForceForEveryThresholdRule) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), g(0.01, 0.5);
  int finite = 0;
  for (TriggerRule rule : {TriggerRule::decentralized, TriggerRule::mixed, TriggerRule::absolute}) {
    for (TriggerForm form : {TriggerForm::proof, TriggerForm::paper_literal}) {
      const double gamma = g(rng);
      const T t = make(rule, {gamma}, {0.5 * gamma}, 0.05, form);
      for (int k = 0; k < 300; ++k) {
        const double s = k % 10 == 0 ? 0.0 : u(rng);
        const double e0 = k % 7 == 0 ? 0.0 : 0.5 * u(rng);
        const double tau = t.closed_form_root(0, e0, s);
        const double horizon = 50.0;
        const double brute = brute_force_root(t, 0, e0, s, horizon);
        if (std::isinf(brute)) {
          EXPECT_TRUE(tau > horizon) << "e0 " << e0 << " s " << s << " tau " << tau;
          continue;
        }
        ++finite;
        EXPECT_NEAR(tau, brute, 1e-12 * (1.0 + brute))
            << "rule " << etopt::to_string(rule) << " e0 " << e0 << " s " << s;
        EXPECT_GE(tau, 0.0);
        // The closed-form instant itself satisfies the rule (up to one rounding of e).
        EXPECT_TRUE(t.fires(0, e0 + s * tau, s) || t.fires(0, e0 + s * (tau * (1 + 1e-14)), s));
      }
    }
  }
  EXPECT_GT(finite, 1000);
}

TEST(Trigger, ClaimOneFromTheClosedForm) {
  // From a broadcast (e0 = 0) the relative rule fires exactly gamma later, whatever g != 0.
  const T t = make(TriggerRule::decentralized, {0.037}, {0.01});
  for (double s : {1e-6, -0.3, 2.0, -1e4})
    EXPECT_NEAR(t.closed_form_root(0, 0.0, s), 0.037, 1e-17);
  EXPECT_EQ(t.closed_form_root(0, 0.0, 0.0), std::numeric_limits<double>::infinity());
}

TEST(Trigger, CentralizedCoefficientsAtAHandComputedPoint) {
  // kappa = 0.1, ||g||^2 = 2, ||r||^2 = 3, M_lo = 1, M_hi = 2:
  // A = (2 + 2)/0.1 * 2 + 1.5/0.1 * 3 = 125,  h = 0.8 * 3 + (1 - 11 * 0.1 / 2) * 2 = 3.3.
  T::Params p;
  p.rule = TriggerRule::centralized;
  p.kappa = 0.1;
  const T t(p, 5);
  const auto c = t.central(2.0, 3.0, 1.0, 2.0);
  EXPECT_NEAR(c.A, 125.0, 1e-12);
  EXPECT_NEAR(c.h, 3.3, 1e-12);
  EXPECT_FALSE(t.uses_threshold_family());
}

TEST(Trigger, AutomaticParameters) {
  const auto p = T::automatic(TriggerRule::decentralized, 3, 0.2, 0.4);
  ASSERT_EQ(p.gamma.size(), 3u);
  ASSERT_EQ(p.r_min.size(), 3u);
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(p.gamma[a], 0.18, 1e-15);
    EXPECT_NEAR(p.r_min[a], 0.09, 1e-15);
    EXPECT_LT(p.r_min[a], p.gamma[a]);
  }
  EXPECT_NEAR(p.kappa, 0.2, 1e-15);
  EXPECT_EQ(p.period, 0.01);
  EXPECT_NO_THROW(T(p, 3));
}

TEST(Trigger, ValidationMessagesNameTheAgentAndTheExpectation) {
  auto p = T::automatic(TriggerRule::decentralized, 2, 0.2, 0.4);
  auto bad = p;
  bad.gamma.pop_back();
  EXPECT_NE(message(bad, 2).find("one value per agent"), std::string::npos);
  bad = p;
  bad.gamma[1] = 0.0;
  EXPECT_NE(message(bad, 2, {"x11", "row0"}).find("gamma of row0"), std::string::npos);
  bad = p;
  bad.gamma[0] = std::nan("");
  EXPECT_NE(message(bad, 2).find("gamma of agent 0"), std::string::npos);
  bad = p;
  bad.r_min[0] = bad.gamma[0];
  EXPECT_NE(message(bad, 2).find("0 < r_min < gamma"), std::string::npos);
  bad = p;
  bad.r_min[1] = 0.0;
  EXPECT_NE(message(bad, 2).find("r_min of agent 1"), std::string::npos);
  bad = p;
  bad.rule = TriggerRule::absolute;
  bad.threshold = 0.0;
  EXPECT_NE(message(bad, 2).find("absolute rule needs threshold > 0"), std::string::npos);
  bad.rule = TriggerRule::mixed;
  bad.threshold = -1.0;
  EXPECT_NE(message(bad, 2).find("threshold"), std::string::npos);
  bad = p;
  bad.rule = TriggerRule::centralized;
  for (double k : {0.0, 0.5, -1.0}) {
    bad.kappa = k;
    EXPECT_NE(message(bad, 2).find("0 < kappa < 1/2"), std::string::npos) << k;
  }
  bad = p;
  bad.rule = TriggerRule::periodic;
  bad.period = 0.0;
  EXPECT_NE(message(bad, 2).find("period"), std::string::npos);
  // Rules outside the threshold family do not need gamma.
  T::Params cont;
  cont.rule = TriggerRule::continuous;
  EXPECT_NO_THROW(T(cont, 7));
}

TEST(Trigger, NamesOfRulesAndCauses) {
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::sync), "sync");
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::threshold), "threshold");
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::init), "init");
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::scenario), "scenario");
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::central), "central");
  EXPECT_STREQ(etopt::to_string(etopt::BroadcastCause::periodic), "periodic");
  EXPECT_STREQ(etopt::to_string(TriggerRule::decentralized), "decentralized");
  EXPECT_STREQ(etopt::to_string(TriggerRule::mixed), "mixed");
}

}  // namespace
