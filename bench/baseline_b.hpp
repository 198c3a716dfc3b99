// bench/baseline_b.hpp - baseline B of issue 5: the design to beat.
//
// How a researcher usually codes Algorithm 1: ONE Boost.Odeint system holding every agent's
// state,
//     z = [y_1..y_n, mu_1..mu_m, (x_i, e^_i, ebar^_i) for i = 1..n]   (physical layer on)
//     z = [y_1..y_n, mu_1..mu_m]                                       (physical layer off)
// integrated by one runge_kutta_dopri5 dense-output stepper over std::vector<double>.
// y and mu are held as their broadcast value plus the measurement error, z_a = e_a with
// y_a = y~_a + e_a (de_a/dt = rate, e_a := 0 at a broadcast): computing e = y - y~ from an
// integrated y cancels (y ~ 1, e ~ gamma |g| ~ 1e-6 near convergence), which moves roots by
// ulp(y) / |g| > event_tol and splits the mathematically simultaneous roots of uniform gamma
// into separate instants, so B would not reproduce the driver's sequence. After
// every step all n + m trigger functions are checked at the step's end; if any fires, the
// earliest instant is found by bisection on the dense output (calc_state of the whole
// vector), the broadcasts of that instant are processed, every rate is recomputed from
// scratch and the stepper is restarted there (initialize). So every broadcast costs O(n + m)
// work at least, and every agent takes the step size of the stiffest one: what
// ARCHITECTURE.md says never to do, kept here only as the reference to beat.
//
// Trigger semantics are those of the decentralized rule (ALGORITHM.md 4.1) with any
// per-agent gamma_a, r_min_a (heterogeneous or uniform):
//  - rule (ii): |e_a| >= gamma_a |s_a| and e_a != 0 (Trigger::fires), s = g_i or C_l y~ - d_l;
//  - the instant T is the `hi` end of a bisection down to event_tol / 64 (as the driver's);
//    every agent whose rule holds at T or at T + event_tol (right limit, e + s event_tol)
//    broadcasts at T (round 1);
//  - rounds: after each round all rates are recomputed; every agent that has not broadcast at
//    T is re-tested with rule (ii) (right limit) and, if a G^a-neighbour broadcast at T, with
//    the sync rule (i): event_tol < T - last_a <= r_min_a + event_tol; to a fixed point;
//  - broadcasts are reported in round order, by index within a round (real before virtual).
// Only the decentralized (threshold-family, c = 0) rule is implemented; no scenario changes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <etopt/detail/odeint_dopri5.hpp>
#include <etopt/etopt.hpp>

namespace etopt_bench {

template <class Plant, class Observer = etopt::LadrcObserver<double>>
class BaselineB {
 public:
  using AgentType = etopt::Agent<Plant, Observer>;
  using State = std::vector<double>;
  using Index = etopt::Index;

  struct Options {
    bool physical = true;
    bool augmented = true;
    etopt::IntegratorSettings integrator;
    double event_tol = 1e-12;
  };

  /// problem, graph and trigger must outlive the baseline; plants, observers and x0 are
  /// copied from the agents.
  BaselineB(const etopt::Problem& problem, const etopt::Graph& graph,
            const etopt::Trigger<double>& trigger, const std::vector<AgentType>& agents,
            Options options)
      : problem_(problem),
        trigger_(trigger),
        aug_(graph, problem.C()),
        options_(options),
        n_(problem.n()),
        m_(problem.m()) {
    if (trigger.rule() != etopt::TriggerRule::decentralized)
      throw etopt::invalid_model("baseline B implements the decentralized rule only");
    const auto& C = problem.C();
    rows_.resize(static_cast<std::size_t>(m_));
    cols_.resize(static_cast<std::size_t>(n_));
    for (Index l = 0; l < m_; ++l)
      for (etopt::SparseMatrix::InnerIterator it(C, l); it; ++it)
        if (it.value() != 0.0) {
          rows_[static_cast<std::size_t>(l)].push_back({it.col(), it.value()});
          cols_[static_cast<std::size_t>(it.col())].push_back({l, it.value()});
        }
    d_.assign(problem.d().data(), problem.d().data() + m_);
    for (const auto& a : agents) {
      plants_.push_back(a.plant());
      observers_.push_back(a.observer());
      x0_.push_back(a.state()[0]);
    }
  }

  /// Runs from 0 to t_end, calling on_broadcast(const etopt::Broadcast&) for every broadcast.
  template <class OnBroadcast>
  void run(double t_end, OnBroadcast&& on_broadcast) {
    namespace odeint = boost::numeric::odeint;
    const std::size_t nm = static_cast<std::size_t>(n_ + m_);
    const std::size_t size = nm + (options_.physical ? 3 * static_cast<std::size_t>(n_) : 0);
    z_.assign(size, 0.0);
    tmp_.assign(size, 0.0);
    tilde_.assign(nm, 0.0);
    for (Index i = 0; i < n_; ++i) {
      tilde_[static_cast<std::size_t>(i)] = x0_[static_cast<std::size_t>(i)];
      if (options_.physical)
        z_[nm + 3 * static_cast<std::size_t>(i)] = x0_[static_cast<std::size_t>(i)];
    }
    last_.assign(nm, 0.0);
    rate_.assign(nm, 0.0);
    resid_.assign(static_cast<std::size_t>(m_), 0.0);
    fired_.assign(nm, 0);
    neighbour_fired_.assign(nm, 0);
    cause_.assign(nm, etopt::BroadcastCause::threshold);
    instant_ = 0;
    broadcasts_ = 0;
    steps_ = 0;

    // Algorithm 1: everybody broadcasts at t = 0 (cause init).
    for (std::size_t a = 0; a < nm; ++a) {
      ++broadcasts_;
      on_broadcast(etopt::Broadcast{0.0, static_cast<Index>(a), static_cast<Index>(a) >= n_,
                                    etopt::BroadcastCause::init, tilde_[a], 1});
    }
    compute_rates();

    const auto& is = options_.integrator;
    using Stepper =
        typename odeint::result_of::make_dense_output<odeint::runge_kutta_dopri5<State>>::type;
    Stepper stepper = is.max_dt > 0
                          ? odeint::make_dense_output(is.abs_tol, is.rel_tol, is.max_dt,
                                                      odeint::runge_kutta_dopri5<State>())
                          : odeint::make_dense_output(is.abs_tol, is.rel_tol,
                                                      odeint::runge_kutta_dopri5<State>());
    double dt = 1e-3;
    if (options_.physical)
      for (const auto& o : observers_)
        dt = std::min(dt, 0.1 * o.eps());
    stepper.initialize(z_, 0.0, dt);
    const auto sys = [this](const State& z, State& dz, double t) { rhs(z, dz, t); };
    const double target = options_.event_tol / 64.0;

    while (stepper.current_time() < t_end) {
      stepper.do_step(sys);
      ++steps_;
      if (!any_fires(stepper.current_state())) continue;
      double lo = stepper.previous_time(), hi = stepper.current_time();
      while (hi - lo > target) {
        const double mid = lo + 0.5 * (hi - lo);
        if (mid <= lo || mid >= hi) break;
        stepper.calc_state(mid, tmp_);
        if (any_fires(tmp_))
          hi = mid;
        else
          lo = mid;
      }
      if (hi > t_end) break;
      if (hi == stepper.current_time())
        z_ = stepper.current_state();
      else
        stepper.calc_state(hi, z_);
      instant(hi, on_broadcast);
      // keep the step the controller had reached, but never past t_end (with the physical
      // layer off the error estimate is 0 and the step grows by 5x per step until it overflows)
      stepper.initialize(z_, hi,
                         std::min(stepper.current_time_step(), std::max(t_end - hi, target)));
    }
    if (stepper.current_time() > t_end) {
      stepper.calc_state(t_end, z_);
    } else {
      z_ = stepper.current_state();
    }
    for (std::size_t a = 0; a < nm; ++a)
      z_[a] += tilde_[a];
  }

  std::size_t broadcasts_total() const noexcept { return broadcasts_; }
  std::size_t steps() const noexcept { return steps_; }
  std::size_t rhs_evaluations() const noexcept { return rhs_evaluations_; }
  /// Final state (at t_end): y_i = state()[i], mu_l = state()[n + l], then x, e^, ebar^.
  const State& state() const noexcept { return z_; }

 private:
  struct Entry {
    Index index;
    double coef;
  };

  void rhs(const State& z, State& dz, double t) {
    ++rhs_evaluations_;
    const std::size_t nm = static_cast<std::size_t>(n_ + m_);
    for (std::size_t a = 0; a < nm; ++a)
      dz[a] = rate_[a];
    if (!options_.physical) return;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n_); ++i) {
      const std::size_t b = nm + 3 * i;
      const Plant& p = plants_[i];
      const Observer& o = observers_[i];
      const double y = tilde_[i] + z[i], x = z[b], eh = z[b + 1], eb = z[b + 2];
      etopt::detail::closed_loop_rates(p, o, x, y, eh, eb, t, dz[b], dz[b + 1], dz[b + 2]);
    }
  }

  /// Residuals C_l y~ - d_l and every rate g_i, recomputed from the broadcast values.
  void compute_rates() {
    for (Index l = 0; l < m_; ++l) {
      double r = -d_[static_cast<std::size_t>(l)];
      for (const auto& e : rows_[static_cast<std::size_t>(l)])
        r += e.coef * tilde_[static_cast<std::size_t>(e.index)];
      resid_[static_cast<std::size_t>(l)] = r;
      rate_[static_cast<std::size_t>(n_ + l)] = r;
    }
    for (Index i = 0; i < n_; ++i) {
      double g = -problem_.grad(i, tilde_[static_cast<std::size_t>(i)]);
      for (const auto& e : cols_[static_cast<std::size_t>(i)]) {
        const auto l = static_cast<std::size_t>(e.index);
        if (options_.augmented) g -= e.coef * resid_[l];
        g -= e.coef * tilde_[static_cast<std::size_t>(n_) + l];
      }
      rate_[static_cast<std::size_t>(i)] = g;
    }
  }

  bool any_fires(const State& z) const {
    const std::size_t nm = static_cast<std::size_t>(n_ + m_);
    for (std::size_t a = 0; a < nm; ++a)
      if (trigger_.fires(static_cast<Index>(a), z[a], rate_[a])) return true;
    return false;
  }
  /// Rule (ii) at T as a right limit.
  bool threshold_fires(std::size_t a) const {
    const double e = z_[a], s = rate_[a];
    const auto id = static_cast<Index>(a);
    return trigger_.fires(id, e, s) || trigger_.fires(id, e + s * options_.event_tol, s);
  }

  template <class OnBroadcast>
  void instant(double T, OnBroadcast& on_broadcast) {
    ++instant_;
    const std::size_t nm = static_cast<std::size_t>(n_ + m_);
    const double tol = options_.event_tol;
    firing_.clear();
    for (std::size_t a = 0; a < nm; ++a)
      if (threshold_fires(a)) {
        cause_[a] = etopt::BroadcastCause::threshold;
        firing_.push_back(a);
      }
    int round = 0;
    while (!firing_.empty()) {
      ++round;
      for (std::size_t a : firing_) {
        tilde_[a] += z_[a];
        z_[a] = 0.0;
        last_[a] = T;
        fired_[a] = instant_;
        ++broadcasts_;
        on_broadcast(etopt::Broadcast{T, static_cast<Index>(a), static_cast<Index>(a) >= n_,
                                      cause_[a], tilde_[a], round});
        for (Index b : aug_.neighbours(static_cast<Index>(a)))
          neighbour_fired_[static_cast<std::size_t>(b)] = instant_;
      }
      compute_rates();
      next_.clear();
      for (std::size_t c = 0; c < nm; ++c) {
        if (fired_[c] == instant_) continue;
        if (threshold_fires(c)) {
          cause_[c] = etopt::BroadcastCause::threshold;
          next_.push_back(c);
        } else if (neighbour_fired_[c] == instant_ &&
                   trigger_.sync_fires(static_cast<Index>(c), T - last_[c], tol)) {
          cause_[c] = etopt::BroadcastCause::sync;
          next_.push_back(c);
        }
      }
      firing_.swap(next_);
    }
  }

  const etopt::Problem& problem_;
  const etopt::Trigger<double>& trigger_;
  etopt::AugmentedGraph aug_;
  Options options_;
  Index n_, m_;
  std::vector<std::vector<Entry>> rows_, cols_;
  std::vector<double> d_;
  std::vector<Plant> plants_;
  std::vector<Observer> observers_;
  std::vector<double> x0_;

  State z_, tmp_;
  std::vector<double> tilde_, last_, rate_, resid_;
  std::vector<std::size_t> fired_, neighbour_fired_;
  std::vector<etopt::BroadcastCause> cause_;
  std::vector<std::size_t> firing_, next_;
  std::size_t instant_ = 0, broadcasts_ = 0, steps_ = 0, rhs_evaluations_ = 0;
};

}  // namespace etopt_bench
