// simulate.cpp - from the spec to etopt::Driver, the run and its outputs.
#include "simulate.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "etopt/etopt.hpp"
#include "output.hpp"

namespace etopt_sim {

namespace {

namespace fs = std::filesystem;
using Plant = etopt::FunctionPlant;
using AgentType = etopt::Agent<Plant>;
using DriverType = etopt::Driver<Plant>;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

std::string fmt(double v, int digits = 10) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

bool threshold_family(etopt::TriggerRule r) {
  return r == etopt::TriggerRule::decentralized || r == etopt::TriggerRule::absolute ||
         r == etopt::TriggerRule::mixed;
}

/// who: the agent id (named by a numerical failure when f or f' is not finite in the run).
etopt::Cost make_cost(const CostSpec& c, const std::string& who) {
  if (c.quadratic) return etopt::Cost::quadratic(c.a, c.b, c.c);
  const Expression f = c.f, df = c.df;
  constexpr double no_time = std::numeric_limits<double>::quiet_NaN();
  return etopt::Cost::smooth([f, who](double z) { return f.run_value(0.0, no_time, z, who); },
                             [df, who](double z) { return df.run_value(0.0, no_time, z, who); },
                             {c.lo, c.hi});
}

/// Runs fn; a non-finite expression value while the model is built (the KKT solve, curvature
/// sampling) is an input error at that expression, not a numerical failure of the run.
template <class F>
auto at_build(F&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const ExpressionFailure& e) {
    std::string msg = e.what();
    const std::string prefix = e.loc().text() + ": ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    const auto cut = msg.find("; likely cause");
    if (cut != std::string::npos) msg.resize(cut);
    throw InputError(e.loc(), msg +
                                  " while the model is built; expected an expression that is "
                                  "finite on the whole real line");
  }
}

/// Samples f'' of an expression cost against its stated bounds (the library's check, run on
/// one agent so that the message points at that agent's curvature).
void check_curvature(const Spec& spec, const CostSpec& c, const Loc& loc, const std::string& id,
                     const std::string& where) {
  if (c.quadratic) return;
  etopt::SparseMatrix C(1, 1);
  C.insert(0, 0) = 1.0;
  etopt::ProblemOptions o;
  o.check_curvature = true;
  o.curvature_sample_lo = spec.curvature_sample_lo;
  o.curvature_sample_hi = spec.curvature_sample_hi;
  try {
    at_build([&] {
      etopt::Problem probe({make_cost(c, id)}, C, Eigen::VectorXd::Zero(1), o, {id}, {"probe"});
      return 0;
    });
  } catch (const etopt::invalid_model& e) {
    std::string msg = e.what();
    if (msg.rfind(id + ": ", 0) == 0) msg = msg.substr(id.size() + 2);
    throw InputError(loc, where + ": " + msg + " (f'' sampled on problem.curvature_sample = [" +
                              fmt(spec.curvature_sample_lo) + ", " + fmt(spec.curvature_sample_hi) +
                              "]); expected bounds that hold there");
  }
}

std::string signal_name(int sig) {
  switch (sig) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    case 0:
      return "the run budget";
    default:
      return "signal " + std::to_string(sig);
  }
}

/// Watches the plants' right-hand sides during a run (they are the only code that runs while
/// the physical layer is stepped, between the driver's callbacks): polls the interrupt flag,
/// and stops a stepper that cannot make progress - one whose pace, measured over windows of
/// evaluations, would need more than max_evaluations right-hand-side evaluations of one agent
/// to reach t_end (a stiff plant, eps too small for the tolerances or max_dt).
struct RunGuard {
  const volatile std::sig_atomic_t* interrupt = nullptr;
  double t_end = 0.0;
  double max_evaluations = 0.0;  ///< per agent over the run; <= 0: no check
  std::size_t budget = 0;        ///< all agents together (the fuzzer); 0: none
  mutable std::atomic<std::size_t> total{0};
};

/// One agent's counter, shared by the copies of its plant's rate function.
class EvalMonitor {
 public:
  EvalMonitor(const RunGuard* guard, std::string who, double eps)
      : guard_(guard), who_(std::move(who)), eps_(eps) {}
  void operator()(double t) {
    max_t_ = std::max(max_t_, t);
    if ((++count_ & (poll_every - 1)) == 0) poll();
  }
  void set_tolerances(double rel_tol, double abs_tol, double max_dt) {
    rel_tol_ = rel_tol, abs_tol_ = abs_tol, max_dt_ = max_dt;
  }

 private:
  static constexpr std::size_t poll_every = std::size_t{1} << 14;
  static constexpr std::size_t window = std::size_t{1} << 17;
  void poll() {
    if (!guard_) return;
    if (guard_->interrupt && *guard_->interrupt) {
      const int sig = static_cast<int>(*guard_->interrupt);
      throw Interrupted(sig, max_t_, "interrupted by " + signal_name(sig));
    }
    if (guard_->budget && guard_->total.fetch_add(poll_every) + poll_every > guard_->budget)
      throw Interrupted(0, max_t_, "evaluation budget reached");
    if (!(guard_->max_evaluations > 0)) return;
    if (window_count_ == 0) {
      window_count_ = count_, window_t_ = max_t_;
      return;
    }
    const std::size_t evaluations = count_ - window_count_;
    if (evaluations < window) return;
    const double advanced = max_t_ - window_t_;
    const double projected = advanced > 0
                                 ? static_cast<double>(evaluations) * guard_->t_end / advanced
                                 : std::numeric_limits<double>::infinity();
    if (projected > guard_->max_evaluations) {
      std::ostringstream os;
      os.precision(6);
      os << who_ << ": the stepper cannot make progress near t = " << max_t_ << ": " << evaluations
         << " evaluations of the plant advanced t by only " << advanced << " s, about " << projected
         << " would be needed to reach t_end = " << guard_->t_end
         << " (limit simulation.integrator.max_evaluations = " << guard_->max_evaluations
         << "); likely cause: ";
      if (rel_tol_ < 1e-14 && abs_tol_ < 1e-14) {
        os << "tolerances too tight for double precision (rel_tol = " << rel_tol_
           << ", abs_tol = " << abs_tol_ << "; use rel_tol >= 1e-14)";
      } else {
        os << "eps = " << eps_ << " too small for the tolerances (rel_tol = " << rel_tol_
           << ", abs_tol = " << abs_tol_ << ")";
        if (max_dt_ > 0) os << " or max_dt = " << max_dt_;
        os << ", or a stiff plant (the explicit stepper needs steps of about eps), or a plant or "
              "disturbance expression that is singular or jumps near t = "
           << max_t_;
      }
      throw etopt::numerical_failure(os.str(), who_, max_t_);
    }
    window_count_ = count_, window_t_ = max_t_;
  }

  const RunGuard* guard_;
  std::string who_;
  double eps_;
  double rel_tol_ = 0.0, abs_tol_ = 0.0, max_dt_ = 0.0;
  std::size_t count_ = 0, window_count_ = 0;
  double max_t_ = -std::numeric_limits<double>::infinity();
  double window_t_ = 0.0;
};

/// One term of a plant's right-hand side (p, dp or w) as the run evaluates it: an expression
/// that is affine in x and free of t (Expression::affine_in_x, checked against muparser's
/// values) as c0 + c1 x without muparser, the constant 0 not at all, any other by muparser.
struct Term {
  Expression expr;
  std::optional<std::pair<double, double>> affine;
  bool zero() const { return affine && affine->first == 0.0 && affine->second == 0.0; }
  double operator()(double x, double t, const std::string& who) const {
    return affine ? affine->first + affine->second * x : expr.run_value(x, t, 0.0, who);
  }
};

/// The plant of agent a as callables. Per right-hand side of the odeint path the observer needs
/// p(y + e) - p(y) and the rate p(x) + dp(x) + (b + db) u + w(t): for an affine p the increment
/// is c1 e, and where p and dp are both left to muparser their sum is one expression (one
/// evaluation instead of two; a non-finite sum is reported by the term that is not finite).
etopt::FunctionPlant make_plant(const AgentSpec& a, const Term& p, const Term& dp, const Term& w,
                                const std::shared_ptr<EvalMonitor>& monitor,
                                std::optional<etopt::LinearCoefficients> linear) {
  const std::string who = a.id;
  const double gain = a.plant.b + a.plant.db;
  std::optional<Expression> sum;
  if (!p.affine && !dp.affine) {
    try {
      sum = Expression::compile("(" + p.expr.text() + ")+(" + dp.expr.text() + ")",
                                Expression::x | Expression::t, a.params, p.expr.loc(),
                                "agent " + who + ": plant.p + plant.dp");
    } catch (const InputError&) {  // (not expected: both parts compiled) evaluate them apart
    }
  }
  const bool with_dp = !dp.zero(), with_w = !w.zero();
  etopt::FunctionPlant::Rate rate;
  if (sum)
    rate = [p, dp, w, sum = *sum, gain, who, with_w, monitor](double x, double u, double t) {
      (*monitor)(t);
      double v;
      try {
        v = sum.run_value(x, t, 0.0, who);
      } catch (const ExpressionFailure&) {
        p(x, t, who), dp(x, t, who);  // the term that is not finite is the one to name
        throw;                        // both are: their sum overflowed
      }
      v += gain * u;
      return with_w ? v + w(0.0, t, who) : v;
    };
  else
    rate = [p, dp, w, gain, who, with_dp, with_w, monitor](double x, double u, double t) {
      (*monitor)(t);
      double v = p(x, t, who);
      if (with_dp) v += dp(x, t, who);
      v += gain * u;
      return with_w ? v + w(0.0, t, who) : v;
    };
  etopt::FunctionPlant plant([p, who](double x, double t) { return p(x, t, who); }, a.plant.b,
                             std::move(rate), a.plant.lipschitz, a.plant.rho_b, linear);
  if (p.affine)
    plant.set_nominal_increment(
        [c1 = p.affine->second](double, double e, double) { return c1 * e; });
  return plant;
}

/// Everything built from the spec.
struct Model {
  std::unique_ptr<DriverType> driver;
  std::vector<double> gamma, r_min;  ///< n + m (family rules)
  double kappa = 0.0;
  double gamma_bound = 0.0, kappa_bound = 0.0;
  int rank = 0;
  int linear_plants = 0;  ///< plants recognised as exactly linear
  double rho = 0.0, normalisation = 1.0, M_lo = 0.0, M_hi = 0.0;
  std::vector<std::string> warnings;  ///< spec warnings + driver warnings
};

Model build(const Spec& spec, const RunGuard* guard = nullptr) {
  Model model;
  const int n = spec.n(), m = spec.m();
  std::vector<std::string> ids, names;
  for (const auto& a : spec.agents)
    ids.push_back(a.id);
  for (const auto& c : spec.constraints)
    names.push_back(c.name);

  // ---- problem
  std::vector<etopt::Cost> costs;
  for (int i = 0; i < n; ++i) {
    const auto& c = spec.costs[static_cast<std::size_t>(i)];
    check_curvature(spec, c, c.curvature_loc, ids[static_cast<std::size_t>(i)],
                    "problem.costs." + ids[static_cast<std::size_t>(i)]);
    costs.push_back(make_cost(c, ids[static_cast<std::size_t>(i)]));
    // The scaled curvature must stay a positive finite double: M_lo = 0 or M_hi = inf would
    // reach the KKT solve and the gamma bound as 0 / inf / nan.
    const auto b = costs.back().bounds();
    const double lo = spec.sim.cost_scale * b.lo, hi = spec.sim.cost_scale * b.hi;
    if (!(lo > 0.0 && std::isfinite(hi)))
      throw InputError(c.loc, "problem.costs." + ids[static_cast<std::size_t>(i)] +
                                  ": f'' x cost_scale is [" + fmt(lo) + ", " + fmt(hi) +
                                  "] (f'' in [" + fmt(b.lo) + ", " + fmt(b.hi) +
                                  "], cost_scale = " + fmt(spec.sim.cost_scale) +
                                  "); expected a curvature that stays positive and finite "
                                  "after scaling (rescale the costs or cost_scale)");
  }
  etopt::SparseMatrix C(m, n);
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd d(m);
  for (int l = 0; l < m; ++l) {
    const auto& c = spec.constraints[static_cast<std::size_t>(l)];
    for (const auto& [i, coef] : c.terms)
      trip.emplace_back(l, i, coef);
    d[l] = c.rhs;
  }
  C.setFromTriplets(trip.begin(), trip.end());
  etopt::ProblemOptions po;
  po.cost_scale = spec.sim.cost_scale;
  po.check_curvature = false;  // done per agent above
  po.curvature_sample_lo = spec.curvature_sample_lo;
  po.curvature_sample_hi = spec.curvature_sample_hi;
  std::optional<etopt::Problem> problem;
  try {
    at_build([&] {
      problem.emplace(std::move(costs), C, d, po, ids, names);
      return 0;
    });
  } catch (const etopt::inconsistent_constraints& e) {
    // At a right-hand side among the rows involved that a --set gave, else at the row named.
    const auto& rows = e.rows();
    Loc where = spec.constraints[static_cast<std::size_t>(rows.front())].loc;
    for (const auto l : rows) {
      const Loc& rhs = spec.constraints[static_cast<std::size_t>(l)].rhs_loc;
      if (rhs.source && rhs.line == 0) {
        where = rhs;
        break;
      }
    }
    throw InputError(where, e.what());
  } catch (const etopt::invalid_model& e) {
    const std::string msg = e.what();
    for (const auto& c : spec.constraints)
      if (msg.find("constraint " + c.name + " ") != std::string::npos) throw InputError(c.loc, msg);
    throw InputError(spec.constraints_loc, msg);
  }

  // ---- graph
  etopt::Graph graph(n);
  for (const auto& [i, j] : spec.edges)
    graph.add_edge(i, j);
  if (!graph.connected()) {
    const auto dist = graph.distances_from(0);
    std::vector<std::string> cut;
    for (int i = 0; i < n; ++i)
      if (dist[static_cast<std::size_t>(i)] < 0) cut.push_back(ids[static_cast<std::size_t>(i)]);
    const std::size_t shown = std::min<std::size_t>(cut.size(), 10);
    std::string list = join(
        std::vector<std::string>(cut.begin(), cut.begin() + static_cast<std::ptrdiff_t>(shown)));
    if (shown < cut.size()) list += ", ... (" + std::to_string(cut.size()) + " agents)";
    throw InputError(spec.edges_loc, "network.edges: the communication graph is not connected: " +
                                         list + " cannot be reached from " + ids[0] +
                                         "; expected a connected graph (add edges joining them)");
  }
  if (spec.sim.augmented && spec.sim.require_compatibility) {
    if (auto miss = problem->first_missing_edge(graph)) {
      const auto [l, j, k] = *miss;
      const auto& c = spec.constraints[static_cast<std::size_t>(l)];
      const std::string a = ids[static_cast<std::size_t>(j)], b = ids[static_cast<std::size_t>(k)];
      throw InputError(
          c.loc,
          "constraint " + c.name + " couples " + a + " and " + b +
              ", which are not adjacent in network.edges (C is not compatible with the graph, "
              "as the augmented Lagrangian needs); expected edge [" +
              a + ", " + b +
              "] in network.edges, or simulation.lagrangian: regular, or "
              "simulation.require_compatibility: false");
    }
  }
  model.rank = static_cast<int>(problem->rank());
  model.rho = problem->rho_CtC();
  model.normalisation = problem->normalisation();
  model.M_lo = problem->M_lo();
  model.M_hi = problem->M_hi();

  // ---- trigger
  const auto& ts = spec.sim.trigger;
  model.gamma_bound = etopt::admissible_gamma(model.M_lo, model.M_hi);
  model.kappa_bound = etopt::admissible_kappa(model.M_lo, model.M_hi);
  auto params =
      etopt::Trigger<double>::automatic(ts.rule, n + m, model.gamma_bound, model.kappa_bound);
  params.form = ts.form;
  params.period = ts.period;
  params.threshold = ts.threshold;
  if (ts.kappa) params.kappa = *ts.kappa;
  const bool family = threshold_family(ts.rule);
  for (int a = 0; a < n + m; ++a) {
    const auto k = static_cast<std::size_t>(a);
    if (ts.gamma.value[k]) params.gamma[k] = *ts.gamma.value[k];
    if (family && !ts.gamma.value[k] && !(params.gamma[k] > 0 && std::isfinite(params.gamma[k])))
      throw InputError(ts.gamma.key_loc,
                       "simulation.trigger.gamma of " + spec.name_of(a) +
                           " = auto: the admissible bound is " + fmt(model.gamma_bound) +
                           " (M_lo = " + fmt(model.M_lo) + ", M_hi = " + fmt(model.M_hi) +
                           ", cost_scale = " + fmt(spec.sim.cost_scale) +
                           "); expected costs and cost_scale that keep M_lo and M_hi well inside "
                           "the range of doubles, or an explicit gamma");
    params.r_min[k] = ts.r_min.value[k] ? *ts.r_min.value[k] : 0.5 * params.gamma[k];
    if (family && !(params.r_min[k] < params.gamma[k])) {
      const Loc& where = ts.r_min.value[k] ? ts.r_min.loc[k] : ts.gamma.loc[k];
      throw InputError(
          where, "simulation.trigger.r_min of " + spec.name_of(a) + " = " + fmt(params.r_min[k]) +
                     ": expected 0 < r_min < gamma = " + fmt(params.gamma[k]) +
                     (ts.gamma.value[k] ? "" : " (auto)") +
                     " (the synchronisation window must be shorter than the dwell time)");
    }
  }
  model.gamma = params.gamma;
  model.r_min = params.r_min;
  model.kappa = params.kappa;
  std::vector<std::string> all_names = ids;
  all_names.insert(all_names.end(), names.begin(), names.end());
  std::optional<etopt::Trigger<double>> trigger;
  try {
    trigger.emplace(params, n + m, all_names);
  } catch (const etopt::invalid_model& e) {
    throw InputError(ts.gamma.key_loc, e.what());
  }

  // ---- agents
  std::vector<AgentType> agents;
  agents.reserve(static_cast<std::size_t>(n));
  for (const auto& a : spec.agents) {
    const Term p{a.plant.p, a.plant.p.affine_in_x()}, dp{a.plant.dp, a.plant.dp.affine_in_x()};
    const Term w{a.plant.w, a.plant.w.affine_in_x()};
    const double gain = a.plant.b + a.plant.db;
    // An exactly linear, time-invariant plant (p = a x, dp = da x, w = 0) can be propagated in
    // closed form between kinks (simulation.integrator.exact_linear).
    std::optional<etopt::LinearCoefficients> linear;
    if (a.plant.given) {
      const auto &pa = p.affine, &da = dp.affine, &wa = w.affine;
      if (pa && da && wa && pa->first == 0.0 && da->first == 0.0 && wa->first == 0.0 &&
          wa->second == 0.0)
        linear = etopt::LinearCoefficients{pa->second, a.plant.b, pa->second + da->second, gain};
    }
    if (linear) ++model.linear_plants;
    auto monitor = std::make_shared<EvalMonitor>(guard, a.id, a.observer.eps);
    monitor->set_tolerances(spec.sim.rel_tol, spec.sim.abs_tol, spec.sim.max_dt);
    etopt::LadrcObserver<double> observer(a.observer, "agent " + a.id + ": observer");
    agents.emplace_back(a.id, make_plant(a, p, dp, w, monitor, linear), observer, a.x0);
  }

  // ---- driver
  etopt::DriverOptions opt;
  opt.lagrangian = spec.sim.augmented ? etopt::Lagrangian::augmented : etopt::Lagrangian::regular;
  opt.physical = spec.sim.physical;
  opt.require_compatibility = spec.sim.require_compatibility;
  opt.integrator.rel_tol = spec.sim.rel_tol;
  opt.integrator.abs_tol = spec.sim.abs_tol;
  opt.integrator.max_dt = spec.sim.max_dt;
  opt.event_tol = spec.sim.event_tol;
  opt.predict_roots = spec.sim.predict_roots;
  opt.integrator.exact_linear = spec.sim.exact_linear;
  opt.threads = spec.sim.threads;
  opt.partition = spec.sim.partition == "off"      ? etopt::DriverOptions::Partition::off
                  : spec.sim.partition == "always" ? etopt::DriverOptions::Partition::always
                                                   : etopt::DriverOptions::Partition::automatic;
  opt.state_bound = spec.sim.state_bound;
  opt.max_broadcast_rate = spec.sim.max_broadcast_rate;
  model.driver = std::make_unique<DriverType>(std::move(*problem), std::move(graph),
                                              std::move(*trigger), std::move(agents), opt);
  for (const auto& sc : spec.scenario) {
    etopt::ScenarioChange change;
    switch (sc.kind) {
      case ScenarioSpec::Kind::rhs_value:
        change = etopt::ScenarioChange::rhs_value(sc.at, sc.index, sc.value);
        break;
      case ScenarioSpec::Kind::rhs_scale:
        change = etopt::ScenarioChange::rhs_scale(sc.at, sc.index, sc.value);
        break;
      case ScenarioSpec::Kind::cost:
        check_curvature(spec, sc.cost, sc.cost.loc, ids[static_cast<std::size_t>(sc.index)],
                        sc.name + ": the new cost of " + ids[static_cast<std::size_t>(sc.index)]);
        change = etopt::ScenarioChange::cost_change(
            sc.at, sc.index, make_cost(sc.cost, ids[static_cast<std::size_t>(sc.index)]));
        break;
      case ScenarioSpec::Kind::disconnect: {
        std::vector<etopt::Index> list(sc.agents.begin(), sc.agents.end());
        change = etopt::ScenarioChange::disconnect(sc.at, std::move(list));
        break;
      }
    }
    change.label = sc.label;
    model.driver->schedule(std::move(change));
  }
  model.warnings = spec.warnings;
  for (const auto& w : model.driver->warnings())
    model.warnings.push_back(w);
  return model;
}

Json per_agent_values(const Spec& spec, const std::vector<double>& v, bool present) {
  Json j = Json::object();
  for (int a = 0; a < spec.n() + spec.m(); ++a) {
    if (present)
      add_new_key(j, spec.name_of(a), v[static_cast<std::size_t>(a)]);
    else
      add_new_key(j, spec.name_of(a), nullptr);
  }
  return j;
}

/// The part of summary.json known before the run.
Json summary_head(const Spec& spec, const Model* model) {
  Json j;
  j["status"] = "running";
  j["version"] = ETOPT_VERSION_STRING;
  j["config_file"] = spec.config_path;
  j["n"] = spec.n();
  j["m"] = spec.m();
  if (!model) return j;
  const auto rule = spec.sim.trigger.rule;
  const bool family = threshold_family(rule);
  j["rank"] = model->rank;
  j["rho_CtC"] = model->rho;
  j["M_lo"] = model->M_lo;
  j["M_hi"] = model->M_hi;
  j["gamma_bound"] = model->gamma_bound;
  j["kappa_bound"] = model->kappa_bound;
  j["rule"] = etopt::to_string(rule);
  if (rule == etopt::TriggerRule::continuous)
    j["gamma"] = per_agent_values(
        spec, std::vector<double>(static_cast<std::size_t>(spec.n() + spec.m()), 0.0), true);
  else
    j["gamma"] = per_agent_values(spec, model->gamma, family);
  j["r_min"] = per_agent_values(spec, model->r_min, family);
  if (rule == etopt::TriggerRule::centralized) j["kappa"] = model->kappa;
  if (rule == etopt::TriggerRule::periodic) j["period"] = spec.sim.trigger.period;
  j["linear_plants"] = model->linear_plants;
  return j;
}

/// Progress line on a terminal: simulated time, broadcasts so far, ETA.
class Progress {
 public:
  Progress(bool on, double t_end) : on_(on), t_end_(t_end), start_(Clock::now()), last_(start_) {}
  void update(double t, std::size_t broadcasts) {
    if (!on_) return;
    const auto now = Clock::now();
    if (now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = t > 0 ? elapsed * (t_end_ - t) / t : 0.0;
    std::fprintf(stderr, "\r  t = %.4g / %.4g s (%3.0f%%), %zu broadcasts, ETA %.0f s   ", t,
                 t_end_, 100.0 * t / t_end_, broadcasts, eta);
    std::fflush(stderr);
    shown_ = true;
  }
  void clear() {
    if (shown_) std::fprintf(stderr, "\r%*s\r", 79, "");
    shown_ = false;
  }

 private:
  bool on_;
  double t_end_;
  Clock::time_point start_, last_;
  bool shown_ = false;
};

/// Streams the run into the CSV files and collects what summary.json needs.
class Recorder : public etopt::NullObserver {
 public:
  Recorder(const Spec& spec, DriverType& driver, const std::string& dir, const RunOptions& options)
      : spec_(spec),
        driver_(driver),
        options_(options),
        progress_(options.progress && !options.quiet, spec.sim.t_end),
        csv_(dir, names_of(spec), spec.sim.threads >= 2) {}

  void on_sample(double t, etopt::SampleView& v) {
    poll(t);
    const bool physical = spec_.sim.physical;
    for (int i = 0; i < spec_.n(); ++i) {
      if (!spec_.traced[static_cast<std::size_t>(i)]) continue;
      const auto s = v.agent(i);
      const std::string& id = spec_.agents[static_cast<std::size_t>(i)].id;
      // The last line of defence: no non-finite number reaches the files (physical: false
      // writes nan for u, e_hat, ebar_hat by definition).
      check(id, "y", s.y, t);
      check(id, "y_tilde", s.y_tilde, t);
      if (physical) {
        check(id, "x", s.x, t);
        check(id, "u", s.u, t);
        check(id, "e_hat", s.e_hat, t);
        check(id, "ebar_hat", s.ebar_hat, t);
      }
      csv_.trace(t, static_cast<std::size_t>(i), {s.x, s.y, s.y_tilde, s.u, s.e_hat, s.ebar_hat});
    }
    for (int l = 0; l < spec_.m(); ++l) {
      const std::string& name = spec_.constraints[static_cast<std::size_t>(l)].name;
      const double mu = v.mu(l), mu_tilde = v.mu_tilde(l);
      check(name, "mu", mu, t);
      check(name, "mu_tilde", mu_tilde, t);
      csv_.multiplier(t, static_cast<std::size_t>(spec_.n()) + static_cast<std::size_t>(l), mu,
                      mu_tilde);
    }
    last_t_ = t;
    reached_ = std::max(reached_, t);
    ++samples_;
    progress_.update(t, broadcasts_);
    if (options_.max_samples && samples_ >= options_.max_samples)
      throw Interrupted(0, reached_, "sample budget reached");
  }
  void on_broadcast(const etopt::Broadcast& b) {
    poll(b.t);
    if (!std::isfinite(b.value))
      check(spec_.name_of(static_cast<int>(b.agent)), "the broadcast value", b.value, b.t);
    csv_.event(b.t, static_cast<std::size_t>(b.agent), etopt::to_string(b.cause), b.value);
    reached_ = std::max(reached_, b.t);
    ++broadcasts_;
    if (options_.max_broadcasts && broadcasts_ >= options_.max_broadcasts)
      throw Interrupted(0, reached_, "broadcast budget reached");
  }
  void on_warning(const std::string& w) {
    if (std::find(warnings_.begin(), warnings_.end(), w) == warnings_.end()) warnings_.push_back(w);
    if (!options_.quiet) {
      progress_.clear();
      std::fprintf(stderr, "etopt_sim: warning: %s\n", w.c_str());
    }
  }
  void on_scenario(double t, etopt::SampleView& v, const etopt::ScenarioChange& /*change*/) {
    if (!scenario_errors_.empty() && scenario_errors_.back()["at"].get<double>() == t) return;
    const auto& opt = driver_.optimum();
    double ey = 0.0, ex = 0.0;
    for (int i = 0; i < spec_.n(); ++i) {
      if (!v.agent_active(i)) continue;
      const auto s = v.agent(i);
      ey = std::max(ey, std::abs(s.y - opt.x[i]));
      ex = std::max(ex, std::abs(s.x - opt.x[i]));
    }
    Json e;
    e["at"] = t;
    e["max_abs_y_error"] = ey;
    e["max_abs_x_error"] = ex;
    scenario_errors_.push_back(e);
  }

  /// Flushes, syncs and closes the CSV files (still .part); throws OutputError on a write error.
  void finish() {
    progress_.clear();
    csv_.start_sync();
    csv_.finish();
  }
  /// Renames the finished files to their final names (all or none).
  void publish() { csv_.publish(); }
  void unpublish() noexcept { csv_.unpublish(); }
  void abandon() noexcept {
    progress_.clear();
    csv_.abandon();
  }
  double time_reached() const { return reached_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const Json& scenario_errors() const { return scenario_errors_; }
  double last_sample_time() const { return last_t_; }
  std::size_t samples() const { return samples_; }

 private:
  const Spec& spec_;
  DriverType& driver_;
  RunOptions options_;
  Progress progress_;
  CsvWriter csv_;  ///< traces.csv, multipliers.csv, events.csv
  std::vector<std::string> warnings_;
  Json scenario_errors_ = Json::array();
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
  double reached_ = 0.0;
  std::size_t samples_ = 0, broadcasts_ = 0;

  void poll(double t) {
    if (options_.interrupt && *options_.interrupt) {
      const int sig = static_cast<int>(*options_.interrupt);
      throw Interrupted(sig, std::max(reached_, t),
                        std::string("interrupted by ") + signal_name(sig));
    }
  }
  /// The agent ids, then the constraint names: Broadcast::agent's names.
  static std::vector<std::string> names_of(const Spec& spec) {
    std::vector<std::string> names;
    names.reserve(static_cast<std::size_t>(spec.n()) + static_cast<std::size_t>(spec.m()));
    for (int a = 0; a < spec.n() + spec.m(); ++a)
      names.push_back(spec.name_of(a));
    return names;
  }
  static void check(const std::string& who, const char* what, double v, double t) {
    if (std::isfinite(v)) return;
    std::ostringstream os;
    os.precision(17);
    os << who << ": " << what << " = " << v << " at t = " << t
       << " is not finite; likely cause: a diverging or unstable state that the library's "
          "checks did not catch (lower gamma or cost_scale, or set simulation.state_bound)";
    throw etopt::numerical_failure(os.str(), who, t);
  }
};

Json params_json(const Spec& spec) {
  Json j = Json::object();
  for (const auto& a : spec.agents) {
    Json p = Json::object();
    for (const auto& [name, value] : a.params)
      add_new_key(p, name, value);
    add_new_key(j, a.id, std::move(p));
  }
  return j;
}

void print_number_table(std::ostream& out, const std::vector<std::string>& names,
                        const std::vector<double>& v) {
  std::size_t width = 0;
  for (const auto& s : names)
    width = std::max(width, s.size());
  for (std::size_t k = 0; k < names.size(); ++k)
    out << "  " << std::left << std::setw(static_cast<int>(width)) << names[k] << "  "
        << fmt(v[k], 12) << "\n";
}

void print_trigger_values(std::ostream& out, const Spec& spec, const char* what,
                          const std::vector<double>& v, const PerAgent& given,
                          const char* auto_text) {
  bool all_auto = true, all_equal = true;
  for (std::size_t k = 0; k < v.size(); ++k) {
    all_auto = all_auto && !given.value[k];
    all_equal = all_equal && v[k] == v[0];
  }
  if (v.empty()) return;
  if (all_equal) {
    out << "  " << what << " = " << fmt(v[0]) << " for every agent and constraint"
        << (all_auto ? std::string(" (auto: ") + auto_text + ")" : std::string()) << "\n";
    return;
  }
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  out << "  " << what << " in [" << fmt(*lo) << ", " << fmt(*hi) << "]";
  constexpr std::size_t listed = 40;
  std::vector<std::size_t> shown;
  std::vector<double> rest;  // the auto values left out of a long table
  for (std::size_t a = 0; a < v.size(); ++a) {
    if (v.size() <= listed || given.value[a])
      shown.push_back(a);
    else
      rest.push_back(v[a]);
  }
  if (shown.size() > listed) {
    out << " (" << v.size() << " values, " << shown.size()
        << " given; a run's summary.json lists them)\n";
    return;
  }
  if (shown.empty()) {
    out << " (" << v.size() << " values, all auto: " << auto_text << ")\n";
    return;
  }
  out << (rest.empty() ? std::string(":") : " (" + std::to_string(v.size()) + " values), given:")
      << "\n";
  std::vector<std::string> names;
  std::vector<double> values;
  for (const std::size_t a : shown) {
    names.push_back(spec.name_of(static_cast<int>(a)) + (given.value[a] ? "" : " (auto)"));
    values.push_back(v[a]);
  }
  print_number_table(out, names, values);
  if (rest.empty()) return;
  const auto [rlo, rhi] = std::minmax_element(rest.begin(), rest.end());
  out << "  auto (" << auto_text << ") for the other " << rest.size() << ": "
      << (*rlo == *rhi ? fmt(*rlo) : "[" + fmt(*rlo) + ", " + fmt(*rhi) + "]") << "\n";
}

}  // namespace

void validate(const Spec& spec, std::ostream& out) {
  Model model = build(spec);
  auto& drv = *model.driver;
  const auto& ts = spec.sim.trigger;
  out << "config: " << spec.config_path << " (seed " << spec.seed << ")\n";
  out << "n = " << spec.n() << " agents, m = " << spec.m()
      << " constraints, rank(C) = " << model.rank
      << (model.rank < spec.m() ? " (rank-deficient)" : "") << "\n";
  out << "rho(C^T C) = " << fmt(model.rho) << " (C and d are divided by "
      << fmt(model.normalisation) << ")\n";
  out << "cost_scale = " << fmt(spec.sim.cost_scale) << ": M_lo = " << fmt(model.M_lo)
      << ", M_hi = " << fmt(model.M_hi) << "\n";
  out << "admissible gamma bound = " << fmt(model.gamma_bound)
      << "  (gamma^2 < min{1/12, M_lo^2 / (2 (5 + 3 M_hi)(M_hi + 2))})\n";
  out << "admissible kappa bound = " << fmt(model.kappa_bound)
      << "  (kappa < min{1/2, 2 M_lo / (5 + 3 M_hi)})\n";
  out << "trigger: rule " << etopt::to_string(ts.rule) << ", form "
      << (ts.form == etopt::TriggerForm::proof ? "proof" : "paper_literal") << "\n";
  switch (ts.rule) {
    case etopt::TriggerRule::continuous:
      out << "  gamma = 0 (continuous baseline: y~ = y at all times)\n";
      break;
    case etopt::TriggerRule::periodic:
      out << "  period = " << fmt(ts.period) << " s\n";
      break;
    case etopt::TriggerRule::centralized:
      out << "  kappa = " << fmt(model.kappa) << (ts.kappa ? "" : " (auto: 0.5 x bound)") << "\n";
      break;
    default:
      print_trigger_values(out, spec, "gamma", model.gamma, ts.gamma, "0.9 x bound");
      print_trigger_values(out, spec, "r_min", model.r_min, ts.r_min, "0.5 x gamma");
      if (ts.rule != etopt::TriggerRule::decentralized)
        out << "  threshold = " << fmt(ts.threshold) << "\n";
  }
  const auto& opt = at_build([&]() -> const etopt::KktSolution& { return drv.optimum(); });
  std::vector<std::string> ids, names;
  for (const auto& a : spec.agents)
    ids.push_back(a.id);
  for (const auto& c : spec.constraints)
    names.push_back(c.name);
  out << "KKT optimum x*:\n";
  print_number_table(out, ids, std::vector<double>(opt.x.data(), opt.x.data() + opt.x.size()));
  if (spec.m() > 0) {
    out << "multipliers mu* (normalised problem"
        << (model.rank < spec.m() ? "; one point of an affine set" : "") << "):\n";
    print_number_table(out, names,
                       std::vector<double>(opt.mu.data(), opt.mu.data() + opt.mu.size()));
  }
  if (spec.sim.physical)
    out << "physical layer: " << model.linear_plants << " of " << spec.n()
        << " plants exactly linear"
        << (spec.sim.exact_linear ? " (propagated in closed form)"
                                  : " (exact_linear: false: stepped)")
        << ", threads " << spec.sim.threads << "\n";
  else
    out << "physical layer: off (simulation.physical: false)\n";
  if (!spec.scenario.empty()) out << "scenario: " << spec.scenario.size() << " timed change(s)\n";
  out << "output: " << spec.output_dir << " (not written: --validate)\n";
  const OutputEstimate estimate = estimate_outputs(spec, model.gamma);
  out << "estimated output: " << estimate.describe();
  if (spec.limits.max_output_bytes > 0)
    out << " (limit " << format_bytes(spec.limits.max_output_bytes) << ")";
  out << "\n";
  out << "warnings: " << model.warnings.size() << "\n";
  for (const auto& w : model.warnings)
    out << "  - " << w << "\n";
  check_output_size(spec, estimate, model.gamma);
}

void run(const Spec& spec, const RunOptions& options) {
  const auto start = Clock::now();
  const std::string dir = spec.output_dir;
  const std::string summary_path = (fs::path(dir) / "summary.json").string();
  RunGuard guard;
  guard.interrupt = options.interrupt;
  guard.t_end = spec.sim.t_end;
  guard.max_evaluations = spec.sim.max_evaluations;
  guard.budget = options.max_evaluations;
  Model model;
  std::unique_ptr<Recorder> rec;
  bool prepared = false;
  auto base_summary = [&](const char* status, const std::string& reason, int exit_code) {
    Json j = summary_head(spec, model.driver ? &model : nullptr);
    j["status"] = status;
    j["reason"] = reason;
    j["exit_code"] = exit_code;
    return j;
  };
  // Ends a run that did not complete: the CSVs stay .part, summary.json says why.
  auto close_failed = [&](Json j) {
    if (rec) rec->abandon();
    if (rec) {
      j["last_sample_time"] = rec->last_sample_time();
      if (!j.contains("time_reached")) j["time_reached"] = rec->time_reached();
    }
    std::vector<std::string> warnings = model.warnings;
    if (rec)
      for (const auto& w : rec->warnings())
        if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(w);
    j["warnings"] = warnings;
    j["wall_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
    j["partial_files"] =
        rec ? Json{"traces.csv.part", "multipliers.csv.part", "events.csv.part"} : Json::array();
    j["config"] = tree_to_json(spec.tree);
    try {
      if (!prepared) prepare_output_dir(dir);
      prepared = true;
      write_json_file(summary_path, j);
    } catch (const std::exception& e) {
      // A full disk may not take even the summary: say so; the CSVs are still .part and
      // summary.json (if any) still says "running". (A folder that could not be prepared
      // holds nothing of this run: the error itself says why.)
      if (prepared)
        std::fprintf(stderr, "etopt_sim: error: %s; %s is incomplete\n", e.what(), dir.c_str());
    }
  };
  auto fail = [&](const std::string& reason, int exit_code, const etopt::numerical_failure* nf) {
    Json j = base_summary("failed", reason, exit_code);
    if (nf) {
      j["failed_who"] = nf->who();
      if (std::isfinite(nf->time()))
        j["failed_at"] = nf->time();
      else
        j["failed_at"] = nullptr;
    }
    close_failed(std::move(j));
  };
  // In a catch block: records the exception being handled in summary.json ("failed", with the
  // exit status of its kind); the caller rethrows. After publishing, an other error (an output
  // error) takes the published files back first.
  auto fail_current = [&](bool unpublish) {
    try {
      throw;  // cppcheck-suppress rethrowNoCurrentException ; only called from catch blocks
    } catch (const InputError& e) {
      fail(std::string("invalid input: ") + e.what(), 2, nullptr);
    } catch (const etopt::invalid_model& e) {
      fail(std::string("invalid input: ") + e.what(), 2, nullptr);
    } catch (const etopt::numerical_failure& e) {
      fail(std::string("numerical failure: ") + e.what(), 3, &e);
    } catch (const std::exception& e) {
      if (unpublish) rec->unpublish();
      fail(std::string(dynamic_cast<const OutputError*>(&e) ? "output error: " : "error: ") +
               e.what(),
           1, nullptr);
    }
  };
  try {
    model = build(spec, &guard);
    check_output_size(spec, estimate_outputs(spec, model.gamma), model.gamma);
  } catch (const InputError&) {
    throw;  // found before the run (as --validate finds it): the folder keeps what it had
  } catch (const etopt::invalid_model&) {
    throw;
  } catch (...) {
    fail_current(false);
    throw;
  }
  bool published = false;
  try {
    prepare_output_dir(dir);
    prepared = true;
    // Not synced: the CSVs' syncs at the commit make it durable before anything says "ok".
    write_json_file(summary_path, summary_head(spec, &model), false);
    auto& drv = *model.driver;
    rec = std::make_unique<Recorder>(spec, drv, dir, options);
    for (const auto& w : spec.warnings)  // the reader's; the driver reports its own in run()
      rec->on_warning(w);
    drv.run(spec.sim.t_end, spec.sim.output_dt, *rec);

    Json j = summary_head(spec, &model);
    j["status"] = "ok";
    const auto& opt = drv.optimum();
    Json optimum = Json::object(), final_state = Json::object();
    double ey = 0.0, ex = 0.0;
    for (int i = 0; i < spec.n(); ++i) {
      const auto& id = spec.agents[static_cast<std::size_t>(i)].id;
      const auto s = drv.sample(i, spec.sim.t_end);
      const bool active = drv.agent_active(i);
      if (active) {
        add_new_key(optimum, id, opt.x[i]);
        ey = std::max(ey, std::abs(s.y - opt.x[i]));
        ex = std::max(ex, std::abs(s.x - opt.x[i]));
      } else {
        add_new_key(optimum, id, nullptr);
      }
      add_new_key(final_state, id, Json{{"x", s.x}, {"y", s.y}, {"u", s.u}, {"active", active}});
    }
    j["optimum"] = optimum;
    Json mu = Json::object();
    for (int l = 0; l < spec.m(); ++l) {
      const auto& name = spec.constraints[static_cast<std::size_t>(l)].name;
      if (drv.constraint_active(l))
        add_new_key(mu, name, opt.mu[l]);
      else
        add_new_key(mu, name, nullptr);
    }
    j["mu_optimum"] = mu;
    j["final"] = final_state;
    j["max_abs_y_error"] = ey;
    j["max_abs_x_error"] = ex;
    Json counts = Json::object(), intervals = Json::object();
    for (int a = 0; a < spec.n() + spec.m(); ++a) {
      add_new_key(counts, spec.name_of(a), drv.broadcasts(a));
      const double mi = drv.min_interval(a);
      if (std::isfinite(mi))
        add_new_key(intervals, spec.name_of(a), mi);
      else
        add_new_key(intervals, spec.name_of(a), nullptr);
    }
    j["broadcasts"] = counts;
    j["broadcasts_total"] = drv.broadcasts_total();
    j["min_interval"] = intervals;
    j["scenario_errors"] = rec->scenario_errors();
    j["rhs_evaluations"] = drv.rhs_evaluations();
    j["t_end"] = spec.sim.t_end;
    j["samples"] = rec->samples();
    std::vector<std::string> warnings = model.warnings;
    for (const auto& w : rec->warnings())
      if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(w);
    j["warnings"] = warnings;
    j["params"] = params_json(spec);
    j["outputs"] = Json{"traces.csv", "multipliers.csv", "events.csv"};
    j["config"] = tree_to_json(spec.tree);
    // Commit: every byte is written and synced (CSVs, then summary.json.part) before the first
    // rename, so a write error leaves only .part files and the "running" summary.
    rec->finish();
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    j["wall_seconds"] = wall;
    write_json_part(summary_path, j);
    rec->publish();
    published = true;
    publish_json(summary_path);
    if (!options.quiet)
      std::printf(
          "etopt_sim: ok: t_end = %g s, %zu broadcasts, max |y - y*| = %.3g, max |x - y*| = %.3g, "
          "wall %.3g s, output in %s\n",
          spec.sim.t_end, drv.broadcasts_total(), ey, ex, wall, dir.c_str());
  } catch (const Interrupted& e) {
    Json j = base_summary("interrupted", e.what(), e.signal() ? 128 + e.signal() : 1);
    j["signal"] = e.signal() ? Json(signal_name(e.signal())) : Json(nullptr);
    j["time_reached"] = std::max(e.time(), rec ? rec->time_reached() : 0.0);
    close_failed(std::move(j));
    throw;
  } catch (...) {
    fail_current(published);
    throw;
  }
}

}  // namespace etopt_sim
