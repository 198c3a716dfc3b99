// etopt/trigger.hpp - who broadcasts when: the trigger rules of ALGORITHM.md section 4.
//
// Agents a = 0..n-1 are real (state y_a, signal s_a = g_a), a = n..n+m-1 virtual (state mu_l,
// signal s_a = C_l y~ - d_l). e_a = state - broadcast value.
//
// Threshold family (decentralized, absolute, mixed): agent a fires when
//     |e_a| >= c + beta_a |s_a|   and   e_a != 0                    (rule (ii), tie rule)
//   decentralized: c = 0, beta = gamma          [decental.trigger] with ERRATUM 1
//   mixed:         c = threshold, beta = gamma
//   absolute:      c = threshold, beta = 0
//   form paper_literal: beta = sqrt(gamma)   (the printed e^2 >= gamma g^2)
// plus the synchronisation rule (i): event_tol < r_a <= r_min_a + event_tol, where r_a is the
// latest neighbour broadcast minus a's own latest broadcast (right limit at the instant).
// With s frozen between broadcasts e_a(t) = e_a(t0) + s_a (t - t0), so the threshold root has
// a closed form; the driver still locates it by bisection and uses the closed form only as
// the bracket's centre.
//
// centralized [central.trigger]: every agent broadcasts when
//     (2 + M_hi)/kappa ||e_y||^2 + 3/(2 kappa) ||e_mu||^2 >= h,   e != 0,
//     h = (1 - 2 kappa) ||C y^ - d||^2 + (M_lo - (5 + 3 M_hi) kappa / 2) ||g(y^, mu^)||^2.
// periodic: every agent broadcasts every `period`. continuous: y~ = y (no events).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "etopt/error.hpp"
#include "etopt/graph.hpp"

namespace etopt {

enum class TriggerRule { decentralized, centralized, continuous, periodic, absolute, mixed };
enum class TriggerForm { proof, paper_literal };
enum class BroadcastCause : std::uint8_t { init, threshold, sync, periodic, central, scenario };

inline const char* to_string(BroadcastCause c) noexcept {
  switch (c) {
    case BroadcastCause::init:
      return "init";
    case BroadcastCause::threshold:
      return "threshold";
    case BroadcastCause::sync:
      return "sync";
    case BroadcastCause::periodic:
      return "periodic";
    case BroadcastCause::central:
      return "central";
    case BroadcastCause::scenario:
      return "scenario";
  }
  return "?";
}

inline const char* to_string(TriggerRule r) noexcept {
  switch (r) {
    case TriggerRule::decentralized:
      return "decentralized";
    case TriggerRule::centralized:
      return "centralized";
    case TriggerRule::continuous:
      return "continuous";
    case TriggerRule::periodic:
      return "periodic";
    case TriggerRule::absolute:
      return "absolute";
    case TriggerRule::mixed:
      return "mixed";
  }
  return "?";
}

template <class Scalar = double>
class Trigger {
 public:
  struct Params {
    TriggerRule rule = TriggerRule::decentralized;
    TriggerForm form = TriggerForm::proof;
    std::vector<Scalar> gamma;  ///< one per agent, real then virtual (n + m)
    std::vector<Scalar> r_min;  ///< one per agent (n + m)
    Scalar threshold = 0;       ///< c_abs of the absolute / mixed rules
    Scalar kappa = 0;           ///< centralized rule
    Scalar period = 0;          ///< periodic rule
  };

  /// The parameters `auto` gives (CONFIG.md): gamma = 0.9 x admissible bound for every agent,
  /// r_min = 0.5 x gamma, kappa = 0.5 x admissible bound, period 0.01.
  static Params automatic(TriggerRule rule, Index agents, Scalar gamma_bound, Scalar kappa_bound) {
    Params p;
    p.rule = rule;
    p.gamma.assign(static_cast<std::size_t>(agents), Scalar(0.9) * gamma_bound);
    p.r_min.assign(static_cast<std::size_t>(agents), Scalar(0.45) * gamma_bound);
    p.kappa = Scalar(0.5) * kappa_bound;
    p.period = Scalar(0.01);
    return p;
  }

  Trigger() = default;
  /// Validates the parameters for `agents` = n + m agents; names (optional) are used in messages.
  Trigger(Params p, Index agents, const std::vector<std::string>& names = {}) : p_(std::move(p)) {
    auto name = [&](Index a) {
      return a < static_cast<Index>(names.size()) ? names[static_cast<std::size_t>(a)]
                                                  : "agent " + std::to_string(a);
    };
    auto fail = [](const std::string& s) { throw invalid_model(s); };
    const bool family = uses_threshold_family();
    if (family) {
      if (static_cast<Index>(p_.gamma.size()) != agents ||
          static_cast<Index>(p_.r_min.size()) != agents)
        fail("trigger: gamma and r_min need one value per agent and constraint (" +
             std::to_string(agents) + "), got " + std::to_string(p_.gamma.size()) + " and " +
             std::to_string(p_.r_min.size()));
      for (Index a = 0; a < agents; ++a) {
        const Scalar g = p_.gamma[static_cast<std::size_t>(a)],
                     r = p_.r_min[static_cast<std::size_t>(a)];
        if (!(std::isfinite(g) && g > 0))
          fail("trigger: gamma of " + name(a) + " = " + str(g) + " must be finite and > 0");
        if (!(std::isfinite(r) && r > 0 && r < g))
          fail("trigger: r_min of " + name(a) + " = " + str(r) +
               " must satisfy 0 < r_min < gamma = " + str(g));
      }
      if (p_.rule != TriggerRule::decentralized &&
          !(std::isfinite(p_.threshold) && p_.threshold >= 0))
        fail("trigger: threshold = " + str(p_.threshold) + " must be finite and >= 0");
      if (p_.rule == TriggerRule::absolute && !(p_.threshold > 0))
        fail("trigger: the absolute rule needs threshold > 0, got " + str(p_.threshold));
    }
    if (p_.rule == TriggerRule::centralized &&
        !(std::isfinite(p_.kappa) && p_.kappa > 0 && p_.kappa < Scalar(0.5)))
      fail("trigger: kappa = " + str(p_.kappa) + " must satisfy 0 < kappa < 1/2");
    if (p_.rule == TriggerRule::periodic && !(std::isfinite(p_.period) && p_.period > 0))
      fail("trigger: period = " + str(p_.period) + " must be finite and > 0");
    beta_.resize(p_.gamma.size());
    for (std::size_t a = 0; a < p_.gamma.size(); ++a)
      beta_[a] =
          p_.rule == TriggerRule::absolute
              ? Scalar(0)
              : (p_.form == TriggerForm::paper_literal ? std::sqrt(p_.gamma[a]) : p_.gamma[a]);
    c_ = (p_.rule == TriggerRule::absolute || p_.rule == TriggerRule::mixed) ? p_.threshold
                                                                             : Scalar(0);
  }

  const Params& params() const noexcept { return p_; }
  TriggerRule rule() const noexcept { return p_.rule; }
  /// decentralized, absolute and mixed: per-agent threshold rule (ii) plus sync rule (i).
  bool uses_threshold_family() const noexcept {
    return p_.rule == TriggerRule::decentralized || p_.rule == TriggerRule::absolute ||
           p_.rule == TriggerRule::mixed;
  }
  Scalar gamma(Index a) const { return p_.gamma[static_cast<std::size_t>(a)]; }
  Scalar r_min(Index a) const { return p_.r_min[static_cast<std::size_t>(a)]; }

  /// Agent a's own constants of rules (i) and (ii): beta_a of the threshold c + beta_a |s| and
  /// r_min_a. The rules below take them by value too, for a caller that keeps them next to the
  /// agent's other per-broadcast data (the driver: one cache line per agent at n = 1e5).
  struct Local {
    Scalar beta = 0, r_min = 0;
  };
  Local local(Index a) const {
    const auto k = static_cast<std::size_t>(a);
    return {k < beta_.size() ? beta_[k] : Scalar(0), k < p_.r_min.size() ? p_.r_min[k] : Scalar(0)};
  }

  /// Threshold c + beta_a |s| of rule (ii).
  Scalar threshold(Index a, Scalar s) const { return threshold(local(a), s); }
  Scalar threshold(const Local& k, Scalar s) const { return c_ + k.beta * std::abs(s); }
  /// Rule (ii) with the tie rule: |e| >= threshold and e != 0.
  bool fires(Index a, Scalar e, Scalar s) const { return fires(local(a), e, s); }
  bool fires(const Local& k, Scalar e, Scalar s) const {
    return e != 0 && std::abs(e) >= threshold(k, s);
  }
  /// Rule (i): event_tol < r <= r_min_a + event_tol.
  bool sync_fires(Index a, Scalar r, Scalar event_tol) const {
    return sync_fires(local(a), r, event_tol);
  }
  bool sync_fires(const Local& k, Scalar r, Scalar event_tol) const {
    return r > event_tol && r <= k.r_min + event_tol;
  }
  /// Closed form of rule (ii): the smallest tau >= 0 with |e0 + s tau| >= threshold (and
  /// e != 0), +inf if it never fires while s stays constant.
  Scalar closed_form_root(Index a, Scalar e0, Scalar s) const {
    return closed_form_root(local(a), e0, s);
  }
  Scalar closed_form_root(const Local& k, Scalar e0, Scalar s) const {
    const Scalar thr = threshold(k, s);
    if (fires(k, e0, s)) return 0;
    if (s == 0) return std::numeric_limits<Scalar>::infinity();
    const Scalar as = std::abs(s);
    // e moves towards sign(s); if e0 is on the other side it first crosses zero.
    const Scalar ae = std::abs(e0);
    const bool same_side = e0 == 0 || (e0 > 0) == (s > 0);
    const Scalar tau = same_side ? (thr - ae) / as : (ae + thr) / as;
    return tau > 0 ? tau : Scalar(0);
  }

  /// Centralized rule: coefficient of tau^2 on the left-hand side and h, given ||g||^2 and
  /// ||C y^ - d||^2 at the last (common) broadcast: the rule fires at tau = sqrt(h / A).
  struct Central {
    Scalar A, h;
  };
  Central central(Scalar g2, Scalar r2, Scalar M_lo, Scalar M_hi) const {
    const Scalar k = p_.kappa;
    const Scalar A = (2 + M_hi) / k * g2 + Scalar(1.5) / k * r2;
    const Scalar h = (1 - 2 * k) * r2 + (M_lo - (5 + 3 * M_hi) * k / 2) * g2;
    return {A, h};
  }

 private:
  static std::string str(Scalar v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }

  Params p_;
  std::vector<Scalar> beta_;
  Scalar c_ = 0;
};

}  // namespace etopt
