// tests/driver_util.hpp - fixtures of the driver tests: a recording observer, agent factories,
// and an independent reference model of the event semantics (ALGORITHM.md 4.1) that replays a
// recorded broadcast log and checks every instant against closed forms.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "etopt/driver.hpp"
#include "etopt/plant.hpp"
#include "test_util.hpp"

namespace etopt_test {

using etopt::Broadcast;
using etopt::BroadcastCause;

/// Records every broadcast and warning, and optionally every sample (y, x and mu).
struct Recorder : etopt::NullObserver {
  std::vector<Broadcast> broadcasts;
  std::vector<std::string> warnings;
  std::vector<double> sample_times;
  std::vector<std::vector<etopt::AgentSample>> samples;
  std::vector<std::vector<double>> mus;
  bool keep_samples = false;

  void on_broadcast(const Broadcast& b) { broadcasts.push_back(b); }
  void on_warning(const std::string& w) { warnings.push_back(w); }
  void on_sample(double t, etopt::SampleView& view) {
    sample_times.push_back(t);
    if (!keep_samples) return;
    std::vector<etopt::AgentSample> row;
    for (Index i = 0; i < view.n(); ++i)
      row.push_back(view.agent(i));
    samples.push_back(std::move(row));
    std::vector<double> mu;
    for (Index l = 0; l < view.m(); ++l)
      mu.push_back(view.mu(l));
    mus.push_back(std::move(mu));
  }
  bool warned(const std::string& part) const {
    for (const auto& w : warnings)
      if (w.find(part) != std::string::npos) return true;
    return false;
  }
};

using LinearAgent = etopt::Agent<etopt::LinearPlant>;

/// Agents for optimisation-layer-only runs (the plant is never simulated).
inline std::vector<LinearAgent> plain_agents(const Eigen::VectorXd& x0) {
  std::vector<LinearAgent> agents;
  for (Index i = 0; i < x0.size(); ++i)
    agents.emplace_back("a" + std::to_string(i), etopt::LinearPlant(-1.0, 1.0),
                        etopt::LadrcObserver<double>(), x0[i]);
  return agents;
}

inline etopt::DriverOptions optimisation_only(double event_tol = 1e-12) {
  etopt::DriverOptions o;
  o.physical = false;
  o.event_tol = event_tol;
  return o;
}

/// Heterogeneous decentralized parameters: gamma_a uniform in [lo, hi] x bound, r_min_a =
/// r_frac gamma_a.
inline etopt::Trigger<double>::Params heterogeneous(std::uint64_t seed, Index agents, double bound,
                                                    double lo = 0.3, double hi = 0.9,
                                                    double r_frac = 0.5) {
  std::mt19937_64 rng(seed);
  auto p = etopt::Trigger<double>::automatic(etopt::TriggerRule::decentralized, agents, bound, 0.1);
  for (Index a = 0; a < agents; ++a) {
    p.gamma[static_cast<std::size_t>(a)] = uniform(rng, lo, hi) * bound;
    p.r_min[static_cast<std::size_t>(a)] = r_frac * p.gamma[static_cast<std::size_t>(a)];
  }
  return p;
}

/// The broadcasts of one instant, grouped by round.
struct Instant {
  double t = 0.0;
  std::vector<std::vector<Broadcast>> rounds;
};
inline std::vector<Instant> group_instants(const std::vector<Broadcast>& log) {
  std::vector<Instant> out;
  for (const auto& b : log) {
    if (out.empty() || b.t != out.back().t) out.push_back({b.t, {}});
    auto& rounds = out.back().rounds;
    const auto r = static_cast<std::size_t>(std::max(b.round, 1));
    if (rounds.size() < r) rounds.resize(r);
    rounds[r - 1].push_back(b);
  }
  return out;
}

/// Log-level invariants of ALGORITHM.md 4.1: times never decrease; within an instant rounds
/// never decrease, start at 1 and have no gaps; each agent broadcasts at most once per instant.
inline std::vector<std::string> log_invariant_errors(const std::vector<Broadcast>& log, Index N) {
  std::vector<std::string> errors;
  std::vector<double> seen(static_cast<std::size_t>(N), -1.0);
  for (std::size_t k = 0; k < log.size() && errors.size() < 10; ++k) {
    const auto& b = log[k];
    const bool same = k > 0 && log[k - 1].t == b.t;
    std::ostringstream where;
    where.precision(17);
    where << "broadcast " << k << " (t = " << b.t << ", agent " << b.agent << "): ";
    if (k > 0 && b.t < log[k - 1].t) errors.push_back(where.str() + "time decreased");
    if (!same && b.round != 1) errors.push_back(where.str() + "instant does not start at round 1");
    if (same && b.round != log[k - 1].round && b.round != log[k - 1].round + 1)
      errors.push_back(where.str() + "round order broken");
    if (b.agent < 0 || b.agent >= N) {
      errors.push_back(where.str() + "agent index out of range");
      continue;
    }
    if (seen[b.agent] == b.t) errors.push_back(where.str() + "second broadcast in one instant");
    seen[b.agent] = b.t;
  }
  return errors;
}

/// G^a adjacency built here from the graph and the sparsity of C (independent of the library's
/// AugmentedGraph): real i ~ graph neighbours and rows containing i; row l ~ its members.
inline std::vector<std::vector<Index>> augmented_neighbours(const etopt::Graph& g,
                                                            const Eigen::MatrixXd& C) {
  const Index n = C.cols(), m = C.rows();
  std::vector<std::vector<Index>> nb(static_cast<std::size_t>(n + m));
  for (Index i = 0; i < n; ++i)
    nb[i] = g.neighbours(i);
  for (Index l = 0; l < m; ++l)
    for (Index i = 0; i < n; ++i)
      if (C(l, i) != 0.0) nb[i].push_back(n + l), nb[n + l].push_back(i);
  return nb;
}

/// Result of replaying a broadcast log against the reference model.
struct ReplayReport {
  std::size_t instants = 0;
  std::size_t threshold_checked =
      0;                  ///< round-1 threshold broadcasts compared with the closed form
  std::size_t tight = 0;  ///< ... whose rounding slack was below event_tol
  std::size_t sync = 0, cascade_threshold = 0;
  int max_round = 0;
  double max_dev = 0.0;        ///< max |T - P| over the checked broadcasts
  double max_value_dev = 0.0;  ///< max |broadcast value - reference y(T)|
  /// Changes of a real agent's rate g_i, those at t = 0 included (Driver::kinks_total()).
  std::size_t rate_changes = 0;
  std::vector<std::string> errors;
  void error(const std::string& s) {
    if (errors.size() < 20) errors.push_back(s);
  }
};

/// Independent reference of the optimisation layer and of the threshold-family instant
/// semantics. Between instants every agent moves on a line z_a(t) with rate s_a computed here
/// from the broadcast values (g_i of [decentral.dynamic], residuals C'_l y~ - d'_l); its error
/// e_a is carried alongside (no cancellation). The closed-form instant of rule (ii) is
/// P_a = T + tau with |e_a + s_a tau| = c + gamma_a |s_a|.
class Reference {
 public:
  Reference(const etopt::Problem& p, const etopt::Graph& g,
            const etopt::Trigger<double>::Params& tp, bool augmented, double event_tol)
      : p_(p), tp_(tp), aug_(augmented), tol_(event_tol) {
    n_ = p.n(), m_ = p.m();
    C_ = Eigen::MatrixXd(p.C());
    d_ = p.d();
    nb_ = augmented_neighbours(g, C_);
    const auto N = static_cast<std::size_t>(n_ + m_);
    z_.assign(N, 0.0), e_.assign(N, 0.0), s_.assign(N, 0.0), mag_.assign(N, 0.0);
    tilde_.assign(N, 0.0), last_.assign(N, 0.0), P_.assign(N, 0.0), fired_.assign(N, 0);
    c_ = (tp.rule == etopt::TriggerRule::mixed || tp.rule == etopt::TriggerRule::absolute)
             ? tp.threshold
             : 0.0;
  }

  /// Replays the log of a run to t_end: every instant, and after the last one, that no agent's
  /// closed-form instant lies before t_end (a run that went silent early would pass otherwise).
  ReplayReport replay(const std::vector<Broadcast>& log, double t_end) {
    ReplayReport rep;
    const auto instants = group_instants(log);
    const Index N = n_ + m_;
    if (instants.empty() || instants[0].t != 0.0 || instants[0].rounds.size() != 1 ||
        static_cast<Index>(instants[0].rounds[0].size()) != N) {
      rep.error("the log does not start with one init broadcast of every agent at t = 0");
      return rep;
    }
    for (const auto& b : instants[0].rounds[0]) {
      if (b.cause != BroadcastCause::init) rep.error("t = 0: cause is not init");
      z_[b.agent] = tilde_[b.agent] = b.value;
    }
    tb_ = 0.0;
    update_rates();
    predict();
    for (std::size_t k = 1; k < instants.size(); ++k) {
      check_instant(instants[k], rep);
      ++rep.instants;
    }
    if (instants.back().t > t_end) rep.error("an instant after t_end");
    for (Index a = 0; a < N; ++a)
      if (P_[a] < t_end - tol_ - slack(a)) {
        std::ostringstream os;
        os.precision(17);
        os << "after the last instant (t = " << instants.back().t << "): agent " << a
           << " should have fired at " << P_[a] << " < t_end = " << t_end;
        rep.error(os.str());
      }
    rep.rate_changes = rate_changes_;
    return rep;
  }

 private:
  double gamma(Index a) const { return tp_.gamma[static_cast<std::size_t>(a)]; }
  double r_min(Index a) const { return tp_.r_min[static_cast<std::size_t>(a)]; }
  double beta(Index a) const {
    if (tp_.rule == etopt::TriggerRule::absolute) return 0.0;
    return tp_.form == etopt::TriggerForm::paper_literal ? std::sqrt(gamma(a)) : gamma(a);
  }
  double threshold(Index a) const { return c_ + beta(a) * std::abs(s_[a]); }

  /// Rates from the broadcast values, and the magnitude of their terms (for rounding slack).
  void update_rates() {
    Eigen::VectorXd resid(m_), rmag(m_);
    for (Index l = 0; l < m_; ++l) {
      resid[l] = -d_[l];
      rmag[l] = std::abs(d_[l]);
      for (Index j = 0; j < n_; ++j) {
        resid[l] += C_(l, j) * tilde_[j];
        rmag[l] += std::abs(C_(l, j) * tilde_[j]);
      }
      s_[n_ + l] = resid[l];
      mag_[n_ + l] = rmag[l];
    }
    for (Index i = 0; i < n_; ++i) {
      double g = -p_.grad(i, tilde_[i]);
      double mag = std::abs(g);
      for (Index l = 0; l < m_; ++l) {
        if (C_(l, i) == 0.0) continue;
        if (aug_) g -= C_(l, i) * resid[l], mag += std::abs(C_(l, i)) * rmag[l];
        g -= C_(l, i) * tilde_[n_ + l];
        mag += std::abs(C_(l, i) * tilde_[n_ + l]);
      }
      if (g != s_[i]) ++rate_changes_;
      s_[i] = g;
      mag_[i] = mag;
    }
  }
  /// Closed-form tau of rule (ii) from (e, s): the smallest tau >= 0 with
  /// |e + s tau| >= c + beta |s| and e + s tau != 0.
  double tau(Index a) const {
    const double e = e_[a], s = s_[a], thr = threshold(a);
    if (e != 0.0 && std::abs(e) >= thr) return 0.0;
    if (s == 0.0) return std::numeric_limits<double>::infinity();
    const double sign = s > 0 ? 1.0 : -1.0;  // e moves towards sign(s) thr
    return std::max(0.0, (sign * thr - e) / s);
  }
  /// First-order bound on the rounding error of P_a: of e (carried over many segments) and of
  /// s (summed terms of magnitude mag_a).
  double slack(Index a) const {
    const double eps = std::numeric_limits<double>::epsilon();
    const double as = std::abs(s_[a]);
    if (as == 0.0) return std::numeric_limits<double>::infinity();
    const double t = tau(a);
    const double de = 64 * eps * (std::abs(e_[a]) + threshold(a) + 1e-300);
    const double ds = 64 * eps * mag_[a];
    return 8 * eps * (1.0 + tb_) + de / as + (t + std::abs(e_[a]) / as) * ds / as * 2;
  }
  void predict() {
    for (Index a = 0; a < n_ + m_; ++a)
      P_[a] = tb_ + tau(a);
  }
  void advance(double T) {
    for (Index a = 0; a < n_ + m_; ++a) {
      z_[a] += s_[a] * (T - tb_);
      e_[a] += s_[a] * (T - tb_);
    }
    tb_ = T;
  }
  double last_neighbour(Index a) const {
    double t = -std::numeric_limits<double>::infinity();
    for (Index b : nb_[a])
      t = std::max(t, last_[b]);
    return t;
  }
  bool fires_within_tol(Index a) const { return tau(a) <= tol_; }

  void apply(const Broadcast& b, double T, ReplayReport& rep) {
    const Index a = b.agent;
    const double dev = std::abs(b.value - z_[a]);
    rep.max_value_dev = std::max(rep.max_value_dev, dev / (1.0 + std::abs(z_[a])));
    if (dev > 1e-9 * (1.0 + std::abs(z_[a]))) {
      std::ostringstream os;
      os.precision(17);
      os << "t = " << T << ": agent " << a << " broadcast " << b.value
         << ", reference y(T) = " << z_[a];
      rep.error(os.str());
    }
    if (b.is_virtual != (a >= n_)) rep.error("is_virtual flag wrong");
    z_[a] = tilde_[a] = b.value;
    e_[a] = 0.0;
    last_[a] = T;
    fired_[a] = 1;
  }

  void check_instant(const Instant& in, ReplayReport& rep) {
    const double T = in.t;
    std::ostringstream where;
    where.precision(17);
    where << "t = " << T << ": ";
    if (T <= tb_) rep.error(where.str() + "instants not increasing");
    // Round 1 must be exactly the agents whose closed-form instant is T (to the tolerance).
    std::vector<char> in_round1(static_cast<std::size_t>(n_ + m_), 0);
    if (in.rounds.empty() || in.rounds[0].empty()) {
      rep.error(where.str() + "empty first round");
      return;
    }
    for (const auto& b : in.rounds[0])
      in_round1[b.agent] = 1;
    for (Index a = 0; a < n_ + m_; ++a) {
      const double sl = slack(a);
      if (in_round1[a]) {
        const double dev = std::abs(T - P_[a]);
        ++rep.threshold_checked;
        if (sl < tol_) ++rep.tight;
        rep.max_dev = std::max(rep.max_dev, dev);
        if (!(dev <= tol_ + sl)) {
          std::ostringstream os;
          os.precision(17);
          os << where.str() << "agent " << a << " fired (round 1), closed form " << P_[a]
             << " (|dev| = " << dev << " > event_tol + slack = " << tol_ + sl << ")";
          rep.error(os.str());
        }
      } else if (P_[a] < T + 0.9 * tol_ - sl) {
        std::ostringstream os;
        os.precision(17);
        os << where.str() << "agent " << a << " should have fired at " << P_[a] << " (s = " << s_[a]
           << ", e = " << e_[a] << ")";
        rep.error(os.str());
      }
    }
    advance(T);
    std::fill(fired_.begin(), fired_.end(), 0);
    for (const auto& b : in.rounds[0]) {
      if (b.cause != BroadcastCause::threshold)
        rep.error(where.str() + "round-1 broadcast of agent " + std::to_string(b.agent) +
                  " has cause " + etopt::to_string(b.cause) + ", expected threshold");
      apply(b, T, rep);
    }
    check_order(in.rounds[0], where.str(), rep);
    update_rates();
    // Later rounds: the reference's own fixed-point iteration.
    for (std::size_t r = 1;; ++r) {
      std::vector<std::pair<Index, BroadcastCause>> expected;
      for (Index a = 0; a < n_ + m_; ++a) {
        if (fired_[a]) continue;
        if (fires_within_tol(a)) {
          expected.emplace_back(a, BroadcastCause::threshold);
        } else {
          const double rr = last_neighbour(a) - last_[a];
          if (rr > tol_ && rr <= r_min(a) + tol_) expected.emplace_back(a, BroadcastCause::sync);
        }
      }
      std::vector<std::pair<Index, BroadcastCause>> got;
      if (r < in.rounds.size())
        for (const auto& b : in.rounds[r])
          got.emplace_back(b.agent, b.cause);
      if (got != expected) {
        std::ostringstream os;
        os << where.str() << "round " << r + 1 << ": expected";
        for (const auto& [a, c] : expected)
          os << " " << a << ":" << etopt::to_string(c);
        os << " | got";
        for (const auto& [a, c] : got)
          os << " " << a << ":" << etopt::to_string(c);
        rep.error(os.str());
      }
      if (r >= in.rounds.size()) break;
      for (const auto& b : in.rounds[r]) {
        if (fired_[b.agent]) rep.error(where.str() + "agent broadcast twice in one instant");
        if (b.cause == BroadcastCause::sync) ++rep.sync;
        if (b.cause == BroadcastCause::threshold) ++rep.cascade_threshold;
        apply(b, T, rep);
      }
      check_order(in.rounds[r], where.str(), rep);
      rep.max_round = std::max(rep.max_round, static_cast<int>(r + 1));
      update_rates();
    }
    predict();
  }
  void check_order(const std::vector<Broadcast>& round, const std::string& where,
                   ReplayReport& rep) const {
    for (std::size_t k = 1; k < round.size(); ++k)
      if (!(round[k - 1].agent < round[k].agent))
        rep.error(where + "round not in index order (real agents, then constraints)");
  }

  etopt::Problem p_;
  etopt::Trigger<double>::Params tp_;
  bool aug_;
  double tol_;
  double c_ = 0.0;
  Index n_ = 0, m_ = 0;
  Eigen::MatrixXd C_;
  Eigen::VectorXd d_;
  std::vector<std::vector<Index>> nb_;
  std::vector<double> z_, e_, s_, mag_, tilde_, last_, P_;
  std::vector<char> fired_;
  double tb_ = 0.0;
  std::size_t rate_changes_ = 0;
};

}  // namespace etopt_test
