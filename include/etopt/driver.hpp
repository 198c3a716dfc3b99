// etopt/driver.hpp - the simulation driver of Algorithm 1.
//
// Two layers, one-way coupling (ARCHITECTURE.md):
// - the optimisation layer (y, mu) is a discrete-event system: its right-hand side depends on
//   broadcast values only, so y and mu are straight lines between broadcasts and trigger
//   instants are roots of functions that are piecewise linear in t. Each agent's next instant
//   is located by bisection (bracketed around the closed-form prediction, or by marching when
//   no prediction is available) to DriverOptions::event_tol and kept in an event queue
//   (detail/event_tree.hpp);
// - the physical layer is n independent small ODEs (Agent): a broadcast that changes g_i is a
//   kink of agent i's input, logged and worked off in batches (on workers with
//   DriverOptions::threads > 1): only that agent's stepper is stopped (dense output) and
//   restarted. Agents that nothing touches are not stepped until a sample needs them.
// A broadcast by agent j costs work proportional to the agents whose g it changes (the rows
// of j and their members) - never O(n) unless a row has O(n) members. Residuals C_l y~ - d_l
// are kept incrementally and recomputed exactly after |row| incremental updates.
//
// Instant semantics (ALGORITHM.md 4.1): at t* every agent whose rule fires broadcasts; g is
// recomputed for the affected agents; rule (ii) and the sync rule (i) are re-tested for the
// agents that did not broadcast yet at t*, and so on to a fixed point (each agent broadcasts
// at most once per instant). Broadcasts are reported in round order, real agents before
// virtual ones, each in index order, with their cause.
//
// The continuous baseline (gamma = 0) has no events: it integrates y, mu and every agent's
// physical state as one ODE (the only monolithic path, by nature of the rule).
//
// The library does no I/O: results reach the caller through an observer with
//   on_sample(double t, SampleView& view)    at every output time (view.agent(i) is lazy)
//   on_broadcast(const Broadcast& b)         every broadcast, in order
//   on_warning(const std::string& text)      model warnings (once, at the start of run)
//   on_scenario(double t, SampleView& view, const ScenarioChange& c)  just before a change
// Derive from NullObserver and hide what you need.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "etopt/agent.hpp"
#include "etopt/cost.hpp"
#include "etopt/detail/event_tree.hpp"
#include "etopt/detail/grid.hpp"
#include "etopt/detail/odeint_dopri5.hpp"
#include "etopt/detail/prefetch.hpp"
#include "etopt/detail/sweep_sort.hpp"
#include "etopt/detail/thread_pool.hpp"
#include "etopt/error.hpp"
#include "etopt/graph.hpp"
#include "etopt/ladrc_observer.hpp"
#include "etopt/problem.hpp"
#include "etopt/trigger.hpp"
#include "etopt/virtual_agent.hpp"

namespace etopt {

enum class Lagrangian { augmented, regular };

struct DriverOptions {
  Lagrangian lagrangian = Lagrangian::augmented;
  bool physical = true;               ///< false: optimisation layer only
  bool require_compatibility = true;  ///< false: an incompatible C is a warning, not an error
  IntegratorSettings integrator;      ///< the physical layer's tolerances
  double event_tol = 1e-12;           ///< trigger instants are located to this many seconds
  bool predict_roots = true;          ///< false: bracket by marching only (pure bisection)
  /// |y|, |x| above this end the run as a divergence. 0: 1e6 (1 + max|x*| + max|x0|).
  double state_bound = 0.0;
  /// More broadcasts of one agent than this per unit time end the run (a Zeno symptom, e.g.
  /// under the absolute / mixed rules). 0: automatic (max(1e4, 100 / min r_min, 4 / period));
  /// negative: no limit.
  double max_broadcast_rate = 0.0;
  /// The physical layer on this many threads (same results for any value): the plants' logged
  /// kinks are worked off by threads - 1 workers while the optimisation layer goes on; and with
  /// 2 or more, the partitioned loop (`partition`) runs two parts of the problem side by side.
  int threads = 1;
  /// The partitioned loop (driver.hpp, "the partitioned loop"; same results either way):
  /// automatic - with threads >= 2 where the problem splits and has 4096 or more agents and
  /// constraints; off - never; always - with threads >= 2 wherever the problem splits (for
  /// tests and comparisons).
  enum class Partition { automatic, off, always } partition = Partition::automatic;
  /// Logged plant kinks before a forced catch-up (values above 2^32 - 1 act as 2^32 - 1).
  /// 0 (the default): automatic - 65 536, or 4 per agent whose plant is propagated in closed
  /// form where that is more (n > 16 384: a batch then meets each such plant ~4 times instead
  /// of less than once, 11 % fewer cache misses per broadcast on W3 at n = 1e5, bench/README.md;
  /// ~300 more bytes per agent). Results do not depend on the budget.
  std::size_t kink_budget = 0;
  /// Logged kinks of one agent before a forced catch-up: on dense problems, where every agent
  /// kinks at every instant, this (not kink_budget) bounds the log between samples. Values
  /// above 65535 act as 65535.
  std::size_t agent_kink_budget = 64;
};

/// One broadcast: agent index a (real: a < n, virtual: a = n + l), its cause and value.
struct Broadcast {
  double t;
  Index agent;
  bool is_virtual;
  BroadcastCause cause;
  double value;
  int round;  ///< cascade round within the instant, from 1
};

/// What a sample shows of one real agent.
struct AgentSample {
  double x, y, y_tilde, u, e_hat, ebar_hat;
};

/// A timed change (ALGORITHM.md 4.5).
struct ScenarioChange {
  enum class Kind { rhs_value, rhs_scale, cost, disconnect };
  double at = 0.0;
  Kind kind = Kind::rhs_value;
  Index index = 0;            ///< constraint (rhs_*) or agent (cost)
  double value = 0.0;         ///< new raw rhs, or the scale factor
  std::optional<Cost> cost;   ///< the new cost (cost)
  std::vector<Index> agents;  ///< leaving agents (disconnect)
  std::string label;          ///< for messages, e.g. "scenario[2] (t = 4)"

  static ScenarioChange rhs_value(double at, Index l, double v) {
    ScenarioChange c;
    c.at = at, c.kind = Kind::rhs_value, c.index = l, c.value = v;
    return c;
  }
  static ScenarioChange rhs_scale(double at, Index l, double s) {
    ScenarioChange c;
    c.at = at, c.kind = Kind::rhs_scale, c.index = l, c.value = s;
    return c;
  }
  static ScenarioChange cost_change(double at, Index i, Cost cost) {
    ScenarioChange c;
    c.at = at, c.kind = Kind::cost, c.index = i, c.cost = std::move(cost);
    return c;
  }
  static ScenarioChange disconnect(double at, std::vector<Index> agents) {
    ScenarioChange c;
    c.at = at, c.kind = Kind::disconnect, c.agents = std::move(agents);
    return c;
  }
};

/// The state at a sample or scenario time. agent(i) advances agent i lazily.
class SampleView {
 public:
  virtual ~SampleView() = default;
  virtual double time() const = 0;
  virtual Index n() const = 0;
  virtual Index m() const = 0;
  virtual AgentSample agent(Index i) = 0;
  virtual double mu(Index l) const = 0;
  virtual double mu_tilde(Index l) const = 0;
  virtual bool agent_active(Index i) const = 0;
};

/// What the partitioned loop did in a Driver's runs so far (Driver::partition_stats()): it runs
/// with DriverOptions::threads >= 2 on problems whose slots split into two lanes with little
/// between them (threshold-family rules, no timed changes left; see driver.hpp).
struct PartitionStats {
  std::size_t runs = 0;            ///< run() calls that used it
  std::size_t phases = 0;          ///< the two lanes side by side
  std::size_t lane_instants = 0;   ///< instants the lanes ran
  std::size_t kept_instants = 0;   ///< of them committed (the rest were rolled back)
  std::size_t whole_instants = 0;  ///< instants on the whole queue between phases
  std::size_t recuts = 0;          ///< moves of the cut between the lanes (balance_lanes())
};

/// An observer that ignores everything; derive from it and hide what you need.
///
/// Every call comes on the thread that called Driver::run(), unless the observer type says
/// `static constexpr bool broadcasts_on_any_thread = true;`: then, in the partitioned loop,
/// on_broadcast may come on one of the driver's workers instead (whichever thread finished its
/// lane of the phase first). The calls never overlap, keep their order, and each one sees the
/// effects of the calls before it; run() returns after the last. Such an on_broadcast must use
/// only its argument and the observer's own state (no driver calls, nothing thread-affine).
/// The other calls stay on the calling thread.
struct NullObserver {
  void on_sample(double /*t*/, SampleView& /*view*/) {}
  void on_broadcast(const Broadcast& /*b*/) {}
  void on_warning(const std::string& /*text*/) {}
  void on_scenario(double /*t*/, SampleView& /*view*/, const ScenarioChange& /*change*/) {}
};

namespace detail {
/// Obs::broadcasts_on_any_thread, false where absent (NullObserver).
template <class Obs, class = void>
struct BroadcastsOnAnyThread : std::false_type {};
template <class Obs>
struct BroadcastsOnAnyThread<Obs, std::void_t<decltype(Obs::broadcasts_on_any_thread)>>
    : std::bool_constant<Obs::broadcasts_on_any_thread> {};

/// Access to a Driver's internals for the library's own tests (tests/driver_test.cpp); not an
/// interface: specialised nowhere in the library.
template <class D>
struct DriverTestAccess;
}  // namespace detail

// (The padding clang-tidy counts is the partitioned loop's lanes and queue parts, each on cache
// lines of its own by design: the two lanes' threads write them.)
template <class Plant, class Observer = LadrcObserver<double>>
class Driver {  // NOLINT(clang-analyzer-optin.performance.Padding)
  template <class D>
  friend struct detail::DriverTestAccess;
  struct Lane;

 public:
  using AgentType = Agent<Plant, Observer>;
  /// Agents failing the observer's sufficient condition that get a warning each; the rest are
  /// counted in one further warning ("observer condition: ...").
  static constexpr Index kListedObserverWarnings = 8;

  Driver(Problem problem, Graph graph, Trigger<double> trigger, std::vector<AgentType> agents,
         DriverOptions options = {})
      : problem_(std::move(problem)),
        graph_(std::move(graph)),
        trigger_(std::move(trigger)),
        agents_(std::move(agents)),
        options_(options),
        virt_(static_cast<std::size_t>(problem_.m())),
        queue_(static_cast<std::size_t>(problem_.n() + problem_.m())) {
    const Index n = problem_.n(), m = problem_.m();
    if (n < 1) throw invalid_model("driver: the problem has no agent; expected n >= 1");
    if (static_cast<Index>(agents_.size()) != n)
      throw invalid_model("driver: " + std::to_string(agents_.size()) +
                          " agents given, expected n = " + std::to_string(n) + " (one per cost)");
    if (static_cast<std::uint64_t>(n) > 0xffffffffu)  // the kink log's 32-bit agent ids
      throw invalid_model("driver: n = " + std::to_string(n) + " agents, at most 2^32 - 1");
    if (graph_.size() != n)
      throw invalid_model("driver: graph has " + std::to_string(graph_.size()) +
                          " nodes, expected n = " + std::to_string(n) + " (one per cost)");
    check_options();
    flatten(AugmentedGraph(graph_, problem_.C()));
    if (!graph_.connected())
      throw invalid_model(
          "communication graph is not connected; the algorithm needs a connected graph");
    pool_ = std::make_unique<detail::ThreadPool>(options_.threads);
    if (trigger_.uses_threshold_family() &&
        static_cast<Index>(trigger_.params().gamma.size()) != n + m)
      throw invalid_model("trigger has " + std::to_string(trigger_.params().gamma.size()) +
                          " gamma values, expected n + m = " + std::to_string(n + m));
    for (const auto& w : problem_.warnings())
      warnings_.push_back(w);
    if (options_.lagrangian == Lagrangian::augmented) {
      if (auto miss = problem_.first_missing_edge(graph_)) {
        const auto [l, j, k] = *miss;
        std::string msg = "constraint " + problem_.constraint_name(l) + " couples " +
                          problem_.agent_name(j) + " and " + problem_.agent_name(k) +
                          ", which are not adjacent in the communication graph (C is not "
                          "compatible with G); the augmented Lagrangian needs edge [" +
                          problem_.agent_name(j) + ", " + problem_.agent_name(k) +
                          "]: add it, or use lagrangian: regular";
        if (options_.require_compatibility)
          throw invalid_model(msg + ", or require_compatibility: false");
        warnings_.push_back("compatibility: " + msg +
                            "; running anyway (require_compatibility: false): agents use values "
                            "of non-neighbours");
        incompatible_ = true;
      }
    }
    gamma_bound_ = admissible_gamma(problem_.M_lo(), problem_.M_hi());
    kappa_bound_ = admissible_kappa(problem_.M_lo(), problem_.M_hi());
    check_trigger_admissible();
    // One warning per failing agent for the first kListedObserverWarnings of them, then one
    // that counts the rest (10^5 agents must not produce 10^5 warnings, nor megabytes of them).
    // (Not with the physical layer off: no observer runs.)
    Index failing = 0;
    for (Index i = 0; options_.physical && i < n; ++i) {
      const auto& a = agents_[static_cast<std::size_t>(i)];
      const double L = a.plant().lipschitz(), rb = a.plant().rho_b();
      if (!std::isnan(L)) {
        const auto c = a.observer().condition(L, std::isnan(rb) ? 0.0 : rb, a.plant().gain());
        if (!c.holds && ++failing <= kListedObserverWarnings) {
          std::ostringstream os;
          os.precision(6);
          os << "observer: " << a.name()
             << ": the paper's sufficient condition (L_p + rho_b/|b|) k2 = " << c.lhs
             << " < L(k1, k2) = " << c.L << " does not hold (it is sufficient, not necessary)";
          warnings_.push_back(os.str());
        }
      }
    }
    if (failing > kListedObserverWarnings)
      warnings_.push_back(
          "observer condition: " + std::to_string(failing - kListedObserverWarnings) +
          " more agent(s) do not satisfy the paper's sufficient condition (" +
          std::to_string(failing) + " of " + std::to_string(n) + " in all; only the first " +
          std::to_string(kListedObserverWarnings) + " are listed)");
    agent_active_.assign(static_cast<std::size_t>(n), 1);
    plant_failed_.assign(static_cast<std::size_t>(n), 0);
    row_active_.assign(static_cast<std::size_t>(m), 1);
    hot_.assign(static_cast<std::size_t>(n + m), Hot{});
    for (Index l = 0; l < m; ++l)
      hot_[static_cast<std::size_t>(n + l)].kind.row = {0.0, 0.0};
    for (Index i = 0; i < n; ++i)
      refresh_grad_coef(i);
    for (Index a = 0; a < n + m; ++a)
      hot_[static_cast<std::size_t>(a)].trigger = trigger_.local(a);
    serial_.sort = detail::SweepSort(static_cast<std::size_t>(n + m));
    batch_sort_ = detail::SweepSort(static_cast<std::size_t>(n));
    batch_slot_.assign(static_cast<std::size_t>(n), 0);
    agent_kink_budget_ = std::min<std::size_t>(options_.agent_kink_budget, 65535);
    traced_.resize(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i)
      traced_[static_cast<std::size_t>(i)] = i;
    rebuild_structure();
  }

  /// The agents whose samples will be read at output times (default: all). Their physical
  /// layers are brought to each output time together, on DriverOptions::threads threads;
  /// the others are advanced only when their logged kinks exceed the budget, or at the end.
  void set_traced(std::vector<Index> agents) {
    for (Index i : agents)
      checked(i, n(), "set_traced");
    traced_ = std::move(agents);
  }

  /// Adds a timed change; changes run in time order (stable for equal times).
  /// Checked here: a finite time > 0 and > time() (a change in the past cannot be applied),
  /// the constraint or agent indices, a cost for a cost change.
  void schedule(ScenarioChange change) {
    not_running("schedule()");
    if (!std::isfinite(change.at) || change.at <= 0.0)
      throw invalid_model("scenario change at t = " + num(change.at) +
                          " must be at a finite time > 0");
    if (change.label.empty()) change.label = "scenario change at t = " + num(change.at);
    if (started_ && change.at <= t_)
      throw invalid_model(change.label + ": at t = " + num(change.at) +
                          ", not after the driver's time " + num(t_) +
                          "; expected a change after time()");
    using Kind = ScenarioChange::Kind;
    if ((change.kind == Kind::rhs_value || change.kind == Kind::rhs_scale) &&
        (change.index < 0 || change.index >= m()))
      throw invalid_model(change.label + ": constraint index " + std::to_string(change.index) +
                          " out of range (m = " + std::to_string(m()) + ")");
    if (change.kind == Kind::cost) {
      if (change.index < 0 || change.index >= n())
        throw invalid_model(change.label + ": agent index " + std::to_string(change.index) +
                            " out of range (n = " + std::to_string(n()) + ")");
      if (!change.cost) throw invalid_model(change.label + ": a cost change without a cost");
    }
    if (change.kind == Kind::disconnect)
      for (Index i : change.agents)
        if (i < 0 || i >= n())
          throw invalid_model(change.label + ": agent index " + std::to_string(i) +
                              " out of range (n = " + std::to_string(n()) + ")");
    auto pos = std::upper_bound(scenario_.begin() + static_cast<std::ptrdiff_t>(next_scenario_),
                                scenario_.end(), change.at,
                                [](double t, const ScenarioChange& c) { return t < c.at; });
    scenario_.insert(pos, std::move(change));
  }

  /// Runs from the current time to t_end, sampling every output_dt (<= 0: no samples). If it
  /// throws (a failure, or an exception from obs), the driver is left inside an unfinished
  /// instant - with threads >= 2 possibly further on in parts of the problem, whose broadcasts
  /// obs has not seen - and is not to be run further; the observer has seen exactly what the
  /// serial loop would have shown it up to the exception.
  template <class Obs>
  void run(double t_end, double output_dt, Obs& obs) {
    not_running("run()");
    if (!(std::isfinite(t_end) && t_end > t_))
      throw invalid_model("t_end = " + num(t_end) + " must be finite and > the current time " +
                          num(t_));
    if (!(output_dt <= 0 || std::isfinite(output_dt)))
      throw invalid_model("output_dt = " + num(output_dt) +
                          ": expected a finite number (<= 0: no samples)");
    if (output_dt > 0 && !(t_end / output_dt < 9007199254740992.0))
      throw invalid_model("output_dt = " + num(output_dt) + " up to t_end = " + num(t_end) +
                          " would be more than 2^53 sample times");
    running_ = true;
    struct Running {
      bool& flag;
      ~Running() { flag = false; }
    } const running{running_};
    horizon_ = t_end;
    if (!started_)
      for (const auto& w : warnings_)
        obs.on_warning(w);
    if (trigger_.rule() == TriggerRule::continuous) {
      run_continuous(t_end, output_dt, obs);
      return;
    }
    BatchGuard guard{this};  // before initialise(): its first rates can already start a batch
    if (!started_)
      initialise(obs);
    else
      reschedule_beyond_horizon();
    View view(*this);
    const detail::Grid grid(output_dt);
    std::size_t k = first_sample_index(grid);
    if (partition_ready() && split_begin()) run_partitioned(t_end, grid, k, view, obs);
    for (;;) {
      const double ts = sample_time(k, grid, t_end);
      const double t_ev = next_event_time();
      const double t_sc = next_scenario_ < scenario_.size()
                              ? scenario_[next_scenario_].at
                              : std::numeric_limits<double>::infinity();
      const double T = std::min(t_ev, t_sc);
      if (ts <= t_end && ts < T) {
        take_sample(ts, k, view, obs);
        continue;
      }
      if (T > t_end) break;
      if (t_sc <= t_ev + options_.event_tol) {
        apply_scenario(t_sc, obs);
      } else if (trigger_.uses_threshold_family()) {
        instant(t_ev, obs);
      } else {
        global_instant(t_ev, obs);
      }
    }
    catch_up(t_end, all_agents());
    t_ = t_end;
    sampled_upto_ = t_end;
  }

  // ---- results ---------------------------------------------------------------------------
  Index n() const noexcept { return problem_.n(); }
  Index m() const noexcept { return problem_.m(); }
  double time() const noexcept { return t_; }
  /// The problem in force (after the timed changes applied so far).
  const Problem& problem() const noexcept { return problem_; }
  const Graph& graph() const noexcept { return graph_; }
  const Trigger<double>& trigger() const noexcept { return trigger_; }
  const DriverOptions& options() const noexcept { return options_; }
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }
  double gamma_bound() const noexcept { return gamma_bound_; }
  double kappa_bound() const noexcept { return kappa_bound_; }
  // Indices are checked (invalid_model names the call, the index and the range).
  const AgentType& agent(Index i) const { return agents_[checked(i, n(), "agent")]; }
  const VirtualAgent<double>& virtual_agent(Index l) const {
    return virt_[checked(l, m(), "virtual_agent")];
  }
  bool agent_active(Index i) const { return agent_active_[checked(i, n(), "agent_active")] != 0; }
  bool constraint_active(Index l) const {
    return row_active_[checked(l, m(), "constraint_active")] != 0;
  }
  /// Broadcast count of agent a (real a < n, virtual n + l).
  std::size_t broadcasts(Index a) const {
    const std::size_t k = checked(a, n() + m(), "broadcasts"), nn = agents_.size();
    return k < nn ? agents_[k].broadcasts() : virt_[k - nn].broadcasts();
  }
  double min_interval(Index a) const {
    const std::size_t k = checked(a, n() + m(), "min_interval"), nn = agents_.size();
    return k < nn ? agents_[k].min_interval() : virt_[k - nn].min_interval();
  }
  std::size_t broadcasts_total() const {
    std::size_t s = 0;
    for (Index a = 0; a < n() + m(); ++a)
      s += broadcasts(a);
    return s;
  }
  std::size_t rhs_evaluations() const {
    std::size_t s = continuous_rhs_;
    for (const auto& a : agents_)
      s += a.rhs_evaluations();
    return s;
  }
  /// Changes of a real agent's rate g_i (the slope of its y line) so far, those at t = 0
  /// included: with the physical layer on, each is a kink of that agent's plant input, i.e. a
  /// restart of its stepper or one closed-form propagation. The same count with the physical
  /// layer off (the optimisation layer does not read the plants), so that (run time - run
  /// time off) / kinks_total() is the physical layer's cost per kink.
  std::size_t kinks_total() const noexcept { return kinks_; }
  const PartitionStats& partition_stats() const noexcept { return stats_; }
  /// The kink budget in force once run() has started (physical layer on): DriverOptions::
  /// kink_budget, or its automatic value for 0.
  std::size_t kink_budget() const noexcept { return kink_budget_; }
  /// Agent i's plant kinks logged since its physical layer was last advanced (a batch or a
  /// catch-up works them off); at most DriverOptions::agent_kink_budget.
  std::size_t pending_kinks(Index i) const {
    const auto& h = hot_[checked(i, n(), "pending_kinks")];
    return h.per.kink_epoch == kink_epoch_ ? h.kinks : 0;
  }
  /// Agent i at the driver's time(): after run(t_end), at t_end; t must be time() (the state
  /// at other times is read during run(), by an observer's on_sample or on_scenario, since
  /// the run keeps no history and a plant cannot be stepped back).
  AgentSample sample(Index i, double t) {
    not_running("sample()");
    checked(i, n(), "sample");
    check_now(t, "sample");
    return sample_at(i, t);
  }
  AgentSample sample(Index i) { return sample(i, t_); }
  /// Multiplier l at time(), as sample().
  double mu(Index l, double t) const {
    not_running("mu()");
    checked(l, m(), "mu");
    check_now(t, "mu");
    return mu_at(l, t);
  }
  double mu_tilde(Index l) const {
    checked(l, m(), "mu_tilde");
    if (trigger_.rule() == TriggerRule::continuous && started_)
      return cz_[static_cast<std::size_t>(n() + l)];
    return virtual_agent(l).tilde();
  }

 private:
  bool is_active(Index i) const noexcept { return agent_active_[static_cast<std::size_t>(i)] != 0; }
  std::size_t checked(Index a, Index size, const char* call) const {
    if (a < 0 || a >= size)
      throw invalid_model(std::string("driver: ") + call + "(" + std::to_string(a) +
                          "): index out of range [0, " + std::to_string(size) + ")");
    return static_cast<std::size_t>(a);
  }
  void not_running(const char* call) const {
    if (running_)
      throw invalid_model(std::string("driver: ") + call +
                          " inside run() (from an observer): during a run the state is read "
                          "through the observer's SampleView, and changes are scheduled before "
                          "it");
  }
  void check_now(double t, const char* call) const {
    if (t != t_)
      throw invalid_model(std::string("driver: ") + call + " at t = " + num(t) +
                          ", expected the driver's time() = " + num(t_) +
                          " (states at other times are read during run(), by the observer)");
  }
  void check_options() const {
    const auto& o = options_;
    const auto& is = o.integrator;
    auto positive = [](double v) { return std::isfinite(v) && v > 0; };
    if (o.threads < 1)
      throw invalid_model("threads = " + std::to_string(o.threads) + " must be >= 1");
    if (!positive(o.event_tol))
      throw invalid_model("event_tol = " + num(o.event_tol) + " must be finite and > 0");
    if (!positive(is.rel_tol) || !positive(is.abs_tol))
      throw invalid_model("integrator: rel_tol = " + num(is.rel_tol) +
                          ", abs_tol = " + num(is.abs_tol) + ": both must be finite and > 0");
    if (!(std::isfinite(is.max_dt) && is.max_dt >= 0))
      throw invalid_model("integrator: max_dt = " + num(is.max_dt) +
                          " must be finite and >= 0 (0: no limit)");
    if (!(is.state_bound > 0))
      throw invalid_model("integrator: state_bound = " + num(is.state_bound) +
                          " must be > 0 (infinity: none)");
    if (!(std::isfinite(o.state_bound) && o.state_bound >= 0))
      throw invalid_model("state_bound = " + num(o.state_bound) +
                          " must be finite and >= 0 (0: automatic)");
    if (std::isnan(o.max_broadcast_rate))
      throw invalid_model("max_broadcast_rate = nan; expected a number (0: automatic, < 0: none)");
  }

  /// Agent i at time t, unchecked: the observer's view during run() (t >= every earlier query;
  /// advances its physical layer).
  AgentSample sample_at(Index i, double t) {
    auto& a = agents_[static_cast<std::size_t>(i)];
    AgentSample s{};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (trigger_.rule() == TriggerRule::continuous && started_) {
      const auto c = continuous_state_of(i);
      s.y = c[3];
      s.y_tilde = c[3];
      if (options_.physical) {
        s.x = c[0], s.e_hat = c[1], s.ebar_hat = c[2];
        s.u = a.control(c, t);
      } else {
        s.x = s.y, s.u = s.e_hat = s.ebar_hat = nan;
      }
      return s;
    }
    s.y = a.y(t);
    s.y_tilde = a.tilde();
    if (options_.physical) {
      finish_batch();
      if (!kink_log_.empty()) {  // (not after run()'s own catch-ups)
        start_batch(t, false);
        finish_batch();
      }
      auto st = a.advance_to(t);
      s.x = st[0], s.e_hat = st[1], s.ebar_hat = st[2];
      s.u = a.control(st, t);
    } else {
      s.x = s.y, s.u = s.e_hat = s.ebar_hat = nan;
    }
    return s;
  }
  double mu_at(Index l, double t) const {
    if (trigger_.rule() == TriggerRule::continuous && started_)
      return cz_[static_cast<std::size_t>(n() + l)];
    return virt_[static_cast<std::size_t>(l)].mu(t);
  }

 public:
  /// The KKT optimum of the problem in force; disconnected agents at their frozen y.
  const KktSolution& optimum() {
    if (!optimum_) {
      Eigen::VectorXd fixed = Eigen::VectorXd::Zero(n());
      for (Index i = 0; i < n(); ++i)
        if (!is_active(i)) fixed[i] = current_y(i);
      optimum_ = problem_.optimum(fixed);
    }
    return *optimum_;
  }

 private:
  struct View final : SampleView {
    explicit View(Driver& d) : driver(d) {}
    Driver& driver;
    double t = 0.0;
    double time() const override { return t; }
    Index n() const override { return driver.n(); }
    Index m() const override { return driver.m(); }
    AgentSample agent(Index i) override {
      return driver.sample_at(static_cast<Index>(driver.checked(i, driver.n(), "view.agent")), t);
    }
    double mu(Index l) const override {
      return driver.mu_at(static_cast<Index>(driver.checked(l, driver.m(), "view.mu")), t);
    }
    double mu_tilde(Index l) const override { return driver.mu_tilde(l); }
    bool agent_active(Index i) const override { return driver.agent_active(i); }
  };
  struct Entry {
    Index index;
    double coef;
  };
  template <class T>
  struct Range {
    const T* first;
    const T* last;
    const T* begin() const noexcept { return first; }
    const T* end() const noexcept { return last; }
    std::size_t size() const noexcept { return static_cast<std::size_t>(last - first); }
  };
  /// Every id's two lists (CSR, so that a broadcast does not chase a heap block per list): its
  /// constraint entries - a real agent's (row l, c_li), a constraint's (agent i, c_li) - and
  /// its neighbours in the augmented graph G^a. Both lists' offsets of an id sit side by side
  /// (32-bit, one record per id), so that a broadcast reads one offset line for its agents
  /// where three arrays had one each. Records and lists are stored by slot, not by id: agent i
  /// and constraint i side by side (slots 2 i, 2 i + 1 for i < min(n, m), the longer kind's
  /// rest after them), so that where row l involves agents near l (chains, banded problems) a
  /// broadcast's agents and rows share their offset line and the pages of their lists.
  struct Topology {
    struct Offsets {
      std::uint32_t list, adj;
    };
    std::vector<Offsets> offset;     ///< n + m + 1 records, by slot
    std::vector<Entry> entries;      ///< the lists, by slot
    std::vector<std::uint32_t> adj;  ///< G^a's lists, by slot (ids below n + m: offset32)
    std::size_t n = 0, pairs = 0;    ///< real agents; interleaved pairs (0: ids are slots)

    /// Pairs min(n, m) where rows are about as many as agents (chains, banded problems: row l
    /// near agent l), none where a few rows couple many agents (balances: nothing to pair, and
    /// dense instants then map no ids).
    void shape(std::size_t agents, std::size_t rows) noexcept {
      n = agents;
      pairs = 2 * rows >= agents ? std::min(agents, rows) : 0;
    }
    /// Slot of real agent i, of constraint l, of id k; the id in slot s. Agents past the pairs
    /// follow them (pairs + i), then the constraints past them (n + l).
    std::size_t agent_slot(std::size_t i) const noexcept { return i < pairs ? 2 * i : pairs + i; }
    std::size_t row_slot(std::size_t l) const noexcept { return l < pairs ? 2 * l + 1 : n + l; }
    std::size_t slot(std::size_t k) const noexcept {
      return k < n ? agent_slot(k) : row_slot(k - n);
    }
    std::size_t id(std::size_t s) const noexcept {
      if (s < 2 * pairs) return s % 2 == 0 ? s / 2 : n + s / 2;
      return s < pairs + n ? s - pairs : s;
    }
    bool identity() const noexcept { return pairs == 0; }
    Range<Entry> at_slot(std::size_t s) const noexcept {
      return {entries.data() + offset[s].list, entries.data() + offset[s + 1].list};
    }
    Range<std::uint32_t> neighbours(std::size_t k) const noexcept {
      const std::size_t s = slot(k);
      return {adj.data() + offset[s].adj, adj.data() + offset[s + 1].adj};
    }
  };
  /// A 32-bit offset, or invalid_model if a list array outgrows it.
  static std::uint32_t offset32(std::size_t v) {
    if (v > std::numeric_limits<std::uint32_t>::max())
      throw invalid_model(
          "driver: more than 2^32 - 1 list entries (constraint coefficients or "
          "augmented-graph edges)");
    return static_cast<std::uint32_t>(v);
  }
  /// G^a's lists into topo_ (construction; the graph does not change).
  void flatten(const AugmentedGraph& g) {
    offset32(static_cast<std::size_t>(g.size()));  // the ids themselves fit in 32 bits
    topo_.shape(static_cast<std::size_t>(problem_.n()), static_cast<std::size_t>(problem_.m()));
    topo_.offset.assign(static_cast<std::size_t>(g.size()) + 1, {0, 0});
    topo_.adj.clear();
    for (std::size_t s = 0; s < static_cast<std::size_t>(g.size()); ++s) {
      for (Index b : g.neighbours(static_cast<Index>(topo_.id(s))))
        topo_.adj.push_back(static_cast<std::uint32_t>(b));
      topo_.offset[s + 1].adj = offset32(topo_.adj.size());
    }
  }
  /// Real agent i's (row, c_li) entries.
  Range<Entry> cols(Index i) const noexcept {
    return topo_.at_slot(topo_.agent_slot(static_cast<std::size_t>(i)));
  }
  /// Constraint l's (agent, c_li) entries.
  Range<Entry> rows(Index l) const noexcept {
    return topo_.at_slot(topo_.row_slot(static_cast<std::size_t>(l)));
  }

  static std::string num(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }
  std::string name_of(Index a) const {
    return a < n() ? problem_.agent_name(a) : problem_.constraint_name(a - n());
  }
  bool augmented() const noexcept { return options_.lagrangian == Lagrangian::augmented; }
  bool active(Index a) const { return hot_[static_cast<std::size_t>(a)].active != 0; }
  /// Copies agent_active_ and row_active_ into the agents' hot records.
  void sync_active() {
    const auto nn = static_cast<std::size_t>(n());
    for (std::size_t i = 0; i < nn; ++i)
      hot_[i].active = agent_active_[i] ? 1 : 0;
    for (std::size_t l = 0; l < row_active_.size(); ++l)
      hot_[nn + l].active = row_active_[l] ? 1 : 0;
  }
  double current_y(Index i) const {
    if (trigger_.rule() == TriggerRule::continuous && started_)
      return cz_[static_cast<std::size_t>(i)];
    return agent(i).y(t_);
  }

  void check_trigger_admissible() {
    const auto& p = trigger_.params();
    if (trigger_.uses_threshold_family() && p.rule != TriggerRule::absolute) {
      Index count = 0;
      Index worst = -1;
      for (Index a = 0; a < static_cast<Index>(p.gamma.size()); ++a)
        if (p.gamma[static_cast<std::size_t>(a)] >= gamma_bound_) {
          ++count;
          if (worst < 0 ||
              p.gamma[static_cast<std::size_t>(a)] > p.gamma[static_cast<std::size_t>(worst)])
            worst = a;
        }
      if (count > 0)
        warnings_.push_back(
            "gamma: " + std::to_string(count) + " agent(s) have gamma above the admissible bound " +
            num(gamma_bound_) + " of [gamma_definition] (largest: " + name_of(worst) + " = " +
            num(p.gamma[static_cast<std::size_t>(worst)]) + "); convergence is not guaranteed");
    }
    // Between broadcasts each agent follows its frozen gradient: a forward-Euler step of
    // length ~gamma (exactly gamma with uniform gamma, ALGORITHM.md 4.1). It overshoots the
    // stiffest agent when gamma (M_hi + 1) >= 2 (rho(C'^T C') = 1) - the paper's bound does
    // not exclude this for large M_hi, so say it.
    double step = 0.0;
    if (trigger_.uses_threshold_family() && p.rule != TriggerRule::absolute)
      for (double g : p.gamma)
        step = std::max(step, g);
    if (p.rule == TriggerRule::periodic) step = p.period;
    if (p.rule == TriggerRule::centralized && p.kappa > 0) {
      // tau^2 = h / A is at most the larger of the two coefficient ratios of [central.trigger]
      const double M_lo = problem_.M_lo(), M_hi = problem_.M_hi(), k = p.kappa;
      const double r_part = (1.0 - 2.0 * k) * k / 1.5;
      const double g_part = (M_lo - (5.0 + 3.0 * M_hi) * k / 2.0) * k / (2.0 + M_hi);
      step = std::sqrt(std::max({r_part, g_part, 0.0}));
    }
    if (step * (problem_.M_hi() + 1.0) >= 2.0)
      warnings_.push_back(
          "stability: " +
          std::string(p.rule == TriggerRule::periodic
                          ? "period"
                          : (p.rule == TriggerRule::centralized ? "the longest centralized interval"
                                                                : "gamma")) +
          " x (M_hi + 1) = " + num(step * (problem_.M_hi() + 1.0)) +
          " >= 2: between broadcasts agents follow frozen gradients for about this "
          "long, which overshoots the stiffest agent (forward-Euler stability needs "
          "< 2); expect oscillation or divergence - lower gamma or cost_scale");
    if (p.rule == TriggerRule::centralized && p.kappa >= kappa_bound_)
      warnings_.push_back("kappa = " + num(p.kappa) + " is above the admissible bound " +
                          num(kappa_bound_) + " of [def.kappa]; convergence is not guaranteed");
  }

  /// The constraint lists of topo_ from the active part of C (construction, timed changes).
  void rebuild_structure() {
    const auto nn = static_cast<std::size_t>(n()), mm = static_cast<std::size_t>(m());
    auto& off = topo_.offset;
    // f(l, i, c_li) for every entry the lists hold: nonzero, of an active agent, by rows.
    auto each_entry = [&](auto f) {
      const auto& C = problem_.C();
      for (std::size_t l = 0; l < mm; ++l)
        for (SparseMatrix::InnerIterator it(C, static_cast<Index>(l)); it; ++it)
          if (it.value() != 0.0 && is_active(it.col()))
            f(l, static_cast<std::size_t>(it.col()), it.value());
    };
    // Counts by id first, then the offsets by slot (Topology).
    std::vector<std::size_t> count(nn + mm, 0);
    each_entry([&](std::size_t l, std::size_t i, double) {
      ++count[i];
      ++count[nn + l];
    });
    std::size_t total = 0;
    off[0].list = 0;
    for (std::size_t s = 0; s < nn + mm; ++s)
      off[s + 1].list = offset32(total += count[topo_.id(s)]);
    topo_.entries.assign(total, {0, 0.0});
    std::vector<std::uint32_t> fill(nn + mm);
    for (std::size_t k = 0; k < nn + mm; ++k)
      fill[k] = off[topo_.slot(k)].list;
    each_entry([&](std::size_t l, std::size_t i, double c) {
      topo_.entries[fill[nn + l]++] = {static_cast<Index>(i), c};
      topo_.entries[fill[i]++] = {static_cast<Index>(l), c};
    });
    d_ = problem_.d();
    split_planned_ = false;
    split_mid_ = 0;
  }

  double residual_exact(Index l) const {
    double r = -d_[l];
    for (const auto& e : rows(l))
      r += e.coef * agents_[static_cast<std::size_t>(e.index)].tilde();
    return r;
  }
  /// Constraint l's residual C y~ - d, kept incrementally (update_residual).
  double& resid(Index l) noexcept { return hot_[static_cast<std::size_t>(n() + l)].kind.row.resid; }
  double resid(Index l) const noexcept {
    return hot_[static_cast<std::size_t>(n() + l)].kind.row.resid;
  }
  /// problem_.grad(i, z) from the hot record: the same arithmetic for a quadratic cost.
  double grad(Index i, double z) const {
    const auto& k = hot_[static_cast<std::size_t>(i)].kind.grad;
    if (!(k.a > 0.0)) return problem_.grad(i, z);  // NaN: a smooth cost
    return problem_.cost_scale() * QuadraticCost::gradient(k.a, k.b, z);
  }
  /// Copies agent i's cost coefficients into its hot record (construction, a cost change).
  void refresh_grad_coef(Index i) {
    const Cost& c = problem_.cost(i);
    auto& k = hot_[static_cast<std::size_t>(i)].kind.grad;
    k.a = c.is_quadratic() ? c.as_quadratic().a() : std::numeric_limits<double>::quiet_NaN();
    k.b = c.is_quadratic() ? c.as_quadratic().b() : 0.0;
  }
  double compute_g(Index i) const {
    if (!is_active(i)) return 0.0;
    const auto& a = agents_[static_cast<std::size_t>(i)];
    double g = -grad(i, a.tilde());
    for (const auto& e : cols(i)) {
      const auto l = static_cast<std::size_t>(e.index);
      const auto& row = hot_[static_cast<std::size_t>(n()) + l].kind.row;
      if (augmented()) g -= e.coef * row.resid;
      g -= e.coef * row.mu_tilde;
    }
    return g;
  }
  double rate_of(Index a) const {
    return a < n() ? agents_[static_cast<std::size_t>(a)].rate()
                   : virt_[static_cast<std::size_t>(a - n())].rate();
  }
  double error_of(Index a, double t) const {
    return a < n() ? agents_[static_cast<std::size_t>(a)].error(t)
                   : virt_[static_cast<std::size_t>(a - n())].error(t);
  }
  double last_of(Index a) const {
    return a < n() ? agents_[static_cast<std::size_t>(a)].last_broadcast()
                   : virt_[static_cast<std::size_t>(a - n())].last_broadcast();
  }
  void check_finite_rate(Index a, double r, double t) const {
    if (!std::isfinite(r)) {
      std::ostringstream os;
      os.precision(17);
      os << name_of(a) << ": the optimisation layer's rate became " << r << " at t = " << t
         << "; likely cause: a cost gradient that is not finite at y~ = "
         << (a < n() ? agent(a).tilde() : virtual_agent(a - n()).tilde());
      throw numerical_failure(os.str(), name_of(a), t);
    }
  }
  /// Sets the rate of agent a at t if it changed (a kink for a real agent's plant); true iff
  /// that was a kink (the callers add them up into kinks_).
  bool set_rate(Index a, double t, double r) {
    check_finite_rate(a, r, t);
    if (a < n()) {
      auto& ag = agents_[static_cast<std::size_t>(a)];
      if (ag.rate() == r) return false;
      if (!options_.physical) {  // no agent's physical layer is on (initialise())
        ag.set_line_rate(t, r);
        return true;
      }
      // Every agent's physical layer is on (initialise()): the kink goes to the driver's log,
      // an append at its end, instead of the agent's own queue (a cold heap block per kink at
      // n = 1e5); the batches group the log by agent on a worker (group_batch()).
      ag.set_line_rate(t, r);
      if (split_on_) {  // the partitioned loop: the log of the lane whose plant it is
        log_lane_kink(a, t, r);
        return true;
      }
      auto& h = join_batch(a);
      ++h.kinks;
      kink_log_.push_back(LoggedKink{{t, ag.y(t), r}, static_cast<std::uint32_t>(a)});
      if (kink_log_.size() >= kink_budget_ || h.kinks >= agent_kink_budget_) start_batch(t, false);
      return true;
    }
    auto& v = virt_[static_cast<std::size_t>(a - n())];
    if (v.rate() != r) v.set_rate(t, r);
    return false;
  }
  /// (Out of line: set_rate() stays small enough for the serial loop to inline it.)
  [[gnu::noinline]] void log_lane_kink(Index a, double t, double r) {
    lanes_[lane_of_plant(a)].kink_log.push_back(LoggedKink{
        {t, agents_[static_cast<std::size_t>(a)].y(t), r}, static_cast<std::uint32_t>(a)});
  }
  double broadcast(Index a, double t) {
    double v;
    if (a < n()) {
      v = agents_[static_cast<std::size_t>(a)].broadcast(t);
    } else {
      v = virt_[static_cast<std::size_t>(a - n())].broadcast(t);
      hot_[static_cast<std::size_t>(a)].kind.row.mu_tilde = v;
    }
    check_broadcast(a, t, v);
    return v;
  }
  /// Restarts virtual agent l's line at mu~ = v (its hot record keeps the copy compute_g reads).
  void reset_virtual(Index l, double t, double v) {
    virt_[static_cast<std::size_t>(l)].reset(t, v);
    hot_[static_cast<std::size_t>(n() + l)].kind.row.mu_tilde = v;
  }
  /// Divergence and Zeno guards (never a hang, never a silent NaN).
  /// Called at every broadcast: the tests inline, the reports out of line (the message
  /// building had kept the whole check a call, ~5 % of W2's exact path).
  void check_broadcast(Index a, double t, double v) {
    const double bound = a < n() ? state_bound_ : mu_bound_;
    if (!(std::abs(v) <= bound)) report_divergence(a, t, v, bound);
    if (rate_limit_ <= 0) return;
    auto& h = hot_[static_cast<std::size_t>(a)];
    if (t - h.window_start >= 1.0) {
      h.window_start = std::floor(t);
      h.window_count = 0;
    }
    if (h.window_count < std::numeric_limits<std::uint32_t>::max()) ++h.window_count;
    if (static_cast<double>(h.window_count) > rate_limit_) report_rate(a, t, h.window_count);
  }
  [[noreturn]] void report_divergence(Index a, double t, double v, double bound) const {
    std::ostringstream os;
    os.precision(17);
    os << name_of(a) << ": the optimisation layer diverges: " << (a < n() ? "y" : "mu") << " = "
       << v << " at t = " << t << " exceeds the bound " << bound
       << "; likely cause: gamma too large "
       << "for the costs' curvature (gamma (M_hi + 1) must stay well below 2; M_hi = "
       << problem_.M_hi() << "), or a trigger / kappa above its admissible bound";
    throw numerical_failure(os.str(), name_of(a), t);
  }
  [[noreturn]] void report_rate(Index a, double t, std::size_t count) const {
    std::ostringstream os;
    os.precision(17);
    os << name_of(a) << ": " << count << " broadcasts within one unit of time before t = " << t
       << " exceed max_broadcast_rate = " << rate_limit_ << "; likely cause: Zeno behaviour of the "
       << to_string(trigger_.rule())
       << " rule (an absolute / mixed threshold too small, or r_min too small); raise the "
          "threshold, or max_broadcast_rate if this is intended";
    throw numerical_failure(os.str(), name_of(a), t);
  }
  void derive_limits() {
    const Index nn = n();
    state_bound_ = options_.state_bound;
    mu_bound_ = options_.state_bound;
    if (!(state_bound_ > 0)) {
      double scale = 1.0, mu_scale = 1.0;
      try {
        const auto& opt = optimum();
        for (Index i = 0; i < nn; ++i)
          scale = std::max(scale, 1.0 + std::abs(opt.x[i]));
        for (Index l = 0; l < m(); ++l)
          mu_scale = std::max(mu_scale, 1.0 + std::abs(opt.mu[l]));
      } catch (const numerical_failure&) {
      }
      double x0 = 0.0;
      for (const auto& a : agents_)
        x0 = std::max(x0, std::abs(a.y(0.0)));
      state_bound_ = 1e6 * (scale + x0);
      mu_bound_ = 1e6 * (mu_scale + scale + x0);
    }
    rate_limit_ = options_.max_broadcast_rate;
    if (rate_limit_ == 0.0) {
      rate_limit_ = 1e4;
      if (trigger_.uses_threshold_family()) {
        double rmin = std::numeric_limits<double>::infinity();
        for (Index a = 0; a < nn + m(); ++a)
          rmin = std::min(rmin, trigger_.r_min(a));
        rate_limit_ = std::max(rate_limit_, 100.0 / rmin);
      }
      if (trigger_.rule() == TriggerRule::periodic)
        rate_limit_ = std::max(rate_limit_, 4.0 / trigger_.params().period);
    }
    for (auto& h : hot_) {
      h.window_start = 0.0;
      h.window_count = 0;
    }
  }
  void update_residual(Index l, double delta) {
    auto& count = hot_[static_cast<std::size_t>(n() + l)].per.updates;
    if (++count >= rows(l).size()) {
      count = 0;
      resid(l) = residual_exact(l);
    } else {
      resid(l) += delta;
    }
  }

  std::vector<Index> all_agents() const {
    std::vector<Index> all(static_cast<std::size_t>(n()));
    for (Index i = 0; i < n(); ++i)
      all[static_cast<std::size_t>(i)] = i;
    return all;
  }
  /// Brings the physical layer of `agents` and of every agent with logged kinks to t, in
  /// parallel (each agent is independent: results do not depend on the thread count).
  /// In the partitioned loop, the lanes' own logs go through their plants first.
  void catch_up(double t, const std::vector<Index>& agents) {
    if (!options_.physical || trigger_.rule() == TriggerRule::continuous) return;
    if (split_on_) lane_batches();
    finish_batch();
    // One batch for both: `agents` join the agents with logged kinks (with none of their own).
    for (Index a : agents)
      join_batch(a);
    if (!phys_dirty_.empty()) {
      start_batch(t, true);
      finish_batch();
    }
    surface_plant_failure();
  }

  /// The output sample k at ts (both loops): the traced agents caught up, then obs.on_sample.
  template <class Obs>
  void take_sample(double ts, std::size_t& k, View& view, Obs& obs) {
    catch_up(ts, traced_);
    view.t = ts;
    obs.on_sample(ts, view);
    ++k;
  }

  /// A plant that fails inside a batch (on any thread) is marked and skipped by later batches;
  /// its failure is kept and thrown at the next catch-up (a sample, a timed change, t_end). Of
  /// several, the earliest in simulated time (then by name and message) is the one thrown, so
  /// that neither the batches' sizes nor the thread count nor the partitioned loop change which
  /// failure a run reports, nor after which broadcasts and samples.
  void fail_plant(Index a, std::exception_ptr e) {
    plant_failed_[static_cast<std::size_t>(a)] = 1;
    std::lock_guard<std::mutex> lock(*plant_failure_mutex_);
    keep_failure(std::move(e));
  }
  void keep_failure(std::exception_ptr e) {
    auto rank = [](const std::exception_ptr& p) {
      try {
        std::rethrow_exception(p);
      } catch (const numerical_failure& f) {
        return std::make_tuple(f.time(), std::string(f.who()), std::string(f.what()));
      } catch (const std::exception& x) {
        return std::make_tuple(-std::numeric_limits<double>::infinity(), std::string(),
                               std::string(x.what()));
      } catch (...) {
        return std::make_tuple(-std::numeric_limits<double>::infinity(), std::string(),
                               std::string());
      }
    };
    if (!plant_failure_ || rank(e) < rank(plant_failure_)) plant_failure_ = std::move(e);
  }
  void surface_plant_failure() {
    if (!plant_failure_) return;
    std::exception_ptr e;
    std::swap(e, plant_failure_);
    std::rethrow_exception(e);
  }
  bool plant_failed(Index a) const noexcept {
    return plant_failed_[static_cast<std::size_t>(a)] != 0;
  }

  /// Puts real agent a on the next batch's list (phys_dirty_) unless it is there already, with
  /// a new kink count; returns its hot record.
  auto& join_batch(Index a) {
    auto& h = hot_[static_cast<std::size_t>(a)];
    if (h.per.kink_epoch != kink_epoch_) {
      h.per.kink_epoch = kink_epoch_;
      h.kinks = 0;
      phys_dirty_.push_back(a);
    }
    return h;
  }
  /// The kink budget is spent (or a catch-up needs the plants): the log and its agents go to
  /// a batch that brings their plants through their kinks - and, with to_t (a catch-up), on
  /// to t; a budget's batch leaves each plant at its last kink, so that only kinks, samples,
  /// timed changes and t_end stop a plant and the exact path's results do not depend on the
  /// budgets (the odeint path's do not either way) - run by the pool's workers while this thread
  /// goes on with the optimisation layer (which never reads the plants). This thread only swaps two
  /// lists with the batch's; a worker groups the log by agent (group_batch(), the batch's
  /// prologue), then each agent's kinks are worked off in order. Without workers the batch
  /// runs here and now. Either way its failures surface at the next catch-up of any kind
  /// (finish_batch), so outputs, failures included, do not depend on the thread count.
  void start_batch(double t, bool to_t) {
    finish_batch();
    batch_log_.clear();  // grouped by the previous batch; both logs keep their memory
    kink_log_.swap(batch_log_);
    // Room for a whole batch at once: growing by doubling copied the log and touched twice
    // its pages (W4 n = 1e3, odeint: ~8 % of a 0.12 s run in memmove and page faults).
    if (kink_log_.capacity() < log_room_) kink_log_.reserve(log_room_);
    batch_agents_.clear();
    phys_dirty_.swap(batch_agents_);
    // A new count for every real agent (a constraint's record holds its update count there).
    next_id(
        serial_, kink_epoch_, [](auto& h) { h.per.kink_epoch = 0; }, static_cast<std::size_t>(n()));
    batch_t_ = t;
    batch_to_t_ = to_t;
    // Dense batches (8 or more kinks per agent: every agent kinks at every instant) are worked
    // off in log order, by parts of the agents, without grouping: their log is read P times
    // but no grouped copy is written (on this VM a fresh page costs more than the grouping
    // saves: W4 n = 1e3); sparse ones are grouped, so that each agent is visited once.
    if (batch_log_.size() >= 8 * batch_agents_.size()) {
      // One part per thread would leave a thread idle while another finishes; four balance.
      // Without workers, one part: one pass over the log.
      const auto threads = static_cast<std::size_t>(pool_->threads());
      batch_parts_ = threads == 1 ? 1 : std::min<std::size_t>(batch_agents_.size(), 4 * threads);
      pool_->start([this] { batch_sort_(batch_agents_); }, batch_parts_,
                   [this](std::size_t r) { run_batch_part(r); });
      return;
    }
    pool_->start([this] { group_batch(); }, batch_agents_.size(),
                 [this](std::size_t k) { run_batch_agent(k); });
  }
  /// Item k of a sparse batch: agent batch_agents_[k] through its grouped kinks (to batch_t_
  /// if batch_to_t_).
  void run_batch_agent(std::size_t k) {
    // The batch walks agents in memory order, but each one's propagator or stepper is a heap
    // block of its own: at n = 1e5 a DRAM miss unless asked for ahead (the agent's own lines
    // 8 items ahead, the blocks it points to 4 ahead, once those lines are in). Only fields
    // that no thread writes during a batch are read here (exact_, the boxes' pointers).
    const std::size_t count = batch_agents_.size();
    if (k + 8 < count) agents_[static_cast<std::size_t>(batch_agents_[k + 8])].prefetch_physical();
    if (k + 4 < count) agents_[static_cast<std::size_t>(batch_agents_[k + 4])].prefetch_boxed();
    const auto* kinks = batch_grouped_.get();
    const Index a = batch_agents_[k];
    if (plant_failed(a)) return;
    auto& agent = agents_[static_cast<std::size_t>(a)];
    try {
      if (batch_to_t_)
        agent.advance_through(kinks + batch_offsets_[k], kinks + batch_offsets_[k + 1], batch_t_);
      else
        agent.apply_kinks(kinks + batch_offsets_[k], kinks + batch_offsets_[k + 1]);
    } catch (...) {
      fail_plant(a, std::current_exception());
    }
  }
  /// Part r of a dense batch: the kinks of agents [n r / P, n (r + 1) / P) in log order, then
  /// (if batch_to_t_) those of the batch's agents to batch_t_ - per agent the operations of a
  /// grouped batch.
  void run_batch_part(std::size_t r) {
    const auto parts = static_cast<Index>(batch_parts_), rr = static_cast<Index>(r);
    const auto lo = static_cast<std::uint32_t>(n() * rr / parts);
    const auto hi = static_cast<std::uint32_t>(n() * (rr + 1) / parts);
    for (const auto& e : batch_log_)
      if (e.agent - lo < hi - lo && !plant_failed(e.agent)) try {
          agents_[e.agent].apply_kinks(&e.kink, &e.kink + 1);
        } catch (...) {
          fail_plant(e.agent, std::current_exception());
        }
    if (!batch_to_t_) return;
    const auto first = std::lower_bound(batch_agents_.begin(), batch_agents_.end(), Index{lo});
    const auto last = std::lower_bound(first, batch_agents_.end(), Index{hi});
    for (auto it = first; it != last; ++it)  // (nothing is queued on the agents themselves)
      if (!plant_failed(*it)) try {
          agents_[static_cast<std::size_t>(*it)].advance_to(batch_t_);
        } catch (...) {
          fail_plant(*it, std::current_exception());
        }
  }
  /// The batch's prologue (on a worker, or here without workers): its agents in memory order
  /// (fewer cache misses), and the log's kinks grouped by agent in that order, each agent's
  /// in log order - the order of their times. Touches only the batch's own lists.
  void group_batch() {
    batch_sort_(batch_agents_);  // no repeats: an agent enters the dirty list once per batch
    const std::size_t d = batch_agents_.size();
    for (std::size_t k = 0; k < d; ++k)
      batch_slot_[static_cast<std::size_t>(batch_agents_[k])] = static_cast<std::uint32_t>(k);
    batch_offsets_.assign(d + 1, 0);
    for (const auto& e : batch_log_)
      ++batch_offsets_[batch_slot_[e.agent] + 1];
    for (std::size_t k = 0; k < d; ++k)
      batch_offsets_[k + 1] += batch_offsets_[k];
    batch_cursor_.assign(batch_offsets_.begin(), batch_offsets_.end() - 1);
    if (batch_log_.size() > grouped_room_) {  // not value-initialised: every slot is written
      batch_grouped_.reset(new typename AgentType::Kink[batch_log_.size()]);
      grouped_room_ = batch_log_.size();
    }
    for (const auto& e : batch_log_)
      batch_grouped_[batch_cursor_[batch_slot_[e.agent]]++] = e.kink;
  }
  /// Waits for the batch of start_batch() (if any) and rethrows its first failure.
  void finish_batch() { pool_->finish(); }
  /// On leaving run() by an exception: waits for the batch, dropping its failures (the one in
  /// flight is reported).
  struct BatchGuard {
    Driver* d;
    ~BatchGuard() {
      try {
        d->finish_batch();
      } catch (...) {
      }
    }
  };

  // ---- root location ------------------------------------------------------------------------
  /// First t >= t0 at which fires(t), to event_tol (the returned t satisfies fires(t)), or
  /// +inf if none before the horizon. `predicted` is an estimate of the root (NaN: none).
  template <class Fires>
  double locate(double t0, double predicted, Fires&& fires) const {
    if (fires(t0)) return t0;
    const double tol = options_.event_tol;
    const double limit = horizon_ + 1.0;
    // Locate well below event_tol, so that roots that coincide mathematically (uniform gamma:
    // every agent's root is t_k + gamma) land in one instant and distinct roots do not.
    const double target = tol / 64.0;
    double lo = t0, hi = std::numeric_limits<double>::infinity();
    if (options_.predict_roots && std::isfinite(predicted)) {
      if (predicted > limit) return std::numeric_limits<double>::infinity();
      // [predicted - w, predicted + w] (clipped at t0) brackets the root: lo, hi := it.
      auto bracket = [&](double w) {
        const double a = std::max(t0, predicted - w), b = predicted + w;
        if (!(a < b && (a == t0 || !fires(a)) && fires(b))) return false;
        lo = a, hi = b;
        return true;
      };
      // A closed-form prediction is usually right to a few ulps: a bracket of width target
      // around it is the answer without bisecting (two evaluations instead of ~10).
      if (bracket(0.5 * target)) return hi;
      double w = 2.0 * tol;
      for (int attempt = 0; attempt < 8 && !bracket(w); ++attempt)
        w *= 16.0;
    } else if (options_.predict_roots && std::isinf(predicted)) {
      return std::numeric_limits<double>::infinity();
    }
    if (!std::isfinite(hi)) {  // march: t0 + h (2^k - 1)
      double h = march_step_;
      double prev = t0;
      for (;;) {
        const double t = t0 + h;
        if (t > limit) return std::numeric_limits<double>::infinity();
        if (fires(t)) {
          lo = prev, hi = t;
          break;
        }
        prev = t;
        h *= 2.0;
      }
    }
    while (hi - lo > target) {
      const double mid = lo + 0.5 * (hi - lo);
      if (mid <= lo || mid >= hi) break;
      if (fires(mid))
        hi = mid;
      else
        lo = mid;
    }
    return hi;
  }

  /// Next threshold instant of agent a (family rules) from t0.
  double next_threshold_time(Index a, double t0) const {
    const double s = rate_of(a);
    const double e0 = error_of(a, t0);
    const auto& k = hot_[static_cast<std::size_t>(a)].trigger;
    const double tau = trigger_.closed_form_root(k, e0, s);
    auto fires = [&](double t) { return trigger_.fires(k, error_of(a, t), s); };
    return locate(t0, t0 + tau, fires);
  }
  struct Rescheduled {
    // Constructed in place by emplace_back: a braced temporary went through the stack as two
    // 8-byte stores and one 16-byte load, a failed store forwarding at every agent of a
    // dense instant (~8 % of W2 exact's samples on the instruction after it).
    Rescheduled(Index i, double k) noexcept : id(i), key(k) {}
    Index id;    ///< the agent's queue slot (queue_slot())
    double key;  ///< +inf: out of the queue
  };
  /// The next instant of agent a from t0, +inf for none (inactive, or no root before the
  /// horizon): the key it is queued with, if any.
  double next_key(Index a, double t0) const {
    if (!active(a)) return std::numeric_limits<double>::infinity();
    const double t = next_threshold_time(a, t0);
    return std::isfinite(t) ? t : std::numeric_limits<double>::infinity();
  }
  /// The queue's update of every agent in rescheduled_ after a rare all-agent rescheduling
  /// (start, scenario changes, a continued run: many at once, so the queue is rebuilt instead of
  /// changing each), then rescheduled_'s memory goes: an instant of a sparse problem never needs
  /// it (16 B per agent and constraint, which W3 at n = 1e5 would hold for nothing).
  void queue_all_keys() {
    queue_.update_all(rescheduled_);
    std::vector<Rescheduled>().swap(rescheduled_);
  }
  double next_event_time() const {
    if (trigger_.uses_threshold_family()) return queue_.top_key();
    return global_next_;
  }

  // ---- sampling -----------------------------------------------------------------------------
  /// Sample k is at grid.at(k) (detail/grid.hpp: 0.35, not 7 x 0.05 = 0.35000000000000003).
  std::size_t first_sample_index(const detail::Grid& grid) const {
    if (!(grid.step() > 0)) return std::numeric_limits<std::size_t>::max();
    if (sampled_upto_ < 0) return 0;
    auto k = static_cast<std::size_t>(std::floor(sampled_upto_ / grid.step()));
    while (grid.at(k) <= sampled_upto_)
      ++k;
    return k;
  }
  static double sample_time(std::size_t k, const detail::Grid& grid, double t_end) {
    if (k == std::numeric_limits<std::size_t>::max())
      return std::numeric_limits<double>::infinity();
    const double dt = grid.step();
    const double t = grid.at(k);
    if (t > t_end) {
      // t_end is always sampled: the first grid point past it is replaced by t_end.
      const double prev = grid.at(k - 1);
      if (k > 0 && prev < t_end && t_end - prev > 1e-9 * dt) return t_end;
      return std::numeric_limits<double>::infinity();
    }
    if (t_end - t < 1e-9 * dt) return t_end;
    return t;
  }

  // ---- event-driven run -----------------------------------------------------------------------
  /// kink_budget_ and log_room_ from DriverOptions::kink_budget (0: automatic, from the number
  /// of plants propagated in closed form: their propagations are cheap, so a batch's time is
  /// its cache misses, and a larger batch meets each plant more often per miss).
  void size_kink_log(std::size_t closed_form) {
    const bool automatic = options_.kink_budget == 0;
    const std::size_t budget = automatic
                                   ? std::max<std::size_t>(std::size_t{1} << 16, 4 * closed_form)
                                   : options_.kink_budget;
    // A batch starts at kink_budget kinks, or when one of the n agents has agent_kink_budget
    // (at most n (budget - 1) + 1 kinks). The logs' reserve is the most one batch can hold, but
    // at most 2^20 kinks for an explicit budget, so that a huge one reserves no memory (the log
    // grows if it is ever reached); the automatic one is 352 bytes per closed-form plant.
    // The log's agents are 32-bit (LoggedKink), its length a uint32 count (hot_ kinks: 16-bit).
    kink_budget_ = std::min<std::size_t>(budget, std::uint32_t{0xffffffffu});
    log_room_ = std::min(
        {std::max<std::size_t>(kink_budget_, 1),
         static_cast<std::size_t>(n()) * (std::max<std::size_t>(agent_kink_budget_, 1) - 1) + 1,
         automatic ? kink_budget_ : std::size_t{1} << 20});
  }

  template <class Obs>
  void initialise(Obs& obs) {
    started_ = true;
    const Index nn = n(), mm = m();
    march_step_ = 1e-3;
    if (trigger_.uses_threshold_family()) {
      double rmin = std::numeric_limits<double>::infinity();
      for (Index a = 0; a < nn + mm; ++a)
        rmin = std::min(rmin, trigger_.r_min(a));
      march_step_ = std::max(options_.event_tol, 0.25 * rmin);
    }
    derive_limits();
    if (options_.physical) {
      IntegratorSettings settings = options_.integrator;
      settings.state_bound = state_bound_;
      std::size_t closed_form = 0;
      for (auto& a : agents_) {
        a.enable_physical(settings, 0.0);
        closed_form += a.exact() ? 1 : 0;
      }
      size_kink_log(closed_form);
      kink_log_.reserve(log_room_);  // the other log at the first batch (start_batch())
    }
    broadcast_all(0.0, BroadcastCause::init, obs);
    if (trigger_.rule() == TriggerRule::periodic) period_index_ = 0;
    schedule_after_global(0.0);
  }

  /// Every active agent broadcasts at t (one round), then every rate is recomputed exactly.
  template <class Obs>
  void broadcast_all(double t, BroadcastCause cause, Obs& obs) {
    const Index nn = n(), mm = m();
    for (Index a = 0; a < nn + mm; ++a) {
      if (!active(a)) continue;
      const double v = broadcast(a, t);
      obs.on_broadcast(Broadcast{t, a, a >= nn, cause, v, 1});
    }
    refresh_rates(t);
  }
  void refresh_rates(double t) {
    const Index nn = n(), mm = m();
    for (Index l = 0; l < mm; ++l) {
      resid(l) = row_active_[static_cast<std::size_t>(l)] ? residual_exact(l) : 0.0;
      hot_[static_cast<std::size_t>(n() + l)].per.updates = 0;
    }
    for (Index i = 0; i < nn; ++i)
      kinks_ += set_rate(i, t, compute_g(i));
    for (Index l = 0; l < mm; ++l)
      set_rate(nn + l, t, row_active_[static_cast<std::size_t>(l)] ? resid(l) : 0.0);
  }
  /// A continued run: threshold roots beyond the previous run's horizon were dropped (locate()
  /// stops at horizon + 1), so look for them again up to the new horizon. (The centralized
  /// interval sqrt(h / A) < sqrt(kappa) < 1 is never dropped.)
  void reschedule_beyond_horizon() {
    if (!trigger_.uses_threshold_family()) return;
    rescheduled_.clear();
    for (Index a = 0; a < n() + m(); ++a)
      if (!queue_.contains(queue_slot(a)))
        rescheduled_.emplace_back(static_cast<Index>(queue_slot(a)), next_key(a, t_));
    queue_all_keys();
  }
  /// After an all-agent broadcast at t: schedule the next instant(s).
  void schedule_after_global(double t) {
    const Index nn = n(), mm = m();
    if (trigger_.rule() == TriggerRule::continuous) return;
    if (trigger_.uses_threshold_family()) {
      rescheduled_.clear();
      for (Index a = 0; a < nn + mm; ++a)
        rescheduled_.emplace_back(static_cast<Index>(queue_slot(a)), next_key(a, t));
      queue_all_keys();
      return;
    }
    if (trigger_.rule() == TriggerRule::periodic) {
      // Instant k at period_grid_.at(k): 0.3 for the third of 0.1, as a sample grid of 0.01
      // has it (detail/grid.hpp), so a broadcast and a sample at 0.3 meet.
      std::size_t k = period_index_ + 1;
      while (period_grid_.at(k) <= t + options_.event_tol)
        ++k;
      period_index_ = k - 1;
      global_next_ = period_grid_.at(k);
      return;
    }
    // centralized: A tau^2 >= h with e = tau (g, r) since everybody broadcast at t.
    double g2 = 0.0, r2 = 0.0;
    for (Index i = 0; i < nn; ++i)
      if (is_active(i))
        g2 += agents_[static_cast<std::size_t>(i)].rate() *
              agents_[static_cast<std::size_t>(i)].rate();
    for (Index l = 0; l < mm; ++l)
      if (row_active_[static_cast<std::size_t>(l)]) r2 += resid(l) * resid(l);
    const auto c = trigger_.central(g2, r2, problem_.M_lo(), problem_.M_hi());
    if (!(c.A > 0)) {
      global_next_ = std::numeric_limits<double>::infinity();
      return;
    }
    if (!(c.h > 0))
      throw numerical_failure(
          "centralized rule: h = " + num(c.h) + " <= 0 at t = " + num(t) +
              " while the agents are not at equilibrium; kappa = " + num(trigger_.params().kappa) +
              " must be below the admissible bound " + num(kappa_bound_),
          "trigger", t);
    // LHS(t) = (2 + M_hi)/kappa ||e_y||^2 + 3/(2 kappa) ||e_mu||^2 evaluated from the lines.
    auto fires = [&](double tt) {
      const double tau = tt - t;
      return tau > 0 && c.A * tau * tau >= c.h;
    };
    global_next_ = locate(t, t + std::sqrt(c.h / c.A), fires);
  }

  /// periodic / centralized instant: every active agent broadcasts.
  template <class Obs>
  void global_instant(double T, Obs& obs) {
    const BroadcastCause cause = trigger_.rule() == TriggerRule::periodic ? BroadcastCause::periodic
                                                                          : BroadcastCause::central;
    broadcast_all(T, cause, obs);
    schedule_after_global(T);
  }

  /// Advances a 32-bit instant / round id of lane L by its step; before it would pass
  /// id_limit_, the records' fields that hold old ids are cleared and the count restarts at the
  /// lane's base (once per ~2^32 / step instants or rounds). A lane's ids keep its parity
  /// (Lane::step), so that lanes running side by side never meet each other's ids in a record.
  template <class Clear>
  void next_id(const Lane& L, std::uint32_t& id, Clear clear) {
    next_id(L, id, clear, hot_.size());
  }
  /// The same, clearing only the first `records` records.
  template <class Clear>
  void next_id(const Lane& L, std::uint32_t& id, Clear clear, std::size_t records) {
    if (id > id_limit_ - L.step) {
      for (auto h = hot_.begin(), end = h + static_cast<std::ptrdiff_t>(records); h != end; ++h)
        clear(*h);
      id = L.base;
    }
    id += L.step;
  }
  /// next_id() for instant_in(): a lane on its own thread (spec) may not clear the records, so
  /// an id that would restart ends its phase instead (BorderHit; restart_ids() follows).
  template <class Clear>
  void lane_id(const Lane& L, std::uint32_t& id, Clear clear, bool spec) {
    if (spec && id > id_limit_ - 2 * L.step) throw BorderHit{};
    next_id(L, id, clear);
  }
  /// Appends a to list unless it is marked already in L's round; true if it was not.
  bool mark(const Lane& L, std::vector<Index>& list, Index a) {
    auto& stamp = hot_[static_cast<std::size_t>(a)].stamp;
    if (stamp == L.stamp_id) return false;
    stamp = L.stamp_id;
    list.push_back(a);
    return true;
  }
  /// True if a G^a-neighbour of a broadcast in the current instant: rule (i)'s r counts those
  /// broadcasts only. A candidate can lack one only where C is not compatible with the graph
  /// (incompatible_): a member of a broadcaster's row that is not its neighbour, whose rate
  /// changed through the row's residual; with a compatible C every candidate is a neighbour.
  bool heard(const Lane& L, Index a) const {
    for (const Index b : topo_.neighbours(static_cast<std::size_t>(a)))
      if (hot_[static_cast<std::size_t>(b)].fired == L.instant_id) return true;
    return false;
  }
  void touch(Lane& L, Index a) {
    auto& touched = hot_[static_cast<std::size_t>(a)].touched;
    if (touched == L.instant_id) return;
    touched = L.instant_id;
    L.touched.push_back(a);
  }

  /// One broadcast instant of the threshold family with its cascade (ALGORITHM.md 4.1).
  template <class Obs>
  void instant(double T, Obs& obs) {
    instant_in<false>(serial_, queue_, T, obs);
  }

  /// instant_in()'s rounds from its popped agents (L.firing) to its fixed point; separate from
  /// the queue's parts so that one copy serves the serial loop and the partitioned loop's
  /// instants on the whole queue.
  template <bool Spec, class Obs>
  void cascade(Lane& L, double T, Obs& obs) {
    const Index nn = n();
    const double tol = options_.event_tol;
    auto& firing = L.firing;
    for (Index a : firing)
      hot_[static_cast<std::size_t>(a)].cause = BroadcastCause::threshold;
    L.sort(firing);
    int round = 0;
    while (!firing.empty()) {
      ++round;
      if (round > n() + m() + 1)
        throw numerical_failure("cascade did not terminate at t = " + num(T), "driver", T);
      L.deltas.clear();
      for (Index a : firing) {
        const double old = a < nn ? agents_[static_cast<std::size_t>(a)].tilde()
                                  : virt_[static_cast<std::size_t>(a - nn)].tilde();
        const double v = broadcast(a, T);
        L.deltas.push_back(v - old);
        // Residuals follow each broadcast at once: an exact recompute in update_residual reads
        // every member's y~, so it must not see values whose deltas are still to be added.
        if (a < nn && v != old)
          for (const auto& e : cols(a)) {
            if constexpr (Spec) save(L, nn + e.index);
            update_residual(e.index, e.coef * (v - old));
          }
        hot_[static_cast<std::size_t>(a)].fired = L.instant_id;
        touch(L, a);
        const Broadcast b{T, a, a >= nn, hot_[static_cast<std::size_t>(a)].cause, v, round};
        if constexpr (Spec)
          L.events.push_back(b);
        else if (L.defer != nullptr)
          L.defer->push_back(b);
        else
          obs.on_broadcast(b);
      }
      // Propagate the new broadcast values into residuals and rates.
      lane_id(
          L, L.stamp_id, [](auto& h) { h.stamp = 0; }, Spec);
      auto& dirty = L.dirty;
      dirty.clear();
      auto mark_dirty = [&](Index x) {
        if constexpr (Spec) need(L, x);
        return mark(L, dirty, x);
      };
      for (std::size_t k = 0; k < firing.size(); ++k) {
        const Index a = firing[k];
        const double d = L.deltas[k];
        if (d == 0.0) continue;
        if (a < nn) {
          mark_dirty(a);
          // A row marked already in this round had its members marked with it (only this
          // branch marks rows): a dense row is walked once per round, not once per member that
          // broadcast (W4: O(n) per instant instead of O(n) per broadcast).
          for (const auto& e : cols(a))
            if (mark_dirty(nn + e.index) && augmented())
              for (const auto& f : rows(e.index))
                mark_dirty(f.index);
        } else {
          for (const auto& f : rows(a - nn))
            mark_dirty(f.index);
        }
      }
      std::size_t kinks = 0;
      for (Index a : dirty) {
        if constexpr (Spec) save(L, a);
        const double r = a < nn ? compute_g(a) : resid(a - nn);
        kinks += set_rate(a, T, r);
        touch(L, a);
      }
      if constexpr (Spec)
        L.kinks += kinks;
      else
        kinks_ += kinks;
      // Candidates of the next round: rate changed, or a G^a-neighbour broadcast now.
      L.candidates = dirty;
      for (Index a : firing)
        for (const Index b : topo_.neighbours(static_cast<std::size_t>(a))) {
          if constexpr (Spec) need(L, static_cast<Index>(b));
          mark(L, L.candidates, b);
        }
      L.next.clear();
      for (Index c : L.candidates) {
        auto& h = hot_[static_cast<std::size_t>(c)];
        if (h.fired == L.instant_id || !active(c)) continue;
        const double s = rate_of(c);
        BroadcastCause cause;
        if (trigger_.fires(h.trigger, error_of(c, T), s) ||
            trigger_.fires(h.trigger, error_of(c, T + tol), s))
          cause = BroadcastCause::threshold;
        else if (trigger_.sync_fires(h.trigger, T - last_of(c), tol) &&
                 (!incompatible_ || heard(L, c)))
          cause = BroadcastCause::sync;
        else
          continue;
        if constexpr (Spec) save(L, c);
        h.cause = cause;
        L.next.push_back(c);
      }
      L.sort(L.next);
      firing.swap(L.next);
    }
  }

  /// instant() on lane L with queue q (the whole queue_, or the partitioned loop's Split). With
  /// Spec (a lane of the partitioned loop, on its own thread): every id it is about to write is
  /// saved first (Lane::undo), so that the instant can be rolled back; an id outside the lane's
  /// interior throws BorderHit before anything of it is read or written; broadcasts go to
  /// L.events instead of obs; kinks are counted in L.kinks.
  template <bool Spec, class Queue, class Obs>
  void instant_in(Lane& L, Queue& q, double T, Obs& obs) {
    lane_id(
        L, L.instant_id, [](auto& h) { h.fired = h.touched = 0; }, Spec);
    const double tol = options_.event_tol;
    auto& firing = L.firing;
    firing.clear();
    L.touched.clear();
    if constexpr (Spec) {
      // One by one, each saved before its key goes (its slot is in the lane's interior).
      while (!q.empty() && q.top_key() <= T + tol) {
        const auto a = static_cast<Index>(topo_.id(L.base_slot + q.top()));
        save(L, a);
        q.pop();
        firing.push_back(a);
      }
    } else {
      // Every agent due by T + tol: one by one while few (sparse problems: one or two per
      // instant), the rest at once (uniform gamma: all of them), in no particular order.
      while (firing.size() < kFewPops && !q.empty() && q.top_key() <= T + tol)
        firing.push_back(static_cast<Index>(topo_.id(q.pop())));
      const std::size_t popped = firing.size();
      q.pop_upto(T + tol, firing);
      if (!topo_.identity())
        for (std::size_t k = popped; k < firing.size(); ++k)
          firing[k] = static_cast<Index>(topo_.id(static_cast<std::size_t>(firing[k])));
    }
    cascade<Spec>(L, T, obs);
    // The touched agents' next instants: one by one while few, else into the queue at once.
    if constexpr (Spec) {
      for (Index a : L.touched)
        q.set(queue_slot(a) - L.base_slot, next_key(a, T));
      return;
    }
    const bool at_once = q.bulk(L.touched.size());
    L.rescheduled.clear();
    for (Index a : L.touched) {
      const double t = next_key(a, T);
      if (at_once)
        L.rescheduled.emplace_back(static_cast<Index>(queue_slot(a)), t);
      else
        q.set(queue_slot(a), t);
    }
    if (at_once) q.update_all(L.rescheduled);
  }

  // ---- the partitioned loop ------------------------------------------------------------------
  // With threads >= 2 on a problem that splits (threshold family, compatible C, no timed
  // changes left, physical layer off), the slots are cut in two lanes' interiors and a zone
  // between them (split_plan()). Each lane runs its interior's instants on its own thread,
  // ahead of the other, saving what it writes; an instant that would reach an id outside its
  // interior (a border instant) is rolled back and ends the lane's phase. Then settle() rolls
  // back every instant that the serial loop would not have run as it was - after the other
  // lane's next instant or border (within event_tol), or within event_tol of an instant of the
  // other lane (the serial loop merges those into one) - commit() hands the rest to the
  // observer in time order, and one instant runs on the whole queue (the border instant, a
  // merged one, or simply the next). Results are the serial loop's, bit for bit: a lane's
  // instants read and write only its own lane's records, and the serial loop runs the
  // committed instants of one lane in the same order with the same keys.

  /// Thrown by a lane's instant (Spec) that reaches an id outside the lane's interior, or that
  /// would need its ids restarted (only the serial side may clear them).
  struct BorderHit {};
  void need(const Lane& L, Index a) const {
    // By id, not by slot: two unsigned compares instead of the slot's branches on the kind.
    const auto k = static_cast<std::size_t>(a);
    if (!((k - L.agent_lo < L.agents) | (k - L.row_lo < L.rows))) throw BorderHit{};
  }
  detail::BroadcastLine<double> line_of(Index a) const {
    if (a < n()) return agents_[static_cast<std::size_t>(a)].line();
    return virt_[static_cast<std::size_t>(a - n())];
  }
  /// Saves id a's record, line and key before lane L's instant first writes it.
  void save(Lane& L, Index a) {
    need(L, a);
    auto& h = hot_[static_cast<std::size_t>(a)];
    if (h.touched == L.instant_id) return;
    L.undo.push_back({h, line_of(a), L.queue->key(queue_slot(a) - L.base_slot), a});
    h.touched = L.instant_id;
    L.touched.push_back(a);
  }
  /// Rolls lane L back to before its instant ran[keep] (nothing if it ran fewer).
  void roll_back(Lane& L, std::size_t keep) {
    if (keep >= L.ran.size()) return;
    const auto& r = L.ran[keep];
    for (std::size_t u = L.undo.size(); u-- > r.undo;) {
      const auto& s = L.undo[u];
      static_cast<HotState&>(hot_[static_cast<std::size_t>(s.id)]) = s.hot;
      if (s.id < n())
        agents_[static_cast<std::size_t>(s.id)].restore_line(s.line);
      else
        static_cast<detail::BroadcastLine<double>&>(virt_[static_cast<std::size_t>(s.id - n())]) =
            s.line;
      L.queue->set(queue_slot(s.id) - L.base_slot, s.key);
    }
    L.undo.resize(r.undo);
    L.events.resize(r.events);
    L.kinks = r.kinks;
    L.kink_log.resize(r.kink_log);
    L.ran.resize(keep);
  }
  /// Rolls L back to before its first instant at or after t.
  void roll_back_from(Lane& L, double t) {
    const auto it = std::lower_bound(L.ran.begin(), L.ran.end(), t,
                                     [](const typename Lane::Ran& r, double x) { return r.t < x; });
    roll_back(L, static_cast<std::size_t>(it - L.ran.begin()));
  }

  /// The whole queue of the partitioned loop as instant_in<false> uses it: the two interiors'
  /// and the zone's queues, by slot.
  struct Split {
    /// Lane 0's interior, the zone, lane 1's interior; each on cache lines of its own (the
    /// lanes write theirs while both read the zone's).
    struct alignas(64) Part : detail::EventTree {
      using detail::EventTree::EventTree;
      Part() = default;
      explicit Part(detail::EventTree t) : detail::EventTree(std::move(t)) {}
    };
    Part part[3];
    std::size_t first[4] = {0, 0, 0, 0};  ///< part k holds slots [first[k], first[k + 1])
    int of(std::size_t s) const noexcept { return s < first[1] ? 0 : s < first[2] ? 1 : 2; }
    int best() const noexcept {
      int k = 0;
      for (int j = 1; j < 3; ++j)
        if (part[j].top_key() < part[k].top_key()) k = j;
      return k;
    }
    bool empty() const noexcept { return part[0].empty() && part[1].empty() && part[2].empty(); }
    double top_key() const noexcept { return part[best()].top_key(); }
    std::size_t pop() {
      const int k = best();
      return first[k] + part[k].pop();
    }
    template <class Id>
    void pop_upto(double x, std::vector<Id>& out) {
      for (int k = 0; k < 3; ++k)
        while (!part[k].empty() && part[k].top_key() <= x)
          out.push_back(static_cast<Id>(first[k] + part[k].pop()));
    }
    bool bulk(std::size_t) const noexcept { return false; }
    void set(std::size_t s, double key) {
      const int k = of(s);
      part[k].set(s - first[k], key);
    }
    template <class Item>
    void update_all(const std::vector<Item>& items) {
      for (const auto& it : items)
        set(static_cast<std::size_t>(it.id), it.key);
    }
  };

  /// Where the slots split (first[1], first[2]; 0, 0 if the problem does not split usefully):
  /// a slot is in a lane's interior if everything its instants can read or write - its own
  /// record, its G^a-neighbours, its constraints and their members (a real agent), its members
  /// (a constraint) - lies on its side of the cut's slot (split_mid(): the middle one unless
  /// balance_lanes() moved it); each interior reaches from its end of the slots to its first
  /// slot that is not.
  std::pair<std::size_t, std::size_t> split_plan() const {
    const std::size_t N = static_cast<std::size_t>(n() + m()), mid = split_mid();
    // Each constraint's members' slot range first (O(entries), not O(entries x row size)).
    std::vector<std::pair<std::size_t, std::size_t>> span(static_cast<std::size_t>(m()));
    for (Index l = 0; l < m(); ++l) {
      std::size_t lo = queue_slot(n() + l), hi = lo;
      for (const auto& f : rows(l)) {
        lo = std::min(lo, queue_slot(f.index));
        hi = std::max(hi, queue_slot(f.index));
      }
      span[static_cast<std::size_t>(l)] = {lo, hi};
    }
    std::size_t lo = mid, hi = mid;  // the zone [lo, hi)
    for (Index a = 0; a < n() + m(); ++a) {
      const std::size_t s = queue_slot(a);
      std::size_t smin = s, smax = s;
      auto take = [&](std::size_t t0, std::size_t t1) {
        smin = std::min(smin, t0);
        smax = std::max(smax, t1);
      };
      for (const Index b : topo_.neighbours(static_cast<std::size_t>(a)))
        take(queue_slot(b), queue_slot(b));
      if (a < n()) {
        for (const auto& e : cols(a))
          take(span[static_cast<std::size_t>(e.index)].first,
               span[static_cast<std::size_t>(e.index)].second);
      } else {
        take(span[static_cast<std::size_t>(a - n())].first,
             span[static_cast<std::size_t>(a - n())].second);
      }
      if (s < mid && smax >= mid) lo = std::min(lo, s);
      if (s >= mid && smin < mid) hi = std::max(hi, s + 1);
    }
    if (4 * lo < N || 4 * (N - hi) < N) return {0, 0};
    return {lo, hi};
  }
  /// The slot the lanes are cut at (split_mid_; the middle one until balance_lanes() moves it).
  std::size_t split_mid() const noexcept {
    const std::size_t N = static_cast<std::size_t>(n() + m());
    return split_mid_ > 0 && split_mid_ < N ? split_mid_ : N / 2;
  }
  bool partition_ready() const {
    using P = DriverOptions::Partition;
    return options_.partition != P::off && pool_->threads() >= 2 &&
           trigger_.uses_threshold_family() && !incompatible_ &&
           next_scenario_ >= scenario_.size() &&
           (options_.partition == P::always || n() + m() >= kMinPartition);
  }

  /// Lane k's phase: its interior's instants in time order while they come before `limit`
  /// (inclusive, as the serial loop's t_end and samples), more than event_tol before the zone's
  /// next instant and before the other lane's stop, at most kLaneInstants of them.
  void run_lane(std::size_t k, double limit) {
    Lane& L = lanes_[k];
    const double tol = options_.event_tol;
    const double zone = split_.part[1].top_key();
    NullObserver none;
    L.stopped = std::numeric_limits<double>::infinity();
    L.capped = false;
    if (batch_now_) lane_batch(L);
    L.windowed = true;  // unless another reason comes first
    while (!L.queue->empty()) {
      if (L.ran.size() >= kLaneInstants) {
        L.capped = true;
        break;
      }
      const double T = L.queue->top_key();
      if (T > limit) break;
      L.windowed = false;
      if (!(T + tol < zone)) break;
      if (lane_stop_[1 - k].load(std::memory_order_relaxed) <= T + tol) break;
      L.windowed = true;
      L.ran.push_back({T, L.undo.size(), L.events.size(), L.kinks, L.kink_log.size()});
      try {
        instant_in<true>(L, *L.queue, T, none);
      } catch (...) {
        // A border instant, a failure (the instant on the whole queue repeats it, then it is
        // the serial loop's), or ids to restart: not this lane's to run.
        roll_back(L, L.ran.size() - 1);
        L.stopped = T;
        lane_stop_[k].store(T, std::memory_order_relaxed);
        break;
      }
    }
  }
  /// (Not from lanes_[1].plant_lo: that shares a cache line with lane 1's kink log, which lane
  /// 1 writes all the time - a line moved between the threads at every kink of lane 0.)
  std::size_t lane_of_plant(Index a) const noexcept { return a < plant_cut_ ? 0 : 1; }
  /// Lane L's committed kinks (all of its log: only called between phases) through its plants,
  /// grouped by plant as start_batch()'s batches are, on the lane's thread; each plant is left
  /// at its last kink.
  void lane_batch(Lane& L) {
    if (L.kink_log.empty()) return;
    const auto lo = static_cast<std::size_t>(L.plant_lo);
    const auto count = static_cast<std::size_t>(L.plant_hi - L.plant_lo);
    auto& off = L.kink_offsets;
    off.assign(count + 1, 0);
    for (const auto& e : L.kink_log)
      ++off[e.agent - lo + 1];
    L.plants.clear();
    for (std::size_t k = 0; k < count; ++k) {
      if (off[k + 1] != 0) L.plants.push_back(static_cast<Index>(lo + k));
      off[k + 1] += off[k];
    }
    L.grouped.resize(L.kink_log.size());
    for (const auto& e : L.kink_log)  // off[k] ends as plant k's end
      L.grouped[off[e.agent - lo]++] = e.kink;
    const std::size_t p = L.plants.size();
    for (std::size_t k = 0; k < p; ++k) {
      if (k + 8 < p) agents_[static_cast<std::size_t>(L.plants[k + 8])].prefetch_physical();
      if (k + 4 < p) agents_[static_cast<std::size_t>(L.plants[k + 4])].prefetch_boxed();
      const Index a = L.plants[k];
      if (plant_failed(a)) continue;
      const std::size_t i = static_cast<std::size_t>(a) - lo;
      const auto* first = L.grouped.data() + (i == 0 ? 0 : off[i - 1]);
      const auto* last = L.grouped.data() + off[i];
      try {
        agents_[static_cast<std::size_t>(a)].apply_kinks(first, last);
      } catch (...) {
        fail_plant(a, std::current_exception());
      }
    }
    L.kink_log.clear();
  }
  /// Both lanes' logs through their plants, side by side (before a catch-up, at the end).
  void lane_batches() {
    if (!options_.physical) return;
    pool_->parallel_for(2, [this](std::size_t k) { lane_batch(lanes_[k]); });
  }
  /// After a phase: rolls back, in both lanes, every instant from the first one that the serial
  /// loop would not have run as the lane did (its own next instant or another lane's within
  /// event_tol of it), until none is left.
  void settle() {
    const double tol = options_.event_tol;
    for (;;) {
      double b = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 2; ++k) {
        const auto& mine = lanes_[k].ran;
        const Lane& other = lanes_[1 - k];
        const double next = other.queue->top_key();  // +inf if empty
        for (const auto& r : mine)
          if (r.t + tol >= next) {
            b = std::min(b, r.t);
            break;
          }
      }
      const auto &A = lanes_[0].ran, &B = lanes_[1].ran;
      for (std::size_t i = 0, j = 0; i < A.size(); ++i) {
        while (j < B.size() && B[j].t < A[i].t - tol)
          ++j;
        if (j < B.size() && B[j].t <= A[i].t + tol) {
          b = std::min({b, A[i].t, B[j].t});
          break;
        }
      }
      if (!(b < std::numeric_limits<double>::infinity())) return;
      roll_back_from(lanes_[0], b);
      roll_back_from(lanes_[1], b);
    }
  }
  /// Appends both lanes' remaining instants' broadcasts to handed_ in time order and forgets
  /// their undo records.
  void commit() {
    std::size_t i[2] = {0, 0};
    for (;;) {
      int k = -1;
      for (int j = 0; j < 2; ++j)
        if (i[j] < lanes_[j].ran.size() && (k < 0 || lanes_[j].ran[i[j]].t < lanes_[k].ran[i[k]].t))
          k = j;
      if (k < 0) break;
      Lane& L = lanes_[k];
      const std::size_t e0 = L.ran[i[k]].events;
      const std::size_t e1 = i[k] + 1 < L.ran.size() ? L.ran[i[k] + 1].events : L.events.size();
      handed_.insert(handed_.end(), L.events.begin() + static_cast<std::ptrdiff_t>(e0),
                     L.events.begin() + static_cast<std::ptrdiff_t>(e1));
      ++i[k];
    }
    for (auto& L : lanes_) {
      kinks_ += L.kinks;
      L.kinks = 0;
      L.ran.clear();
      L.undo.clear();
      L.events.clear();
    }
  }
  /// The committed broadcasts to obs, in order (handed_: the last phase's and the instants on
  /// the whole queue after it). On the calling thread, during the next phase once its own lane
  /// is done (while the other lane may still run), before a sample and at the loop's end.
  template <class Obs>
  void hand_over(Obs& obs) {
    for (const auto& b : handed_)
      obs.on_broadcast(b);
    handed_.clear();
  }
  /// Clears every record's ids and restarts the lanes' and the serial loop's (before and after
  /// the partitioned loop, and when a lane's would come near id_limit_).
  void restart_ids() {
    for (auto& h : hot_)
      h.fired = h.stamp = h.touched = 0;
    serial_.instant_id = serial_.stamp_id = 0;
    for (std::uint32_t k = 0; k < 2; ++k) {
      lanes_[k].instant_id = lanes_[k].stamp_id = k;
      lanes_[k].step = 2;
      lanes_[k].base = k;
    }
  }
  /// The serial loop's queue_ into split_ (true if the problem splits), and back.
  bool split_begin() {
    if (!split_planned_) {
      split_at_ = split_plan();
      split_planned_ = true;
    }
    const auto [lo, hi] = split_at_;
    if (lo == 0) return false;
    const std::size_t N = static_cast<std::size_t>(n() + m());
    const std::size_t first[4] = {0, lo, hi, N};
    for (int k = 0; k < 3; ++k) {
      split_.first[k] = first[k];
      split_.part[k] = typename Split::Part(first[k + 1] - first[k]);
      std::vector<Rescheduled> keys;
      for (std::size_t s = first[k]; s < first[k + 1]; ++s)
        if (queue_.contains(s)) keys.emplace_back(static_cast<Index>(s - first[k]), queue_.key(s));
      split_.part[k].update_all(keys);
    }
    split_.first[3] = N;
    for (std::size_t k = 0; k < 2; ++k) {
      Lane& L = lanes_[k];
      L.queue = &split_.part[2 * k];
      L.base_slot = first[2 * k];
      L.end_slot = first[2 * k + 1];
      // The interior by id (need()): one range of agents and one of constraints, since slots
      // increase with the id within each kind (Topology).
      const auto range = [&L, this](Index from, Index to, std::size_t& lo, std::size_t& len) {
        lo = static_cast<std::size_t>(to);
        len = 0;
        for (Index a = from; a < to; ++a) {
          if (queue_slot(a) - L.base_slot >= L.end_slot - L.base_slot) continue;
          if (len == 0) lo = static_cast<std::size_t>(a);
          if (static_cast<std::size_t>(a) != lo + len)
            throw std::logic_error("driver: a lane's interior is not one range of ids");
          ++len;
        }
      };
      range(0, n(), L.agent_lo, L.agents);
      range(n(), n() + m(), L.row_lo, L.rows);
      if (L.sort.bound() != N) L.sort = detail::SweepSort(N);
    }
    // The lanes' plants: agent slots are increasing in the agent id (Topology), so those below
    // the cut's slot are agents [0, plant_lo of lane 1).
    Index cut = 0;
    while (cut < n() && queue_slot(cut) < split_mid())
      ++cut;
    lanes_[0].plant_lo = 0;
    lanes_[0].plant_hi = lanes_[1].plant_lo = cut;
    lanes_[1].plant_hi = n();
    plant_cut_ = cut;
    lane_kink_budget_ = std::max<std::size_t>(kink_budget_ / 2, 1);
    if (options_.physical) {
      // Everything logged so far goes through the plants first (the lanes keep their own
      // logs); a failure stays kept for the next catch-up, as in the serial loop.
      finish_batch();
      if (!phys_dirty_.empty()) {
        start_batch(t_, false);
        finish_batch();
      }
    }
    // The serial loop's two logs are not used meanwhile (start_batch() reserves them again).
    std::vector<LoggedKink>().swap(kink_log_);
    std::vector<LoggedKink>().swap(batch_log_);
    split_on_ = true;
    restart_ids();
    // A phase's first window: ~1 / 4096 of what is left (then halved or doubled by phase).
    if (!(window_ > 0 && window_ < horizon_ - t_)) window_ = (horizon_ - t_) / 4096;
    return true;
  }
  void split_end() {
    split_on_ = false;
    for (auto& L : lanes_)
      L.kink_log.clear();  // (empty unless the run is left by an exception)
    rescheduled_.clear();
    for (int k = 0; k < 3; ++k)
      for (std::size_t s = split_.first[k]; s < split_.first[k + 1]; ++s)
        rescheduled_.emplace_back(static_cast<Index>(s), split_.part[k].key(s - split_.first[k]));
    queue_ = detail::EventTree(static_cast<std::size_t>(n() + m()));
    queue_all_keys();
    for (auto& p : split_.part)
      p = typename Split::Part();
    restart_ids();
  }
  /// Every kBalancePhases phases: where one lane took more than kImbalance longer than the
  /// other for the same spans of time (here: one vCPU slower than the other for seconds), the
  /// cut moves half the way to where both would have ended together, by slots (at least N / 128
  /// of them, within the middle quarter). Results do not depend on the cut, only the time.
  void balance_lanes() {
    using Seconds = std::chrono::duration<double>;
    const double t0 = Seconds(lanes_[0].busy).count(), t1 = Seconds(lanes_[1].busy).count();
    lanes_[0].busy = lanes_[1].busy = {};
    balance_phases_ = 0;
    const double N = static_cast<double>(n() + m()), mid = static_cast<double>(split_mid());
    double next = mid;
    if (recut_test_ > 0) {  // (a test: back and forth between 0.42 N and 0.58 N)
      next = mid < N / 2 ? 0.58 * N : 0.42 * N;
    } else {
      if (!(t0 > 0 && t1 > 0) || std::abs(t0 - t1) < kImbalance * (t0 + t1)) return;
      const double v0 = mid / t0, v1 = (N - mid) / t1;  // slots per second of each lane
      next = std::clamp(mid + 0.5 * (N * v0 / (v0 + v1) - mid), 0.375 * N, 0.625 * N);
      if (std::abs(next - mid) < N / 128) return;
    }
    recut(static_cast<std::size_t>(next));
  }
  /// Cuts the lanes at slot `mid` instead (between phases; nothing if they would not split).
  void recut(std::size_t mid) {
    const std::size_t old = split_mid_;
    split_mid_ = mid;
    const auto at = split_plan();
    if (at.first == 0) {
      split_mid_ = old;
      return;
    }
    lane_batches();  // (each lane's plants change)
    split_end();
    split_at_ = at;
    split_planned_ = true;
    split_begin();
    ++stats_.recuts;
  }
  /// run()'s loop, partitioned: phases of the two lanes side by side, each followed by one
  /// instant on the whole queue (the border instant that ended it, or the next one).
  template <class Obs>
  void run_partitioned(double t_end, const detail::Grid& grid, std::size_t& k, View& view,
                       Obs& obs) {
    struct Rejoin {
      Driver* d;
      ~Rejoin() {
        d->lanes_[0].defer = nullptr;
        d->handed_.clear();  // (empty unless the run is left by an exception)
        d->split_end();
      }
    } const rejoin{this};
    lanes_[0].defer = &handed_;
    const auto caller = std::this_thread::get_id();
    ++stats_.runs;
    stretch_ = 0;
    balance_phases_ = 0;
    lanes_[0].busy = lanes_[1].busy = {};
    for (;;) {
      const double ts = sample_time(k, grid, t_end);
      const double G = split_.top_key();
      if (ts <= t_end && ts < G) {
        hand_over(obs);
        take_sample(ts, k, view, obs);
        continue;
      }
      if (G > t_end) break;
      const double bound = std::min(t_end, ts);
      const double limit = std::min(bound, G + window_);
      for (const auto& L : lanes_)
        if (std::max(L.instant_id, L.stamp_id) > id_limit_ / 2) restart_ids();
      lane_stop_[0].store(std::numeric_limits<double>::infinity(), std::memory_order_relaxed);
      lane_stop_[1].store(std::numeric_limits<double>::infinity(), std::memory_order_relaxed);
      // Both lanes' batches in the same phase: one lane's alone would hold the other up at
      // the end of the phase.
      batch_now_ =
          std::max(lanes_[0].kink_log.size(), lanes_[1].kink_log.size()) >= lane_kink_budget_;
      // The last phase's broadcasts go to obs while the other lane may still run: on the
      // thread whose lane ends first where obs allows any thread, else on the calling thread
      // once its own lane is done (usually the earlier one too: a worker starts its lane a
      // wake-up later). obs reads only the broadcast; parallel_for's start and join order the
      // calls between threads.
      std::atomic<bool> handed{false};
      pool_->parallel_for(2, [&, limit](std::size_t j) {
        const auto begin = std::chrono::steady_clock::now();
        run_lane(j, limit);
        lanes_[j].busy += std::chrono::steady_clock::now() - begin;
        if constexpr (detail::BroadcastsOnAnyThread<Obs>::value) {
          if (!handed.exchange(true, std::memory_order_relaxed)) hand_over(obs);
        } else if (std::this_thread::get_id() == caller &&
                   !handed.load(std::memory_order_relaxed)) {
          handed.store(true, std::memory_order_relaxed);
          hand_over(obs);
        }
      });
      if (!handed.load(std::memory_order_relaxed)) hand_over(obs);  // (a worker ran both lanes)
      const std::size_t ran = lanes_[0].ran.size() + lanes_[1].ran.size();
      settle();
      const std::size_t kept = lanes_[0].ran.size() + lanes_[1].ran.size();
      commit();
      ++stats_.phases;
      stats_.lane_instants += ran;
      stats_.kept_instants += kept;
      // The window aims at kLaneInstants / 8 to / 2 instants per lane and phase: halved when a
      // lane ran into the cap, doubled when both ran out of window with fewer.
      if (lanes_[0].capped || lanes_[1].capped)
        window_ *= 0.5;
      else if (lanes_[0].windowed && lanes_[1].windowed && ran < kLaneInstants / 4 && limit < bound)
        window_ *= 2;
      // Where phases keep few instants though their window did not hold them back (borders
      // or merged instants all the time: uniform gamma, where every instant is every agent's;
      // a transient of long cascades), the whole queue takes the next instants one by one, as
      // many as twice the last such stretch (64 to 2^20): results are the same either way.
      // After every phase it takes at least one (the border instant that ended it, or the next).
      const bool poor = kept < kMinKept && !(lanes_[0].windowed && lanes_[1].windowed);
      stretch_ = poor ? std::min<std::size_t>(std::max<std::size_t>(2 * stretch_, kMinKept),
                                              std::size_t{1} << 20)
                      : stretch_ / 2;
      for (std::size_t j = (poor ? stretch_ : 0) + 1; j > 0; --j) {
        const double T = split_.top_key();
        const double ts2 = sample_time(k, grid, t_end);
        if (T > t_end || (ts2 <= t_end && ts2 < T)) break;
        instant_in<false>(lanes_[0], split_, T, obs);
        ++stats_.whole_instants;
        if (handed_.size() >= kHandOver) hand_over(obs);  // (long stretches: bounded memory)
      }
      if (++balance_phases_ >= (recut_test_ > 0 ? recut_test_ : kBalancePhases)) balance_lanes();
    }
    hand_over(obs);
    lane_batches();
  }

  /// In a catch block: the invalid_model being handled, its message after `label: `, of the
  /// same type (inconsistent_constraints keeps its rows).
  [[noreturn]] static void rethrow_labelled(const std::string& label) {
    try {
      throw;  // cppcheck-suppress rethrowNoCurrentException ; only called from catch blocks
    } catch (const inconsistent_constraints& e) {
      throw inconsistent_constraints(label + ": " + e.what(), e.rows());
    } catch (const invalid_model& e) {
      throw invalid_model(label + ": " + e.what());
    }
  }

  template <class Obs>
  void apply_change(double T, const ScenarioChange& c, Obs& obs) {
    const Index nn = n(), mm = m();
    switch (c.kind) {
      case ScenarioChange::Kind::rhs_value:
      case ScenarioChange::Kind::rhs_scale: {  // (indices and the cost checked by schedule())
        const double v = c.kind == ScenarioChange::Kind::rhs_value
                             ? c.value
                             : c.value * problem_.raw_d()[c.index];
        try {
          problem_ = problem_.with_rhs(c.index, v, false);
        } catch (const invalid_model&) {
          rethrow_labelled(c.label);
        }
        break;
      }
      case ScenarioChange::Kind::cost: {
        try {
          problem_ = problem_.with_cost(c.index, *c.cost);
          refresh_grad_coef(c.index);  // the only cost that changed
        } catch (const invalid_model&) {
          rethrow_labelled(c.label);
        }
        const double bound = admissible_gamma(problem_.M_lo(), problem_.M_hi());
        if (trigger_.uses_threshold_family() && trigger_.rule() != TriggerRule::absolute) {
          for (Index a = 0; a < nn + mm; ++a)
            if (trigger_.gamma(a) >= bound) {
              const std::string w = c.label + ": the new cost of " + problem_.agent_name(c.index) +
                                    " lowers the admissible gamma bound to " + num(bound) +
                                    "; gamma is kept (" + name_of(a) + " = " +
                                    num(trigger_.gamma(a)) + ")";
              warnings_.push_back(w);
              obs.on_warning(w);
              break;
            }
        }
        break;
      }
      case ScenarioChange::Kind::disconnect: {
        std::vector<char> removed(static_cast<std::size_t>(nn), 0);
        for (Index i : c.agents)
          removed[static_cast<std::size_t>(i)] = 1;
        std::vector<char> still(agent_active_);
        for (Index i = 0; i < nn; ++i)
          if (removed[static_cast<std::size_t>(i)]) still[static_cast<std::size_t>(i)] = 0;
        if (!graph_.connected(still))
          throw invalid_model(c.label +
                              ": disconnecting these agents leaves the communication graph "
                              "disconnected; the remaining agents must stay connected");
        try {
          problem_ = problem_.without_agents(removed);
        } catch (const invalid_model&) {
          rethrow_labelled(c.label);
        }
        agent_active_ = still;
        for (Index l = 0; l < mm; ++l)
          row_active_[static_cast<std::size_t>(l)] = problem_.constraint_active(l);
        sync_active();
        rebuild_structure();
        for (Index i = 0; i < nn; ++i)
          if (!is_active(i)) kinks_ += set_rate(i, T, 0.0);
        break;
      }
    }
  }

  /// Applies every change scheduled within event_tol of T as one instant: each observer hook
  /// sees the state before any of them, then all active agents broadcast once (cause scenario).
  template <class Obs>
  void apply_scenario(double T, Obs& obs) {
    std::size_t last = next_scenario_;
    while (last < scenario_.size() && scenario_[last].at <= T + options_.event_tol)
      ++last;
    catch_up(T, all_agents());
    View view(*this);
    view.t = T;
    for (std::size_t k = next_scenario_; k < last; ++k)
      obs.on_scenario(T, view, scenario_[k]);
    for (std::size_t k = next_scenario_; k < last; ++k)
      apply_change(T, scenario_[k], obs);
    try {
      problem_.check_consistency();
    } catch (const inconsistent_constraints& e) {
      // Named by the changes of this instant (their labels: etopt_sim's give file:line).
      std::string which = scenario_[next_scenario_].label;
      if (last - next_scenario_ > 1) {
        which = "the scenario changes at t = " + num(T) + " (" + which;
        for (std::size_t k = next_scenario_ + 1; k < last; ++k)
          which += ", " + scenario_[k].label;
        which += ")";
      }
      throw inconsistent_constraints(which + ": " + e.what(), e.rows());
    }
    next_scenario_ = last;
    const Index nn = n(), mm = m();
    d_ = problem_.d();
    optimum_.reset();
    broadcast_all(T, BroadcastCause::scenario, obs);
    for (Index l = 0; l < mm; ++l)
      if (!row_active_[static_cast<std::size_t>(l)]) set_rate(nn + l, T, 0.0);
    schedule_after_global(T);
  }

  // ---- continuous baseline (gamma = 0) ---------------------------------------------------------
  using CState = std::vector<double>;
  typename AgentType::State continuous_state_of(Index i) const {
    const std::size_t nn = static_cast<std::size_t>(n()), mm = static_cast<std::size_t>(m());
    const auto ii = static_cast<std::size_t>(i);
    const double y = cz_[ii];
    if (!options_.physical) return {y, 0.0, 0.0, y};
    const std::size_t b = nn + mm + 3 * ii;
    return {cz_[b], cz_[b + 1], cz_[b + 2], y};
  }
  void continuous_rhs(const CState& z, CState& dz, double t) {
    const Index nn = n(), mm = m();
    ++continuous_rhs_;
    for (Index l = 0; l < mm; ++l) {
      double r = 0.0;
      if (row_active_[static_cast<std::size_t>(l)]) {
        r = -d_[l];
        for (const auto& e : rows(l))
          r += e.coef * z[static_cast<std::size_t>(e.index)];
      }
      resid(l) = r;
      dz[static_cast<std::size_t>(nn + l)] = r;
    }
    for (Index i = 0; i < nn; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      double g = 0.0;
      if (is_active(i)) {
        g = -problem_.grad(i, z[ii]);
        for (const auto& e : cols(i)) {
          const auto l = static_cast<std::size_t>(e.index);
          if (augmented()) g -= e.coef * resid(static_cast<Index>(l));
          g -= e.coef * z[static_cast<std::size_t>(nn) + l];
        }
      }
      dz[ii] = g;
      if (options_.physical) {
        const std::size_t b = static_cast<std::size_t>(nn + mm) + 3 * ii;
        typename AgentType::State s{z[b], z[b + 1], z[b + 2], z[ii]}, ds{};
        agents_[ii].rhs(s, ds, t, g);
        dz[b] = ds[0], dz[b + 1] = ds[1], dz[b + 2] = ds[2];
      }
    }
  }
  template <class Obs>
  void continuous_broadcast_all(double t, BroadcastCause cause, Obs& obs) {
    const Index nn = n(), mm = m();
    for (Index a = 0; a < nn + mm; ++a) {
      if (!active(a)) continue;
      const double v = cz_[static_cast<std::size_t>(a)];
      if (a < nn)
        agents_[static_cast<std::size_t>(a)].reset_line(t, v);
      else
        reset_virtual(a - nn, t, v);
      broadcast(a, t);
      obs.on_broadcast(Broadcast{t, a, a >= nn, cause, v, 1});
    }
  }
  template <class Obs>
  void run_continuous(double t_end, double output_dt, Obs& obs) {
    namespace odeint = boost::numeric::odeint;
    const Index nn = n(), mm = m();
    const auto& is = options_.integrator;
    using Stepper =
        typename odeint::result_of::make_dense_output<odeint::runge_kutta_dopri5<CState>>::type;
    Stepper stepper = is.max_dt > 0
                          ? odeint::make_dense_output(is.abs_tol, is.rel_tol, is.max_dt,
                                                      odeint::runge_kutta_dopri5<CState>())
                          : odeint::make_dense_output(is.abs_tol, is.rel_tol,
                                                      odeint::runge_kutta_dopri5<CState>());
    auto sys = [this](const CState& z, CState& dz, double t) { continuous_rhs(z, dz, t); };
    if (!started_) {
      started_ = true;
      const std::size_t size = static_cast<std::size_t>(nn + mm) +
                               (options_.physical ? 3 * static_cast<std::size_t>(nn) : 0);
      cz_.assign(size, 0.0);
      for (Index i = 0; i < nn; ++i) {
        const auto ii = static_cast<std::size_t>(i);
        cz_[ii] = agents_[ii].y(0.0);
        if (options_.physical)
          cz_[static_cast<std::size_t>(nn + mm) + 3 * ii] = agents_[ii].state()[0];
      }
      derive_limits();
      continuous_broadcast_all(0.0, BroadcastCause::init, obs);
    }
    double dt0 = 1e-3;
    if (options_.physical)
      for (const auto& a : agents_)
        dt0 = std::min(dt0, 0.1 * a.observer().eps());
    stepper.initialize(cz_, t_, dt0);
    View view(*this);
    const detail::Grid grid(output_dt);
    std::size_t k = first_sample_index(grid);
    auto advance = [&](double T) {
      try {
        while (stepper.current_time() < T) {
          stepper.do_step(sys);
          for (std::size_t q = 0; q < cz_.size(); ++q)
            if (!std::isfinite(stepper.current_state()[q])) {
              const Index who =
                  q < static_cast<std::size_t>(nn + mm)
                      ? static_cast<Index>(q)
                      : static_cast<Index>((q - static_cast<std::size_t>(nn + mm)) / 3);
              throw numerical_failure(
                  name_of(who) + ": non-finite state at t = " + num(stepper.current_time()) +
                      "; likely cause: eps too small for the tolerances or max_dt",
                  name_of(who), stepper.current_time());
            }
        }
      } catch (const odeint::odeint_error& e) {
        throw numerical_failure(
            std::string("continuous baseline: the stepper cannot make progress near t = ") +
                num(stepper.current_time()) + " (" + e.what() + ")",
            "driver", stepper.current_time());
      }
      if (T == stepper.current_time())
        cz_ = stepper.current_state();
      else
        stepper.calc_state(T, cz_);
    };
    for (;;) {
      const double ts = sample_time(k, grid, t_end);
      const double t_sc = next_scenario_ < scenario_.size()
                              ? scenario_[next_scenario_].at
                              : std::numeric_limits<double>::infinity();
      if (ts <= t_end && ts < t_sc) {
        advance(ts);
        view.t = ts;
        obs.on_sample(ts, view);
        ++k;
        continue;
      }
      if (t_sc > t_end) break;
      advance(t_sc);
      t_ = t_sc;
      apply_scenario_continuous(t_sc, obs);
      stepper.initialize(cz_, t_sc, dt0);
    }
    advance(t_end);
    t_ = t_end;
    sampled_upto_ = t_end;
  }
  template <class Obs>
  void apply_scenario_continuous(double T, Obs& obs) {
    // Reuse the event path for the change itself, with rates ignored.
    struct Quiet : NullObserver {
      Obs* outer;
      void on_warning(const std::string& w) { outer->on_warning(w); }
      void on_scenario(double t, SampleView& v, const ScenarioChange& c) {
        outer->on_scenario(t, v, c);
      }
    } quiet;
    quiet.outer = &obs;
    // Lines mirror the integrated state so that apply_scenario's broadcasts are harmless.
    for (Index i = 0; i < n(); ++i)
      agents_[static_cast<std::size_t>(i)].reset_line(T, cz_[static_cast<std::size_t>(i)]);
    for (Index l = 0; l < m(); ++l)
      reset_virtual(l, T, cz_[static_cast<std::size_t>(n() + l)]);
    const bool phys = options_.physical;
    options_.physical = false;  // the lines carry no plant here
    apply_scenario(T, quiet);
    options_.physical = phys;
    // apply_scenario broadcast every active agent once; report them with the right values.
    for (Index a = 0; a < n() + m(); ++a)
      if (active(a))
        obs.on_broadcast(Broadcast{T, a, a >= n(), BroadcastCause::scenario,
                                   cz_[static_cast<std::size_t>(a)], 1});
  }

  Problem problem_;
  Graph graph_;
  Trigger<double> trigger_;
  std::vector<AgentType> agents_;
  DriverOptions options_;
  /// A constraint's line on a cache line of its own (64 bytes; a vector's storage is only
  /// 16-byte aligned otherwise, and a broadcast's rebase and count then straddle two lines).
  struct alignas(64) VirtualLine : VirtualAgent<double> {
    using VirtualAgent<double>::VirtualAgent;
  };
  static_assert(sizeof(VirtualLine) == 64, "one cache line per constraint");
  std::vector<VirtualLine> virt_;
  /// Keyed by slot (Topology), so that agent i's and constraint i's leaves are siblings and a
  /// broadcast's agents and rows share the lines of their paths.
  detail::EventTree queue_;
  std::size_t queue_slot(Index a) const noexcept { return topo_.slot(static_cast<std::size_t>(a)); }
  std::vector<std::string> warnings_;
  double gamma_bound_ = 0.0, kappa_bound_ = 0.0;

  Topology topo_;  ///< constraint lists and the augmented graph G^a, by slot
  Eigen::VectorXd d_;
  std::vector<char> agent_active_, row_active_;

  std::vector<ScenarioChange> scenario_;
  std::size_t next_scenario_ = 0;

  bool started_ = false;
  bool running_ = false;  ///< inside run(): the public state readers and schedule() refuse
  /// C is not compatible with the graph (allowed by require_compatibility: false): instant()
  /// checks that a sync candidate heard a broadcast.
  bool incompatible_ = false;
  double t_ = 0.0, horizon_ = 0.0, sampled_upto_ = -1.0;
  double march_step_ = 1e-3;
  double global_next_ = std::numeric_limits<double>::infinity();
  std::size_t period_index_ = 0;
  detail::Grid period_grid_{trigger_.params().period};

  static constexpr std::size_t kFewPops = 8;  ///< instant(): popped one by one before pop_upto
  /// The largest instant / round id (a test lowers it to exercise the restart in next_id()).
  std::uint32_t id_limit_ = std::numeric_limits<std::uint32_t>::max();
  /// Everything an instant reads or writes about an agent besides its line and its lists, one
  /// cache line per agent (real then virtual), so that at n = 1e5, where every broadcast's
  /// agents are cold, a broadcast touches one line per agent here instead of one in each of
  /// nine arrays: the instant it last fired in and its mark stamps (dirty / candidate lists,
  /// touched list; 32-bit, restarted by next_id() before they wrap), its trigger constants
  /// (copied from trigger_, which does not change after construction), its broadcast-rate
  /// window, the cause of its pending broadcast, and per kind: a real agent's cost gradient
  /// coefficients (grad(); a = NaN: a smooth cost, evaluated by problem_), a constraint's
  /// residual C y~ - d, the incremental updates since its last exact recompute and a copy of
  /// its virtual agent's mu~ (so that a real agent's g reads one line per constraint, not two:
  /// at n = 1e5 on W3 0.8 fewer last-level misses per broadcast in cachegrind's 4 MiB model).
  /// Hot's part that instants write (a lane's undo record saves this part only).
  struct HotState {
    std::uint32_t fired = 0, stamp = 0, touched = 0;
    std::uint32_t window_count = 0;  ///< broadcasts in the rate window; saturates at 2^32 - 1
    double window_start = 0.0;       ///< the rate window's start (check_broadcast)
    union {
      struct {
        double a, b;
      } grad;  ///< real agent
      struct {
        double resid;
        double mu_tilde;  ///< virt_'s mu~ (broadcast(), reset_virtual()): compute_g reads it here
      } row;              ///< constraint (virtual agent)
    } kind = {{0.0, 0.0}};
    BroadcastCause cause = BroadcastCause::threshold;
    std::uint8_t active = 1;  ///< agent_active_ / row_active_ (sync_active())
    std::uint16_t kinks = 0;  ///< a real agent's logged kinks since kink_epoch (if current)
    union {
      /// Real agent: kink_epoch_ when it entered phys_dirty_ (with its first kink since a batch)
      std::uint32_t kink_epoch;
      /// Constraint: incremental residual updates since its last exact recompute
      std::uint32_t updates;
    } per = {0};
  };
  struct alignas(64) Hot : HotState {
    typename Trigger<double>::Local trigger;  ///< set at construction only
  };
  static_assert(sizeof(HotState) == 48 && sizeof(Hot) == 64, "one cache line per agent");
  std::vector<Hot> hot_;
  /// A kink of real agent `agent`'s plant (the kink logs).
  struct LoggedKink {
    typename AgentType::Kink kink;
    std::uint32_t agent;
  };
  /// What instant_in() works with besides the records: its lists, its ids, and for a lane of
  /// the partitioned loop (Spec) its interior, its undo records and its broadcasts so far.
  /// (A cache line of its own: two lanes' lists side by side would share one between threads.)
  struct alignas(64) Lane {
    std::vector<Index> firing, next, dirty, candidates, touched;
    std::vector<double> deltas;  ///< the firing agents' changes of y~ in a round (by position)
    std::vector<Rescheduled> rescheduled;
    /// Sorts agent lists (firing sets), dropping repeats: by a sweep when a list holds a large
    /// share of all agents (dense instants), else std::sort.
    detail::SweepSort sort;
    std::uint32_t instant_id = 0, stamp_id = 0;
    std::uint32_t step = 1, base = 0;  ///< ids advance by step from base (next_id())
    // ---- a lane of the partitioned loop ----
    detail::EventTree* queue = nullptr;       ///< its interior's queue, by slot - base_slot
    std::size_t base_slot = 0, end_slot = 0;  ///< its interior: slots [base_slot, end_slot)
    /// The same interior by id: agents [agent_lo, agent_lo + agents), constraints [row_lo,
    /// row_lo + rows) (slots increase with the id within each kind, so each is one range).
    std::size_t agent_lo = 0, agents = 0, row_lo = 0, rows = 0;
    /// An id's state before the lane's current instants wrote it (one per id and instant;
    /// 128 bytes, two cache lines: with all of Hot and its alignment, 192).
    struct Saved {
      HotState hot;
      detail::BroadcastLine<double> line;
      double key;
      Index id;
    };
    static_assert(sizeof(Saved) == 128, "two cache lines per undo record");
    std::vector<Saved> undo;
    /// One per instant the lane ran since the last commit: its time and where its undo
    /// records, broadcasts and kink count started.
    struct Ran {
      double t;
      std::size_t undo, events, kinks, kink_log;
    };
    std::vector<Ran> ran;
    std::vector<Broadcast> events;
    /// Not null: the broadcasts of its instants on the whole queue go here, not to the observer
    /// (lane 0 in the partitioned loop: its handed_, behind the phase they follow).
    std::vector<Broadcast>* defer = nullptr;
    std::size_t kinks = 0;  ///< kinks of the instants in `ran` (kinks_ gets them at commit)
    /// The kinks of the lane's plants (agents [plant_lo, plant_hi)) since its last batch,
    /// committed ones first (lane_batch()).
    std::vector<LoggedKink> kink_log;
    Index plant_lo = 0, plant_hi = 0;
    std::vector<std::size_t> kink_offsets;  ///< lane_batch(): by plant - plant_lo
    std::vector<typename AgentType::Kink> grouped;
    std::vector<Index> plants;  ///< lane_batch(): the plants with kinks, in order
    /// Why it stopped: a border or failure at this time (+inf: another reason); at the
    /// phase's limit or its queue's end (windowed); at kLaneInstants (capped).
    double stopped = std::numeric_limits<double>::infinity();
    bool windowed = false, capped = false;
    std::chrono::steady_clock::duration busy{};  ///< its phases' time since balance_lanes()
  };
  std::vector<Rescheduled> rescheduled_;  ///< all-agent reschedulings (queue_all_keys())
  Lane serial_;                ///< the lists and ids of instant() outside the partitioned loop
  std::array<Lane, 2> lanes_;  ///< the partitioned loop's lanes (lane 0 also for its instants
                               ///< on the whole queue)
  /// A lane's border or failure time in its phase (read by the other lane).
  std::unique_ptr<std::atomic<double>[]> lane_stop_ = std::make_unique<std::atomic<double>[]>(2);
  Split split_;
  std::pair<std::size_t, std::size_t> split_at_{0, 0};  ///< split_plan()
  bool split_planned_ = false;
  bool split_on_ = false;           ///< inside run_partitioned(): set_rate() logs kinks by lane
  Index plant_cut_ = 0;             ///< lanes_[1].plant_lo (read by both lanes)
  std::size_t split_mid_ = 0;       ///< the cut's slot (0: the middle one; split_mid())
  std::size_t balance_phases_ = 0;  ///< phases since balance_lanes()
  static constexpr std::size_t kBalancePhases = 256;
  static constexpr double kImbalance = 0.05;  ///< |t0 - t1| / (t0 + t1) that moves the cut
  /// (DriverTestAccess: > 0 moves the cut every recut_test_ phases, whatever the times)
  std::size_t recut_test_ = 0;
  std::size_t lane_kink_budget_ = 1;  ///< a lane's logged kinks before its batch
  bool batch_now_ = false;            ///< this phase starts with both lanes' batches
  PartitionStats stats_;
  std::size_t stretch_ = 0;  ///< run_partitioned(): the last stretch on the whole queue
  /// run_partitioned(): the committed broadcasts not yet handed to the observer (hand_over())
  std::vector<Broadcast> handed_;
  static constexpr std::size_t kHandOver = 16384;  ///< more in handed_: to the observer at once
  double window_ = 1e-6;                           ///< a phase's span of time (run_partitioned())
  static constexpr std::size_t kLaneInstants = 2048;  ///< at most per lane and phase
  static constexpr std::size_t kMinKept = 64;         ///< per phase, on average, or the serial loop
  static constexpr Index kMinPartition = 4096;        ///< fewer agents and constraints: serial

  std::vector<double> cz_;
  std::size_t continuous_rhs_ = 0;

  double state_bound_ = std::numeric_limits<double>::infinity();
  double mu_bound_ = std::numeric_limits<double>::infinity();
  double rate_limit_ = -1.0;

  std::unique_ptr<detail::ThreadPool> pool_;
  std::vector<Index> traced_;
  /// The physical layer's kinks since the last batch, in the order they happened (set_rate()),
  /// and the agents they belong to (each once: hot_'s kink_epoch).
  std::vector<LoggedKink> kink_log_;
  std::vector<Index> phys_dirty_;
  std::uint32_t kink_epoch_ = 1;
  std::size_t kink_budget_ = 1 << 16;   ///< size_kink_log(): the budget, at most 2^32 - 1
  std::size_t agent_kink_budget_ = 64;  ///< options_.agent_kink_budget, at most 65535
  // The batch of start_batch(): written by this thread before it starts and by its prologue
  // (group_batch()), read by its items; this thread touches none of them while it runs.
  std::vector<LoggedKink> batch_log_;
  std::vector<Index> batch_agents_;
  /// batch_log_'s kinks by agent (copies: each agent's are then read in order, where positions
  /// into the log read a line per kink on dense problems - W4 n = 1e3, exact: 1.6x slower)
  std::unique_ptr<typename AgentType::Kink[]> batch_grouped_;
  std::size_t grouped_room_ = 0;  ///< batch_grouped_'s length
  std::size_t log_room_ = 0;      ///< the logs' reserve: the most kinks one batch can hold

  std::vector<std::size_t> batch_offsets_, batch_cursor_;  ///< k's kinks: [offsets[k], [k + 1])
  std::vector<std::uint32_t> batch_slot_;                  ///< agent -> its batch position
  detail::SweepSort batch_sort_;
  double batch_t_ = 0.0;
  bool batch_to_t_ = true;       ///< a catch-up's batch: its agents' plants to batch_t_
  std::size_t batch_parts_ = 1;  ///< a dense batch's parts (run_batch_part())
  std::optional<KktSolution> optimum_;
  std::size_t kinks_ = 0;             ///< kinks_total()
  std::vector<char> plant_failed_;    ///< by agent: its plant failed in a batch (fail_plant())
  std::exception_ptr plant_failure_;  ///< the earliest of them, for the next catch-up
  std::unique_ptr<std::mutex> plant_failure_mutex_ = std::make_unique<std::mutex>();
};

}  // namespace etopt
