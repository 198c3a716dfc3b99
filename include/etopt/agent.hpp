// etopt/agent.hpp - Agent<Plant, Observer>: one real agent of Algorithm 1.
//
// Optimisation layer: y_i with dy_i/dt = g_i(y~, mu~) [decentral.dynamic], constant between
// the broadcasts that change g_i, so y_i is a straight line between kinks; y~_i is its last
// broadcast value.
// Physical layer: the uncertain plant [dynamic] driven by the LADRC law [controller] through
// the extended state observer [e_definition], tracking y_i. Local state
//     s = [x_i, e^_i, ebar^_i, y_i],
// stepped by its own Boost.Odeint runge_kutta_dopri5 dense-output stepper. A change of g_i is
// a kink of the plant's input: set_rate() advances the stepper to the kink (dense output),
// then re-initialises it, so no step straddles a jump of the right-hand side.
// Exactly linear plants (Plant::linear() set) with IntegratorSettings::exact_linear are
// propagated in closed form instead (detail/linear_propagator.hpp): e^{A tau} applied through
// the closed loop's spectrum, precomputed per agent - three scalar exponentials per kink or
// query, no stepping.
// Algorithm 1's initialisation: y_i(0) = x_i(0), e^_i(0) = ebar^_i(0) = 0.
//
// Used by Driver, or on its own in a controller: set_rate() when a neighbour's broadcast
// changes g_i, broadcast() when the trigger fires, advance_to() / control() for the plant.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "etopt/detail/boxed.hpp"
#include "etopt/detail/broadcast_line.hpp"
#include "etopt/detail/linear_propagator.hpp"
#include "etopt/detail/odeint_dopri5.hpp"
#include "etopt/detail/prefetch.hpp"
#include "etopt/error.hpp"
#include "etopt/ladrc_observer.hpp"

namespace etopt {

/// Tolerances of the physical layer's adaptive stepper.
struct IntegratorSettings {
  double rel_tol = 1e-8;
  double abs_tol = 1e-10;
  double max_dt = 0.0;       ///< 0: no limit
  bool exact_linear = true;  ///< linear plants: closed-form propagation between kinks
  /// |x| above this is a divergence (numerical_failure); the Driver derives it from the
  /// problem unless DriverOptions::state_bound is set.
  double state_bound = std::numeric_limits<double>::infinity();
};

namespace detail {
template <class P, class = void>
struct has_linear : std::false_type {};
template <class P>
struct has_linear<P, std::void_t<decltype(std::declval<const P&>().linear())>> : std::true_type {};
template <class P, class O, class = void>
struct has_closed_loop : std::false_type {};
template <class P, class O>
struct has_closed_loop<P, O,
                       std::void_t<decltype(std::declval<const O&>().closed_loop(
                           std::declval<const P&>(), 0.0, 0.0, 0.0, 0.0, 0.0,
                           std::declval<double&>(), std::declval<double&>()))>> : std::true_type {};
/// The local closed loop's rates at (x, y, e^, ebar^): u by the control law, dx/dt by the
/// plant's truth, de^/dt and debar^/dt by the observer under that u - through the observer's
/// closed_loop() where it has one (the law substituted), else control() then derivatives().
/// Returns u. Agent::rhs and the monolithic baseline (bench/) evaluate the same arithmetic.
template <class Plant, class Observer>
double closed_loop_rates(const Plant& plant, const Observer& observer, double x, double y,
                         double ehat, double ebar, double t, double& dx, double& dehat,
                         double& debar) {
  if constexpr (has_closed_loop<Plant, Observer>::value) {
    const double u = observer.closed_loop(plant, x, y, ehat, ebar, t, dehat, debar);
    dx = plant.rate(x, u, t);
    return u;
  } else {
    const double u = observer.control(plant, y, ehat, ebar, t);
    dx = plant.rate(x, u, t);
    observer.derivatives(plant, x, y, ehat, ebar, u, t, dehat, debar);
    return u;
  }
}
template <class O, class = void>
struct has_ladrc_params : std::false_type {};
template <class O>
struct has_ladrc_params<O, std::void_t<decltype(std::declval<const O&>().params().alpha)>>
    : std::true_type {};
}  // namespace detail

template <class Plant, class Observer = LadrcObserver<double>>
class Agent {
 public:
  using State = std::array<double, 4>;  ///< x, e_hat, ebar_hat, y
  using PlantType = Plant;
  using ObserverType = Observer;

  Agent(std::string name, Plant plant, Observer observer, double x0)
      : line_(x0),
        name_(std::move(name)),
        state_{x0, 0.0, 0.0, x0},
        plant_(std::move(plant)),
        observer_(std::move(observer)) {
    if (!std::isfinite(x0))
      throw invalid_model(name_ + ": initial state x0 = " + std::to_string(x0) + " is not finite");
  }

  const std::string& name() const noexcept { return name_; }
  const Plant& plant() const noexcept { return plant_; }
  const Observer& observer() const noexcept { return observer_; }

  // ---- optimisation layer ---------------------------------------------------------------
  double y(double t) const noexcept { return line_.value(t); }
  /// g_i currently in force.
  double rate() const noexcept { return line_.rate(); }
  double rate_since() const noexcept { return line_.rate_since(); }
  double tilde() const noexcept { return line_.tilde(); }
  double error(double t) const noexcept { return line_.error(t); }
  double last_broadcast() const noexcept { return line_.last_broadcast(); }
  std::size_t broadcasts() const noexcept { return line_.broadcasts(); }
  double min_interval() const noexcept { return line_.min_interval(); }
  /// Broadcasts at t: y~ := y(t). Returns the value sent.
  double broadcast(double t) noexcept { return line_.broadcast(t); }
  /// The optimisation-layer line as a whole, and its restoration from such a copy (the
  /// driver's partitioned loop rolls back the instants it ran ahead).
  const detail::BroadcastLine<double>& line() const noexcept { return line_; }
  void restore_line(const detail::BroadcastLine<double>& line) noexcept { line_ = line; }

  /// Restarts the optimisation-layer line at (t, y) with zero slope; for drivers that
  /// integrate y elsewhere (the continuous baseline).
  void reset_line(double t, double y) noexcept { line_.reset(t, y); }

  /// dy/dt = g from t on. With the physical layer on, the kink of the plant's input at t is
  /// queued: the plant is advanced through its queued kinks lazily, by advance_to() (the
  /// physical layer never feeds back into y, so deferring it is exact). Kinks come in time
  /// order: t before the line's last change is refused (invalid_model).
  void set_rate(double t, double g) {
    if (!(t >= line_.rate_since())) {
      std::ostringstream os;
      os.precision(17);
      os << name_ << ": set_rate at t = " << t
         << ", before the last change of the rate at t = " << line_.rate_since()
         << "; expected kinks in time order";
      throw invalid_model(os.str());
    }
    line_.set_rate(t, g);
    if (physical_) {
      // Written in place: a braced temporary went through the stack (a failed store forwarding).
      Kink& k = pending_.emplace_back();
      k.t = t;
      k.y = line_.value(t);
      k.g = g;
    }
  }
  /// set_rate() without queueing a kink: for a caller that knows this agent's physical layer
  /// is off (the driver when the whole layer is), or that keeps the kinks {t, y(t), g} itself
  /// and advances the plant by advance_through() (the driver's kink log). The line only,
  /// without reading physical() on the agent's second cache line - one cold line less per
  /// rate change at n = 1e5.
  void set_line_rate(double t, double g) { line_.set_rate(t, g); }
  /// Kinks queued for the physical layer.
  std::size_t pending_kinks() const noexcept { return pending_.size(); }

  /// A kink of the plant's input: from t on, y = y_at + g (t' - t).
  struct Kink {
    double t, y, g;
  };
  using KinkQueue = std::vector<Kink>;
  /// Moves the queued kinks into `out` (whose old contents are dropped) and leaves this queue
  /// empty. The plant can then be advanced through them by advance_through(), on another
  /// thread, while set_rate() keeps queueing new kinks here: advance_through() touches only the
  /// physical layer's state, set_rate() only the broadcast line and this queue.
  void take_kinks(KinkQueue& out) noexcept {
    out.clear();
    out.swap(pending_);
  }
  // ---- physical layer -------------------------------------------------------------------
  /// Turns on the plant/observer simulation from time t0 (state as constructed).
  void enable_physical(const IntegratorSettings& settings, double t0 = 0.0) {
    settings_ = settings;
    physical_ = true;
    exact_ = false;
    pending_.clear();
    after_kink_ = false;
    kink_dt_ = 0.0;  // the first kink starts from the stepper's own step size
    py_ = line_.value(t0);
    pt_ = t0;
    pg_ = line_.rate();
    z_t_ = t0;
    if constexpr (detail::has_linear<Plant>::value && detail::has_ladrc_params<Observer>::value) {
      if (settings.exact_linear) {
        if (const auto lc = plant_.linear()) {
          const auto& op = observer_.params();
          if (auto prop = detail::LinearPropagator::make(lc->a, lc->b, lc->true_a, lc->true_b,
                                                         op.eps, op.k1, op.k2, op.alpha)) {
            propagator_.emplace(std::move(*prop));
            exact_ = true;
          }
        }
      }
    }
    if (exact_) return;
    stepper_.emplace(detail::make_dense_dopri5<State>(settings.abs_tol, settings.rel_tol,
                                                      settings.max_dt > 0 ? settings.max_dt : 0.0));
    stepper_->initialize(state_, t0, first_dt());
    started_ = true;
  }
  bool physical() const noexcept { return physical_; }
  /// True when the plant is propagated in closed form (exactly linear plant).
  bool exact() const noexcept { return exact_; }

  /// The local state at time t, which must not precede an earlier query: works through the
  /// queued kinks up to t (at each: advance with dense output, then restart the stepper with
  /// the new slope), then advances to t.
  const State& advance_to(double t) {
    if (!physical_) {
      state_ = {line_.value(t), 0.0, 0.0, line_.value(t)};
      return state_;
    }
    return advance_through(pending_, t);
  }

  /// The physical layer's part of advance_to(): works through the kinks of `kinks` up to t
  /// (removing them; they must be this agent's, in order, e.g. from take_kinks()) and advances
  /// the plant to t. Requires the physical layer on.
  const State& advance_through(KinkQueue& kinks, double t) {
    std::size_t k = 0;
    for (; k < kinks.size() && kinks[k].t <= t; ++k)
      apply_kink(kinks[k]);
    if (k == kinks.size()) {
      // A queue that grew past a few kinks (a burst) gives its memory back once drained, so
      // that n agents hold only the kinks really pending, not each one's largest burst.
      if (kinks.capacity() > 4)
        KinkQueue().swap(kinks);
      else
        kinks.clear();
    } else {
      kinks.erase(kinks.begin(), kinks.begin() + static_cast<std::ptrdiff_t>(k));
    }
    step_to(t);
    return state_;
  }
  /// advance_through() for kinks kept by the caller ([first, last): iterators to Kink, this
  /// agent's, in order, none after t; e.g. the Driver's kink log, which records them instead
  /// of set_rate()'s queue: set_line_rate() with the physical layer on, and {t, y(t), g}
  /// logged): the same operations as advance_to() on the queued kinks.
  template <class KinkIterator>
  const State& advance_through(KinkIterator first, KinkIterator last, double t) {
    apply_kinks(first, last);
    step_to(t);
    return state_;
  }
  /// advance_through() without the last advance: the plant is left at the last kink (for a
  /// caller that hands an agent its kinks in several pieces, then advances it to t).
  template <class KinkIterator>
  void apply_kinks(KinkIterator first, KinkIterator last) {
    for (; first != last; ++first)
      apply_kink(*first);
  }

  /// Cache hints for a loop that advances many agents in turn (Driver's batches): the physical
  /// part of this agent (its four cache lines), and - once that part is cached, a few agents
  /// later - the boxed propagator or stepper it points to. No effect on results.
  void prefetch_physical() const noexcept { detail::prefetch_lines(&py_, 4); }
  void prefetch_boxed() const noexcept {
    if (exact_)
      detail::prefetch_lines(&*propagator_, 4);  // its spectral part
    else if (stepper_)
      detail::prefetch_lines(&*stepper_, 4);
  }

  /// u = (alpha e^ - ebar^ - p(e^ + y) + p(y)) / b for a local state s at time t.
  double control(const State& s, double t) const {
    return observer_.control(plant_, s[3], s[1], s[2], t);
  }

  /// Right-hand side of the local closed loop with dy/dt = g.
  void rhs(const State& s, State& ds, double t, double g) const {
    detail::closed_loop_rates(plant_, observer_, s[0], s[3], s[1], s[2], t, ds[0], ds[1], ds[2]);
    ds[3] = g;
    ++rhs_evaluations_;
  }

  std::size_t rhs_evaluations() const noexcept { return rhs_evaluations_; }
  /// Accepted odeint steps, or closed-form propagations on the exact path.
  std::size_t steps() const noexcept { return steps_; }

  /// Replaces the physical state (e.g. the monolithic continuous baseline writes back here).
  void set_state(const State& s) noexcept { state_ = s; }
  const State& state() const noexcept { return state_; }

 private:
  struct System {
    const Agent* agent;
    void operator()(const State& s, State& ds, double t) const { agent->rhs(s, ds, t, agent->pg_); }
  };
  using Stepper = detail::DenseDopri5<State>;

  /// The plant's input y between its kinks.
  double phys_y(double t) const noexcept { return py_ + pg_ * (t - pt_); }

  /// One step of the dense-output stepper, with odeint's step, the right-hand side and the
  /// control law inlined into it (flatten): left to its heuristics, g++ keeps dopri5's stage
  /// loop out of line or not depending on the size of the right-hand side, and the step - a
  /// chain of dependent operations on four states - is ~1.35x slower as a call (W2, bench/).
  ETOPT_FLATTEN void odeint_step() { stepper_->do_step(System{this}); }

  /// Advances to a kink and continues from it with the new input line.
  void apply_kink(const Kink& kink) {
    step_to(kink.t);
    py_ = kink.y;
    pt_ = kink.t;
    pg_ = kink.g;
    state_[3] = py_;
    if (!exact_) restart_stepper(kink.t);
  }
  /// Advances state_ to t under the current input slope pg_ (no kink in between).
  void step_to(double t) {
    if (exact_) {
      if (t != z_t_) {
        const Eigen::Vector3d z0(state_[0], state_[1], state_[2]);
        const Eigen::Vector3d z =
            propagator_->propagate(z0, t - z_t_, phys_y(z_t_), phys_y(t), pg_);
        state_ = {z[0], z[1], z[2], phys_y(t)};
        z_t_ = t;
        ++steps_;
        check_finite(state_, t);
      }
      return;
    }
    try {
      while (stepper_->current_time() < t) {
        odeint_step();
        if (after_kink_) {
          kink_dt_ = stepper_->current_time_step();
          after_kink_ = false;
        }
        ++steps_;
        check_finite(stepper_->current_state(), stepper_->current_time());
      }
    } catch (const boost::numeric::odeint::odeint_error& e) {
      std::ostringstream os;
      os.precision(17);
      os << name_ << ": the stepper cannot make progress near t = " << stepper_->current_time()
         << " (" << e.what() << "); likely cause: eps = " << observer_.eps()
         << " too small for the tolerances or max_dt";
      throw numerical_failure(os.str(), name_, stepper_->current_time());
    }
    if (t == stepper_->current_time())
      state_ = stepper_->current_state();
    else
      stepper_->calc_state(t, state_);
    state_[3] = phys_y(t);
  }

  /// The first step tried: eps / 10, at most max_dt (computed, not stored: an agent stays
  /// six cache lines).
  double first_dt() const noexcept {
    const double dt = 0.1 * observer_.eps();
    return settings_.max_dt > 0 && dt > settings_.max_dt ? settings_.max_dt : dt;
  }
  /// Restarts the stepper at a kink at t. The first step tries the size that the step-size law
  /// proposed after the first step of the previous kink (where its error was measured on the
  /// same kind of transient: the kink excites the observer error at the time scale eps), not the
  /// size it had grown to by the end of the interval - which the law would reject and shrink,
  /// one wasted step per kink (W2: 43 250 rejected steps for 43 070 kinks before).
  void restart_stepper(double t) {
    stepper_->initialize(state_, t, kink_dt_ > 0 ? kink_dt_ : next_dt());
    after_kink_ = true;
  }
  double next_dt() const {
    double dt = started_ ? stepper_->current_time_step() : first_dt();
    if (!(dt > 0) || !std::isfinite(dt)) dt = first_dt();
    return dt;
  }
  /// Called after every step or propagation: the test inline (four finiteness tests and the
  /// bound, ~6 % of W2's exact path while it was a call), the report out of line.
  void check_finite(const State& s, double t) const {
    if (!(std::isfinite(s[0]) && std::isfinite(s[1]) && std::isfinite(s[2]) &&
          std::isfinite(s[3]) && !(std::abs(s[0]) > settings_.state_bound)))
      report_bad_state(s, t);
  }
  [[noreturn]] void report_bad_state(const State& s, double t) const {
    std::ostringstream os;
    os.precision(17);
    for (double v : s)
      if (!std::isfinite(v)) {
        os << name_ << ": non-finite physical state at t = " << t << " (x = " << s[0]
           << ", e_hat = " << s[1] << ", ebar_hat = " << s[2]
           << "); likely cause: eps too small for the step size, or an unstable plant";
        throw numerical_failure(os.str(), name_, t);
      }
    os << name_ << ": the plant state x = " << s[0] << " at t = " << t
       << " exceeds the divergence bound " << settings_.state_bound
       << "; likely cause: the observer cannot keep this plant tracking y (eps too large, or "
          "the uncertainty too large for the nominal model), or y itself diverges (gamma too "
          "large for the costs' curvature)";
    throw numerical_failure(os.str(), name_, t);
  }

  // Hot members first (the optimisation layer touches only these); the steppers live on
  // the heap so that an agent stays a few cache lines. The physical layer's members start on
  // a cache line of their own: a worker thread writes them while the optimisation layer
  // writes line_ and pending_ (Driver's batches), and a shared line would ping-pong.
  detail::BroadcastLine<double> line_;
  KinkQueue pending_;
  bool physical_ = false;
  std::string name_;  // read-only after construction: shares the optimisation layer's lines
  // The physical part, ordered by path: the exact path's step reads the first two lines only
  // (input line, state, flags, propagator, step count, settings' bound), the odeint path also
  // the last two (stepper, plant, observer). At n = 1e5 every line is a DRAM miss per step.
  alignas(64) double py_ = 0.0;
  double pt_ = 0.0, pg_ = 0.0;  ///< the physical layer's input line (py_ at pt_, slope pg_)
  double z_t_ = 0.0;            ///< time of state_ on the exact path
  State state_;
  bool started_ = false;
  bool exact_ = false;
  bool after_kink_ = false;  ///< no step since the last restart at a kink
  detail::Boxed<detail::LinearPropagator> propagator_;
  std::size_t steps_ = 0;
  IntegratorSettings settings_;
  detail::Boxed<Stepper> stepper_;
  double kink_dt_ = 0.0;  ///< the step size proposed after the first step after a kink
  mutable std::size_t rhs_evaluations_ = 0;
  Plant plant_;
  Observer observer_;
};

}  // namespace etopt
