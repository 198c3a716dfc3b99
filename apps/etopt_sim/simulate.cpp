// simulate.cpp - from the spec to etopt::Driver, the run and its outputs.
#include "simulate.hpp"

#include <unistd.h>

#include <algorithm>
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

etopt::Cost make_cost(const CostSpec& c) {
  if (c.quadratic) return etopt::Cost::quadratic(c.a, c.b, c.c);
  const Expression f = c.f, df = c.df;
  return etopt::Cost::smooth([f](double z) { return f(0.0, 0.0, z); },
                             [df](double z) { return df(0.0, 0.0, z); }, {c.lo, c.hi});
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
    etopt::Problem probe({make_cost(c)}, C, Eigen::VectorXd::Zero(1), o, {id}, {"probe"});
  } catch (const etopt::invalid_model& e) {
    std::string msg = e.what();
    if (msg.rfind(id + ": ", 0) == 0) msg = msg.substr(id.size() + 2);
    throw InputError(loc, where + ": " + msg + " (f'' sampled on problem.curvature_sample = [" +
                              fmt(spec.curvature_sample_lo) + ", " + fmt(spec.curvature_sample_hi) +
                              "]); expected bounds that hold there");
  }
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

Model build(const Spec& spec) {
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
    costs.push_back(make_cost(c));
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
    problem.emplace(std::move(costs), C, d, po, ids, names);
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
    const Expression p = a.plant.p, dp = a.plant.dp, w = a.plant.w;
    const double gain = a.plant.b + a.plant.db;
    // An exactly linear, time-invariant plant (p = a x, dp = da x, w = 0) can be propagated in
    // closed form between kinks (simulation.integrator.exact_linear).
    std::optional<etopt::LinearCoefficients> linear;
    if (a.plant.given) {
      const auto pa = p.affine_in_x(), da = dp.affine_in_x(), wa = w.affine_in_x();
      if (pa && da && wa && pa->first == 0.0 && da->first == 0.0 && wa->first == 0.0 &&
          wa->second == 0.0)
        linear = etopt::LinearCoefficients{pa->second, a.plant.b, pa->second + da->second, gain};
    }
    if (linear) ++model.linear_plants;
    Plant plant([p](double x, double t) { return p(x, t); }, a.plant.b,
                [p, dp, w, gain](double x, double u, double t) {
                  return p(x, t) + dp(x, t) + gain * u + w(0.0, t);
                },
                a.plant.lipschitz, a.plant.rho_b, linear);
    etopt::LadrcObserver<double> observer(a.observer, "agent " + a.id + ": observer");
    agents.emplace_back(a.id, std::move(plant), observer, a.x0);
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
        change = etopt::ScenarioChange::cost_change(sc.at, sc.index, make_cost(sc.cost));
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
      j[spec.name_of(a)] = v[static_cast<std::size_t>(a)];
    else
      j[spec.name_of(a)] = nullptr;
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
        progress_(options.progress && !options.quiet, spec.sim.t_end) {
    traces_ =
        CsvFile((fs::path(dir) / "traces.csv").string(), "t,agent,x,y,y_tilde,u,e_hat,ebar_hat");
    multipliers_ =
        CsvFile((fs::path(dir) / "multipliers.csv").string(), "t,constraint,mu,mu_tilde");
    events_ = CsvFile((fs::path(dir) / "events.csv").string(), "t,agent,cause,value");
  }

  void on_sample(double t, etopt::SampleView& v) {
    for (int i = 0; i < spec_.n(); ++i) {
      if (!spec_.traced[static_cast<std::size_t>(i)]) continue;
      const auto s = v.agent(i);
      traces_.field(t).field(spec_.agents[static_cast<std::size_t>(i)].id);
      traces_.field(s.x).field(s.y).field(s.y_tilde).field(s.u).field(s.e_hat).field(s.ebar_hat);
      traces_.end_row();
    }
    for (int l = 0; l < spec_.m(); ++l) {
      multipliers_.field(t).field(spec_.constraints[static_cast<std::size_t>(l)].name);
      multipliers_.field(v.mu(l)).field(v.mu_tilde(l));
      multipliers_.end_row();
    }
    last_t_ = t;
    ++samples_;
    progress_.update(t, broadcasts_);
  }
  void on_broadcast(const etopt::Broadcast& b) {
    events_.field(b.t)
        .field(spec_.name_of(static_cast<int>(b.agent)))
        .field(etopt::to_string(b.cause))
        .field(b.value);
    events_.end_row();
    ++broadcasts_;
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

  void commit() {
    progress_.clear();
    traces_.commit();
    multipliers_.commit();
    events_.commit();
  }
  void abandon() {
    progress_.clear();
    traces_.abandon();
    multipliers_.abandon();
    events_.abandon();
  }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const Json& scenario_errors() const { return scenario_errors_; }
  double last_sample_time() const { return last_t_; }
  std::size_t samples() const { return samples_; }

 private:
  const Spec& spec_;
  DriverType& driver_;
  RunOptions options_;
  Progress progress_;
  CsvFile traces_, multipliers_, events_;
  std::vector<std::string> warnings_;
  Json scenario_errors_ = Json::array();
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples_ = 0, broadcasts_ = 0;
};

Json params_json(const Spec& spec) {
  Json j = Json::object();
  for (const auto& a : spec.agents) {
    Json p = Json::object();
    for (const auto& [name, value] : a.params)
      p[name] = value;
    j[a.id] = p;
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
  if (v.size() > 40) {
    out << " (" << v.size() << " values; summary.json lists them)\n";
    return;
  }
  out << ":\n";
  std::vector<std::string> names;
  for (int a = 0; a < spec.n() + spec.m(); ++a)
    names.push_back(spec.name_of(a) + (given.value[static_cast<std::size_t>(a)] ? "" : " (auto)"));
  print_number_table(out, names, v);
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
  const auto& opt = drv.optimum();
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
  out << "warnings: " << model.warnings.size() << "\n";
  for (const auto& w : model.warnings)
    out << "  - " << w << "\n";
}

void run(const Spec& spec, const RunOptions& options) {
  const auto start = Clock::now();
  const std::string dir = spec.output_dir;
  const std::string summary_path = (fs::path(dir) / "summary.json").string();
  prepare_output_dir(dir);
  write_json_file(summary_path, summary_head(spec, nullptr));
  Model model;
  std::unique_ptr<Recorder> rec;
  auto fail = [&](const std::string& reason, int exit_code, const etopt::numerical_failure* nf) {
    if (rec) rec->abandon();
    Json j = summary_head(spec, model.driver ? &model : nullptr);
    j["status"] = "failed";
    j["reason"] = reason;
    j["exit_code"] = exit_code;
    if (nf) {
      j["failed_who"] = nf->who();
      j["failed_at"] = nf->time();
    }
    if (rec) j["last_sample_time"] = rec->last_sample_time();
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
      write_json_file(summary_path, j);
    } catch (...) {
    }
  };
  try {
    model = build(spec);
    auto& drv = *model.driver;
    rec = std::make_unique<Recorder>(spec, drv, dir, options);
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
        optimum[id] = opt.x[i];
        ey = std::max(ey, std::abs(s.y - opt.x[i]));
        ex = std::max(ex, std::abs(s.x - opt.x[i]));
      } else {
        optimum[id] = nullptr;
      }
      final_state[id] = Json{{"x", s.x}, {"y", s.y}, {"u", s.u}, {"active", active}};
    }
    j["optimum"] = optimum;
    Json mu = Json::object();
    for (int l = 0; l < spec.m(); ++l) {
      const auto& name = spec.constraints[static_cast<std::size_t>(l)].name;
      if (drv.constraint_active(l))
        mu[name] = opt.mu[l];
      else
        mu[name] = nullptr;
    }
    j["mu_optimum"] = mu;
    j["final"] = final_state;
    j["max_abs_y_error"] = ey;
    j["max_abs_x_error"] = ex;
    Json counts = Json::object(), intervals = Json::object();
    for (int a = 0; a < spec.n() + spec.m(); ++a) {
      counts[spec.name_of(a)] = drv.broadcasts(a);
      const double mi = drv.min_interval(a);
      if (std::isfinite(mi))
        intervals[spec.name_of(a)] = mi;
      else
        intervals[spec.name_of(a)] = nullptr;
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
    rec->commit();
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    j["wall_seconds"] = wall;
    write_json_file(summary_path, j);
    if (!options.quiet)
      std::printf(
          "etopt_sim: ok: t_end = %g s, %zu broadcasts, max |y - y*| = %.3g, max |x - y*| = %.3g, "
          "wall %.3g s, output in %s\n",
          spec.sim.t_end, drv.broadcasts_total(), ey, ex, wall, dir.c_str());
  } catch (const InputError& e) {
    fail(std::string("invalid input: ") + e.what(), 2, nullptr);
    throw;
  } catch (const etopt::invalid_model& e) {
    fail(std::string("invalid input: ") + e.what(), 2, nullptr);
    throw;
  } catch (const etopt::numerical_failure& e) {
    fail(std::string("numerical failure: ") + e.what(), 3, &e);
    throw;
  } catch (const std::exception& e) {
    fail(std::string("error: ") + e.what(), 1, nullptr);
    throw;
  }
}

}  // namespace etopt_sim
