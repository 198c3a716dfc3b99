// config.cpp - reading and validating the three YAML files (CONFIG.md).
#include "config.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "etopt/cost.hpp"
#include "etopt/error.hpp"

namespace etopt_sim {

namespace fs = std::filesystem;

bool parse_number(const std::string& s, double& out) {
  static const std::set<std::string> inf = {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF"};
  static const std::set<std::string> ninf = {"-.inf", "-.Inf", "-.INF"};
  static const std::set<std::string> nan = {".nan", ".NaN", ".NAN"};
  if (inf.count(s)) return out = std::numeric_limits<double>::infinity(), true;
  if (ninf.count(s)) return out = -std::numeric_limits<double>::infinity(), true;
  if (nan.count(s)) return out = std::numeric_limits<double>::quiet_NaN(), true;
  std::size_t i = 0;
  const std::size_t n = s.size();
  auto digits = [&] {
    const std::size_t start = i;
    while (i < n && s[i] >= '0' && s[i] <= '9')
      ++i;
    return i - start;
  };
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < n && s[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  if (i != n) return false;
  out = std::strtod(s.c_str(), nullptr);
  return true;
}

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// ---- typed reading -------------------------------------------------------------------------

/// A mapping with a fixed set of keys (unknown keys are errors with a did-you-mean).
class Map {
 public:
  /// node may be nullptr (absent) or null (empty). where names the mapping in messages,
  /// prefix is prepended to key names ("simulation." -> "simulation.t_end").
  Map(const Node* node, const Loc& fallback, std::string where, std::string prefix,
      std::vector<std::string> known)
      : node_(node),
        where_(std::move(where)),
        prefix_(std::move(prefix)),
        known_(std::move(known)),
        loc_(node && !node->is_null() ? node->loc : fallback) {
    if (node_ && !node_->is_null() && !node_->is_map())
      throw InputError(node_->loc, where_ + " = " + node_->brief() +
                                       ": expected a mapping (key: value), got " +
                                       node_->describe());
    if (!node_ || !node_->is_map()) return;
    for (const auto& e : node_->map)
      if (std::find(known_.begin(), known_.end(), e.key) == known_.end())
        throw InputError(e.key_loc, where_ + ": unknown key '" + e.key + "'" +
                                        did_you_mean(e.key, known_) +
                                        "; expected one of: " + join(known_));
  }
  const Node* get(const std::string& key) const {
    if (!node_ || !node_->is_map()) return nullptr;
    const Node* v = node_->find(key);
    return v;
  }
  const Entry* entry(const std::string& key) const {
    if (!node_ || !node_->is_map()) return nullptr;
    return node_->find_entry(key);
  }
  /// The value, or an error saying the key is required.
  const Node& need(const std::string& key, const std::string& expected) const {
    const Node* v = get(key);
    if (!v || v->is_null())
      throw InputError(v ? v->loc : loc_,
                       where_ + ": " +
                           (v ? "key '" + key + "' is empty" : "missing key '" + key + "'") +
                           "; expected " + name(key) + ": " + expected);
    return *v;
  }
  std::string name(const std::string& key) const { return prefix_ + key; }
  const Loc& loc() const { return loc_; }
  bool present() const { return node_ && node_->is_map(); }

 private:
  const Node* node_;
  std::string where_, prefix_;
  std::vector<std::string> known_;
  Loc loc_;
};

[[noreturn]] void bad(const Node& v, const std::string& name, const std::string& expected) {
  throw InputError(v.loc, name + " = " + v.brief() + ": expected " + expected);
}

double number(const Node& v, const std::string& name, const std::string& expected) {
  double d;
  if (v.is_scalar() && !v.quoted && parse_number(v.scalar, d)) return d;
  throw InputError(v.loc,
                   name + " = " + v.brief() + ": expected " + expected + ", got " + v.describe());
}

double positive(const Node& v, const std::string& name, const std::string& what = "a number > 0") {
  const double d = number(v, name, what);
  if (!(std::isfinite(d) && d > 0)) bad(v, name, what);
  return d;
}

double finite(const Node& v, const std::string& name, const std::string& what = "a finite number") {
  const double d = number(v, name, what);
  if (!std::isfinite(d)) bad(v, name, what);
  return d;
}

bool boolean(const Node& v, const std::string& name) {
  static const std::set<std::string> yes = {"true", "True", "TRUE"},
                                     no = {"false", "False", "FALSE"};
  if (v.is_scalar() && !v.quoted) {
    if (yes.count(v.scalar)) return true;
    if (no.count(v.scalar)) return false;
  }
  throw InputError(v.loc,
                   name + " = " + v.brief() + ": expected true or false, got " + v.describe());
}

std::string text(const Node& v, const std::string& name, const std::string& expected) {
  if (!v.is_scalar())
    throw InputError(v.loc,
                     name + " = " + v.brief() + ": expected " + expected + ", got " + v.describe());
  return v.scalar;
}

std::string choice(const Node& v, const std::string& name,
                   const std::vector<std::string>& options) {
  std::string s = text(v, name, "one of " + join(options, " | "));
  if (std::find(options.begin(), options.end(), s) == options.end())
    throw InputError(v.loc, name + " = " + v.brief() + ": expected one of " + join(options, " | ") +
                                did_you_mean(s, options));
  return s;
}

long long integer(const Node& v, const std::string& name, long long lo, long long hi,
                  const std::string& expected) {
  double d;
  if (!(v.is_scalar() && !v.quoted && parse_number(v.scalar, d)) || d != std::floor(d) ||
      d < static_cast<double>(lo) || d > static_cast<double>(hi))
    throw InputError(v.loc, name + " = " + v.brief() + ": expected " + expected);
  return static_cast<long long>(d);
}

bool valid_id(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '-';
  });
}

bool valid_identifier(const std::string& s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

/// A number, or an expression of the params evaluated once.
double constant(const Node& v, const std::string& name, const Params& params,
                const std::string& expected) {
  double d;
  if (v.is_scalar() && !v.quoted && parse_number(v.scalar, d)) {
    if (!std::isfinite(d)) bad(v, name, expected);
    return d;
  }
  if (!v.is_scalar())
    throw InputError(v.loc,
                     name + " = " + v.brief() + ": expected " + expected + ", got " + v.describe());
  return Expression::compile(v.scalar, Expression::none, params, v.loc, name).constant();
}

const std::vector<std::string>& simulation_keys() {
  static const std::vector<std::string> keys = {"t_end",
                                                "output_dt",
                                                "lagrangian",
                                                "require_compatibility",
                                                "cost_scale",
                                                "physical",
                                                "trigger",
                                                "integrator",
                                                "threads",
                                                "state_bound",
                                                "max_broadcast_rate",
                                                "partition"};
  return keys;
}

/// "auto" (or 0) -> 0; "off" -> -1 when allowed; else a number > 0.
double auto_positive(const Node& v, const std::string& name, bool allow_off) {
  const std::string expected =
      std::string("auto") + (allow_off ? ", off" : "") + " or a number > 0 (0 means auto)";
  if (v.is_scalar() && !v.quoted) {
    if (v.scalar == "auto") return 0.0;
    if (allow_off && v.scalar == "off") return -1.0;
  }
  const double d = number(v, name, expected);
  if (d == 0.0) return 0.0;
  if (!(std::isfinite(d) && d > 0)) bad(v, name, expected);
  return d;
}

std::string count_text(std::size_t n) {
  return std::to_string(n);
}

// ---- the reader ---------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(Spec& spec) : s_(spec) {}

  void read(const Node& root, const std::string& out_dir);

 private:
  void read_simulation(const Map& top);
  void read_trigger(const Node* node, const Loc& fallback);
  void read_per_agent(const Node* node, const std::string& key, PerAgent& out, const Loc& fallback);
  void read_network(const Node& net);
  void read_agent(const Node& merged, std::size_t k, std::mt19937_64& rng);
  void read_problem(const Node& prob);
  CostSpec read_cost(const Node& v, int agent);
  void read_output(const Node* node, const Loc& fallback, const std::string& out_dir,
                   const std::string& config_dir);
  void read_scenario(const Node* node);

  int agent_index(const Node& v, const std::string& name) const {
    const std::string id = text(v, name, "an agent id");
    auto it = agent_ids_.find(id);
    if (it == agent_ids_.end()) {
      std::vector<std::string> ids;
      for (const auto& a : s_.agents)
        ids.push_back(a.id);
      throw InputError(v.loc, name + " = " + v.brief() + ": no agent has this id" +
                                  did_you_mean(id, ids) +
                                  "; expected one of the ids in network.agents");
    }
    return it->second;
  }
  int constraint_index(const Node& v, const std::string& name) const {
    const std::string id = text(v, name, "a constraint name");
    if (auto it = constraint_ids_.find(id); it != constraint_ids_.end()) return it->second;
    std::vector<std::string> names;
    for (const auto& c : s_.constraints)
      names.push_back(c.name);
    throw InputError(v.loc, name + " = " + v.brief() + ": no constraint has this name" +
                                did_you_mean(id, names) +
                                "; expected one of the names in problem.constraints");
  }

  /// Refuses a list longer than the agent limit before anything is built from it.
  void check_count(const Node& list, const std::string& name, const char* what) const {
    const double limit = s_.limits.max_agents;
    const auto size = static_cast<double>(list.seq.size());
    if (!(limit > 0) || size <= limit) return;
    throw LimitError(
        list.loc, name + ": " + count_text(list.seq.size()) + " " + what + ", above the limit of " +
                      count_text(static_cast<std::size_t>(limit)) +
                      " (the model would need about " + format_bytes(size * bytes_per_agent) +
                      " of memory); pass --force to run anyway");
  }

  Spec& s_;
  std::map<std::string, int> agent_ids_;
  std::map<std::string, int> constraint_ids_;  ///< problem.constraints' names, by index
  std::vector<Loc> cost_locs_;
};

void Reader::read(const Node& root, const std::string& out_dir) {
  Map top(&root, root.loc, "config", "",
          {"network", "problem", "seed", "simulation", "output", "scenario"});
  if (const Node* seed = top.get("seed")) {
    double d;
    if (!(seed->is_scalar() && !seed->quoted && parse_number(seed->scalar, d)) ||
        seed->scalar.find_first_not_of("0123456789") != std::string::npos)
      bad(*seed, "seed", "an integer >= 0");
    errno = 0;
    s_.seed = std::strtoull(seed->scalar.c_str(), nullptr, 10);
    if (errno == ERANGE) bad(*seed, "seed", "an integer in [0, 2^64)");
  }
  // Order: physical (simulation) decides whether plants are required; the trigger's maps name
  // agents and constraints, so it is read after the network and the problem.
  read_simulation(top);
  read_network(top.need("network", "a file name or an inline mapping"));
  read_problem(top.need("problem", "a file name or an inline mapping"));
  const Node* sim = top.get("simulation");
  Map simmap(sim, top.loc(), "simulation", "simulation.", simulation_keys());
  read_trigger(simmap.get("trigger"), simmap.loc());
  std::string config_dir = root.dir;
  read_output(top.get("output"), top.loc(), out_dir, config_dir);
  read_scenario(top.get("scenario"));
}

void Reader::read_simulation(const Map& top) {
  Map sim(top.get("simulation"), top.loc(), "simulation", "simulation.", simulation_keys());
  auto& o = s_.sim;
  const Node& t_end = sim.need("t_end", "a number > 0 (seconds)");
  o.t_end = positive(t_end, sim.name("t_end"), "a number > 0 (seconds)");
  o.t_end_loc = t_end.loc;
  if (const Node* v = sim.get("output_dt"))
    o.output_dt = positive(*v, sim.name("output_dt"), "a number > 0 (seconds between samples)");
  if (const Node* v = sim.get("lagrangian")) {
    o.augmented = choice(*v, sim.name("lagrangian"), {"augmented", "regular"}) == "augmented";
    o.lagrangian_loc = v->loc;
  } else {
    o.lagrangian_loc = sim.loc();
  }
  if (const Node* v = sim.get("require_compatibility"))
    o.require_compatibility = boolean(*v, sim.name("require_compatibility"));
  if (const Node* v = sim.get("cost_scale")) o.cost_scale = positive(*v, sim.name("cost_scale"));
  if (const Node* v = sim.get("physical")) o.physical = boolean(*v, sim.name("physical"));
  if (const Node* v = sim.get("threads"))
    o.threads =
        static_cast<int>(integer(*v, sim.name("threads"), 1, 4096, "an integer from 1 to 4096"));
  if (const Node* v = sim.get("partition"))
    o.partition = choice(*v, sim.name("partition"), {"auto", "off", "always"});
  if (const Node* v = sim.get("state_bound"))
    o.state_bound = auto_positive(*v, sim.name("state_bound"), false);
  if (const Node* v = sim.get("max_broadcast_rate"))
    o.max_broadcast_rate = auto_positive(*v, sim.name("max_broadcast_rate"), true);
  Map integ(sim.get("integrator"), sim.loc(), "simulation.integrator", "simulation.integrator.",
            {"rel_tol", "abs_tol", "event_tol", "max_dt", "exact_linear", "predict_roots",
             "max_evaluations"});
  if (const Node* v = integ.get("rel_tol")) o.rel_tol = positive(*v, integ.name("rel_tol"));
  if (const Node* v = integ.get("abs_tol")) o.abs_tol = positive(*v, integ.name("abs_tol"));
  if (const Node* v = integ.get("event_tol"))
    o.event_tol = positive(*v, integ.name("event_tol"), "a number > 0 (seconds)");
  if (const Node* v = integ.get("max_dt")) {
    o.max_dt = number(*v, integ.name("max_dt"), "a number >= 0 (0: no limit)");
    if (!(std::isfinite(o.max_dt) && o.max_dt >= 0))
      bad(*v, integ.name("max_dt"), "a number >= 0 (0: no limit)");
  }
  if (const Node* v = integ.get("max_evaluations")) {
    o.max_evaluations = auto_positive(*v, integ.name("max_evaluations"), true);
    if (o.max_evaluations == 0.0) o.max_evaluations = 1e9;
  }
  if (const Node* v = integ.get("exact_linear"))
    o.exact_linear = boolean(*v, integ.name("exact_linear"));
  if (const Node* v = integ.get("predict_roots"))
    o.predict_roots = boolean(*v, integ.name("predict_roots"));
}

void Reader::read_per_agent(const Node* node, const std::string& key, PerAgent& out,
                            const Loc& fallback) {
  const std::size_t total = static_cast<std::size_t>(s_.n()) + static_cast<std::size_t>(s_.m());
  out.value.assign(total, std::nullopt);
  out.loc.assign(total, node ? node->loc : fallback);
  out.key_loc = node ? node->loc : fallback;
  const std::string name = "simulation.trigger." + key;
  const std::string expected =
      "a number > 0, auto, or a mapping {agent id or constraint name: number}";
  if (!node || node->is_null()) return;
  auto one = [&](const Node& v, const std::string& nm) -> std::optional<double> {
    if (v.is_scalar() && v.scalar == "auto") return std::nullopt;
    return positive(v, nm, "a number > 0 or auto");
  };
  if (node->is_scalar()) {
    const auto v = one(*node, name);
    for (auto& x : out.value)
      x = v;
    return;
  }
  if (!node->is_map()) bad(*node, name, expected);
  // By name (a mapping may hold every agent and constraint: a scan per key was quadratic);
  // agent ids and constraint names are distinct (read_problem).
  for (const auto& e : node->map) {
    std::size_t a = 0;
    if (auto it = agent_ids_.find(e.key); it != agent_ids_.end()) {
      a = static_cast<std::size_t>(it->second);
    } else if (auto jt = constraint_ids_.find(e.key); jt != constraint_ids_.end()) {
      a = static_cast<std::size_t>(s_.n()) + static_cast<std::size_t>(jt->second);
    } else {
      std::vector<std::string> names;
      names.reserve(static_cast<std::size_t>(s_.n()) + static_cast<std::size_t>(s_.m()));
      for (int b = 0; b < s_.n() + s_.m(); ++b)
        names.push_back(s_.name_of(b));
      throw InputError(e.key_loc, name + ": '" + e.key +
                                      "' is neither an agent id nor a constraint name" +
                                      did_you_mean(e.key, names));
    }
    out.value[a] = one(e.value, name + "." + e.key);
    out.loc[a] = e.value.loc;
  }
}

void Reader::read_trigger(const Node* node, const Loc& fallback) {
  Map tr(node, fallback, "simulation.trigger", "simulation.trigger.",
         {"rule", "gamma", "r_min", "kappa", "period", "threshold", "form"});
  auto& t = s_.sim.trigger;
  using etopt::TriggerRule;
  const std::vector<std::string> rules = {"decentralized", "centralized", "continuous",
                                          "periodic",      "absolute",    "mixed"};
  std::string rule = "decentralized";
  if (const Node* v = tr.get("rule")) rule = choice(*v, tr.name("rule"), rules);
  const TriggerRule all[] = {TriggerRule::decentralized, TriggerRule::centralized,
                             TriggerRule::continuous,    TriggerRule::periodic,
                             TriggerRule::absolute,      TriggerRule::mixed};
  t.rule = all[std::find(rules.begin(), rules.end(), rule) - rules.begin()];
  if (const Node* v = tr.get("form"))
    t.form = choice(*v, tr.name("form"), {"proof", "paper_literal"}) == "proof"
                 ? etopt::TriggerForm::proof
                 : etopt::TriggerForm::paper_literal;
  read_per_agent(tr.get("gamma"), "gamma", t.gamma, tr.loc());
  read_per_agent(tr.get("r_min"), "r_min", t.r_min, tr.loc());
  if (const Node* v = tr.get("kappa")) {
    t.kappa_loc = v->loc;
    if (!(v->is_scalar() && v->scalar == "auto")) {
      const double k = positive(*v, tr.name("kappa"), "a number in (0, 1/2) or auto");
      if (!(k < 0.5)) bad(*v, tr.name("kappa"), "a number in (0, 1/2) or auto");
      t.kappa = k;
    }
  } else {
    t.kappa_loc = tr.loc();
  }
  if (const Node* v = tr.get("period")) {
    t.period = positive(*v, tr.name("period"), "a number > 0 (seconds)");
    t.period_loc = v->loc;
  }
  t.threshold_loc = tr.loc();
  if (const Node* v = tr.get("threshold")) {
    t.threshold = number(*v, tr.name("threshold"), "a number >= 0");
    t.threshold_loc = v->loc;
    if (!(std::isfinite(t.threshold) && t.threshold >= 0))
      bad(*v, tr.name("threshold"), "a number >= 0");
  }
  if (t.rule == TriggerRule::absolute && !(t.threshold > 0))
    throw InputError(t.threshold_loc,
                     tr.name("threshold") + " = " + fmt(t.threshold) +
                         ": the absolute rule (|e| >= threshold) needs threshold > 0");
  const bool family = t.rule == TriggerRule::decentralized || t.rule == TriggerRule::absolute ||
                      t.rule == TriggerRule::mixed;
  auto unused = [&](const char* key, const char* used_by) {
    if (tr.get(key))
      s_.warnings.push_back(tr.get(key)->loc.text() + ": " + tr.name(key) + " is used only by " +
                            used_by + "; ignored with rule " + rule);
  };
  if (t.rule != TriggerRule::centralized) unused("kappa", "rule centralized");
  if (t.rule != TriggerRule::periodic) unused("period", "rule periodic");
  if (t.rule != TriggerRule::absolute && t.rule != TriggerRule::mixed)
    unused("threshold", "rules absolute and mixed");
  if (!family) {
    unused("gamma", "rules decentralized, absolute and mixed");
    unused("r_min", "rules decentralized, absolute and mixed");
  }
}

void Reader::read_network(const Node& net) {
  Map nm(&net, net.loc, "network", "network.", {"defaults", "agents", "edges"});
  const Node* defaults = nm.get("defaults");
  Map dm(defaults, nm.loc(), "network.defaults", "network.defaults.",
         {"x0", "params", "plant", "observer"});
  const Node& agents = nm.need("agents", "a list of agents (- id: ...)");
  if (!agents.is_seq() || agents.seq.empty())
    bad(agents, nm.name("agents"), "a non-empty list of agents (- id: ...)");
  check_count(agents, "network.agents", "agents");
  std::mt19937_64 rng(s_.seed);
  for (std::size_t k = 0; k < agents.seq.size(); ++k) {
    const Node& a = agents.seq[k];
    if (!a.is_map())
      bad(a, "network.agents[" + std::to_string(k) + "]",
          "a mapping with id, x0, params, plant, observer");
    read_agent(defaults && defaults->is_map() ? merge(*defaults, a) : a, k, rng);
  }
  s_.edges_loc = nm.loc();
  if (const Node* edges = nm.get("edges")) {
    s_.edges_loc = edges->loc;
    if (const Entry* e = nm.entry("edges")) s_.edges_loc = e->key_loc;
    if (!edges->is_null()) {
      if (!edges->is_seq()) bad(*edges, "network.edges", "a list of pairs [id, id]");
      for (std::size_t k = 0; k < edges->seq.size(); ++k) {
        const Node& e = edges->seq[k];
        const std::string name = "network.edges[" + std::to_string(k) + "]";
        if (!e.is_seq() || e.seq.size() != 2) bad(e, name, "a pair [id, id] of agent ids");
        const int i = agent_index(e.seq[0], name + "[0]");
        const int j = agent_index(e.seq[1], name + "[1]");
        if (i == j)
          bad(e, name,
              "two different agents (an edge from " + s_.agents[static_cast<std::size_t>(i)].id +
                  " to itself is a self-loop)");
        s_.edges.emplace_back(i, j);
      }
    }
  }
}

/// The run evaluates a plant's affine terms as c0 + c1 x (Expression::affine_in_x, worked out
/// here once): their muparser objects, most of an agent's memory, go now (a 1e5-agent network
/// of linear plants held 3e5 of them, ~1.8 GB).
void drop_affine(const PlantSpec& pl) {
  for (const Expression* e : {&pl.p, &pl.dp, &pl.w})
    if (e->affine_in_x()) e->drop_compiled();
}

void Reader::read_agent(const Node& merged, std::size_t k, std::mt19937_64& rng) {
  const std::string where0 = "network.agents[" + std::to_string(k) + "]";
  Map am(&merged, merged.loc, where0, where0 + ".", {"id", "x0", "params", "plant", "observer"});
  const Node& idn = am.need("id", "a unique id of letters, digits, _ . -");
  AgentSpec a;
  a.id = text(idn, am.name("id"), "a unique id of letters, digits, _ . -");
  a.loc = idn.loc;
  if (!valid_id(a.id)) bad(idn, am.name("id"), "an id of letters, digits, _ . - only");
  if (auto it = agent_ids_.find(a.id); it != agent_ids_.end())
    throw InputError(idn.loc, am.name("id") + " = " + a.id +
                                  ": duplicate agent id (first used by network.agents[" +
                                  std::to_string(it->second) + "] at " +
                                  s_.agents[static_cast<std::size_t>(it->second)].loc.text() +
                                  "); expected unique ids");
  const std::string who = "agent " + a.id;
  // params: numbers or {uniform: [lo, hi]}, drawn in merged order.
  if (const Node* p = am.get("params"); p && !p->is_null()) {
    if (!p->is_map()) bad(*p, who + ": params", "a mapping {name: number or {uniform: [lo, hi]}}");
    for (const auto& e : p->map) {
      const std::string pname = who + ": params." + e.key;
      if (!valid_identifier(e.key))
        throw InputError(
            e.key_loc,
            pname + ": a param name must be letters, digits and _ (not starting with a digit)");
      if (is_reserved_name(e.key))
        throw InputError(e.key_loc,
                         pname + ": '" + e.key +
                             "' is reserved (a variable or function of the expressions); "
                             "choose another name");
      double v;
      if (e.value.is_map()) {
        Map um(&e.value, e.value.loc, pname, pname + ".", {"uniform"});
        const Node& u = um.need("uniform", "[lo, hi]");
        if (!u.is_seq() || u.seq.size() != 2) bad(u, pname + ".uniform", "a pair [lo, hi]");
        const double lo = finite(u.seq[0], pname + ".uniform[0]");
        const double hi = finite(u.seq[1], pname + ".uniform[1]");
        if (!(lo <= hi)) bad(u, pname + ".uniform", "[lo, hi] with lo <= hi");
        v = lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1p-53;
      } else {
        v = finite(e.value, pname, "a number or {uniform: [lo, hi]}");
      }
      a.params.emplace_back(e.key, v);
    }
  }
  if (const Node* v = am.get("x0")) a.x0 = constant(*v, who + ": x0", a.params, "a finite number");
  // plant
  const Node* plant = am.get("plant");
  Map pm(plant, am.loc(), who + ": plant", who + ": plant.",
         {"p", "b", "dp", "db", "w", "lipschitz", "rho_b"});
  auto& pl = a.plant;
  pl.loc = pm.loc();
  if (pm.present()) {
    pl.given = true;
    auto expr = [&](const char* key, unsigned vars, const char* dflt) {
      const Node* v = pm.get(key);
      if (!v || v->is_null())
        return Expression::compile(dflt, vars, a.params, pm.loc(), pm.name(key));
      const std::string t = text(*v, pm.name(key), "an expression");
      return Expression::compile(t, vars, a.params, v->loc, pm.name(key));
    };
    const Node& pn = pm.need("p", "an expression of x and t (nominal dynamics), e.g. \"-2*x\"");
    (void)pn;
    pl.p = expr("p", Expression::x | Expression::t, "0");
    const Node& bn = pm.need("b", "a nonzero number (nominal input gain)");
    pl.b = constant(bn, pm.name("b"), a.params, "a nonzero number (nominal input gain)");
    if (pl.b == 0.0)
      bad(bn, pm.name("b"), "a nonzero number (the control law divides by the input gain b)");
    pl.dp = expr("dp", Expression::x | Expression::t, "0");
    pl.w = expr("w", Expression::t, "0");
    if (const Node* v = pm.get("db"))
      pl.db = constant(*v, pm.name("db"), a.params,
                       "a number, a param name or an expression of params");
    if (pl.b + pl.db == 0.0)
      bad(*pm.get("db"), pm.name("db"),
          "a value with b + db != 0 (the true input gain b + db is 0)");
    if (const Node* v = pm.get("lipschitz")) {
      pl.lipschitz = constant(*v, pm.name("lipschitz"), a.params, "a number >= 0");
      if (pl.lipschitz < 0) bad(*v, pm.name("lipschitz"), "a number >= 0");
    }
    if (const Node* v = pm.get("rho_b")) {
      pl.rho_b = constant(*v, pm.name("rho_b"), a.params, "a number >= 0");
      if (pl.rho_b < 0) bad(*v, pm.name("rho_b"), "a number >= 0");
    }
    // Evaluate once at the start so that a domain error shows up now, not mid-run.
    pl.p(a.x0, 0.0);
    pl.dp(a.x0, 0.0);
    pl.w(a.x0, 0.0);
    drop_affine(pl);
  } else if (s_.sim.physical) {
    throw InputError(am.loc(), who +
                                   ": missing key 'plant'; expected plant: {p: ..., b: ...} (or "
                                   "simulation.physical: false)");
  } else {
    pl.p = Expression::compile("0", Expression::x | Expression::t, {}, am.loc(), pm.name("p"));
    pl.dp = pl.p;
    pl.w = Expression::compile("0", Expression::t, {}, am.loc(), pm.name("w"));
    drop_affine(pl);
  }
  // observer
  const Node* obs = am.get("observer");
  Map om(obs, am.loc(), who + ": observer", who + ": observer.", {"eps", "k1", "k2", "alpha"});
  a.observer_loc = om.loc();
  auto& op = a.observer;
  auto obs_value = [&](const char* key, double& out) {
    if (const Node* v = om.get(key)) out = constant(*v, om.name(key), a.params, "a number");
  };
  obs_value("eps", op.eps);
  obs_value("k1", op.k1);
  obs_value("k2", op.k2);
  obs_value("alpha", op.alpha);
  try {
    etopt::LadrcObserver<double> check(op, who + ": observer");
  } catch (const etopt::invalid_model& e) {
    // Same order as the library's checks: attribute the message to the first bad key.
    const char* key = !(std::isfinite(op.eps) && op.eps > 0) ? "eps"
                      : !(std::isfinite(op.k1) && op.k1 > 0) ? "k1"
                      : !(std::isfinite(op.k2) && op.k2 > 0) ? "k2"
                                                             : "alpha";
    const Node* v = om.get(key);
    throw InputError(v ? v->loc : om.loc(), e.what());
  }
  agent_ids_[a.id] = static_cast<int>(s_.agents.size());
  s_.agents.push_back(std::move(a));
}

CostSpec Reader::read_cost(const Node& v, int agent) {
  const AgentSpec& a = s_.agents[static_cast<std::size_t>(agent)];
  const std::string where = "costs." + a.id;
  Map cm(&v, v.loc, "problem." + where, where + ".", {"a", "b", "c", "f", "df", "curvature"});
  CostSpec c;
  c.loc = v.loc;
  const bool quad = cm.get("a") || cm.get("b") || cm.get("c");
  const bool smooth = cm.get("f") || cm.get("df") || cm.get("curvature");
  if (!v.is_map() || (!quad && !smooth))
    bad(v, where,
        "a quadratic {a: ..., b: ..., c: ...} (a > 0) or {f: ..., df: ..., curvature: [lo, hi]}");
  if (quad && smooth)
    throw InputError(
        v.loc, where +
                   ": mixes quadratic keys (a, b, c) with expression keys (f, df, curvature); "
                   "expected one kind");
  if (quad) {
    c.quadratic = true;
    const Node& an = cm.need("a", "a number > 0");
    c.a = finite(an, cm.name("a"), "a number > 0");
    if (!(c.a > 0))
      bad(an, cm.name("a"),
          "a > 0 for agent " + a.id + " (f(z) = a z^2 + b z + c must be strictly convex)");
    if (const Node* x = cm.get("b")) c.b = finite(*x, cm.name("b"));
    if (const Node* x = cm.get("c")) c.c = finite(*x, cm.name("c"));
    return c;
  }
  c.quadratic = false;
  c.params = a.params;
  const Node& f = cm.need("f", "an expression of z, e.g. \"0.01*z^4 + z^2\"");
  const Node& df = cm.need("df", "the derivative of f, an expression of z");
  c.f = Expression::compile(text(f, cm.name("f"), "an expression of z"), Expression::z, a.params,
                            f.loc, cm.name("f"));
  c.df = Expression::compile(text(df, cm.name("df"), "an expression of z"), Expression::z, a.params,
                             df.loc, cm.name("df"));
  const Node& cv = cm.need("curvature", "[lo, hi], bounds of f'' with 0 < lo <= hi");
  if (!cv.is_seq() || cv.seq.size() != 2)
    bad(cv, cm.name("curvature"), "[lo, hi], bounds of f'' with 0 < lo <= hi");
  c.lo = finite(cv.seq[0], cm.name("curvature") + "[0]");
  c.hi = finite(cv.seq[1], cm.name("curvature") + "[1]");
  if (!(c.lo > 0 && c.lo <= c.hi))
    bad(cv, cm.name("curvature"), "[lo, hi] with 0 < lo <= hi (f strictly convex)");
  c.curvature_loc = cv.loc;
  c.f(0.0, 0.0, a.x0);
  c.df(0.0, 0.0, a.x0);
  return c;
}

void Reader::read_problem(const Node& prob) {
  Map pm(&prob, prob.loc, "problem", "problem.", {"costs", "constraints", "curvature_sample"});
  const Node& costs = pm.need("costs", "a mapping {agent id: cost}");
  if (!costs.is_map()) bad(costs, "problem.costs", "a mapping {agent id: cost}");
  s_.costs.assign(s_.agents.size(), CostSpec{});
  std::vector<char> have(s_.agents.size(), 0);
  std::vector<std::string> ids;
  for (const auto& a : s_.agents)
    ids.push_back(a.id);
  for (const auto& e : costs.map) {
    auto it = agent_ids_.find(e.key);
    if (it == agent_ids_.end())
      throw InputError(e.key_loc, "problem.costs: '" + e.key + "' is not an agent id" +
                                      did_you_mean(e.key, ids) +
                                      "; expected one cost per agent of network.agents");
    s_.costs[static_cast<std::size_t>(it->second)] = read_cost(e.value, it->second);
    have[static_cast<std::size_t>(it->second)] = 1;
  }
  for (std::size_t i = 0; i < have.size(); ++i)
    if (!have[i])
      throw InputError(costs.loc, "problem.costs: agent " + s_.agents[i].id + " (" +
                                      s_.agents[i].loc.text() +
                                      ") has no cost; every agent needs one, e.g. " +
                                      s_.agents[i].id + ": {a: 1.0, b: 0.0, c: 0.0}");
  if (const Node* cs = pm.get("curvature_sample")) {
    if (!cs->is_seq() || cs->seq.size() != 2)
      bad(*cs, "problem.curvature_sample", "[lo, hi] with lo < hi");
    s_.curvature_sample_lo = finite(cs->seq[0], "problem.curvature_sample[0]");
    s_.curvature_sample_hi = finite(cs->seq[1], "problem.curvature_sample[1]");
    if (!(s_.curvature_sample_lo < s_.curvature_sample_hi))
      bad(*cs, "problem.curvature_sample", "[lo, hi] with lo < hi");
  }
  const Node* cons = pm.get("constraints");
  s_.constraints_loc = cons ? cons->loc : pm.loc();
  if (const Entry* e = pm.entry("constraints")) s_.constraints_loc = e->key_loc;
  if (!cons || cons->is_null()) return;
  if (!cons->is_seq())
    bad(*cons, "problem.constraints", "a list of constraints (- name: ..., terms: ..., rhs: ...)");
  check_count(*cons, "problem.constraints", "constraints");
  for (std::size_t k = 0; k < cons->seq.size(); ++k) {
    const Node& c = cons->seq[k];
    const std::string where0 = "problem.constraints[" + std::to_string(k) + "]";
    Map cm(&c, c.loc, where0, where0 + ".", {"name", "terms", "rhs"});
    if (!c.is_map()) bad(c, where0, "a mapping with name, terms and rhs");
    ConstraintSpec spec;
    const Node& nn = cm.need("name", "a unique name");
    spec.name = text(nn, cm.name("name"), "a unique name");
    spec.loc = nn.loc;
    if (!valid_id(spec.name)) bad(nn, cm.name("name"), "a name of letters, digits, _ . - only");
    if (auto it = constraint_ids_.find(spec.name); it != constraint_ids_.end())
      throw InputError(nn.loc, cm.name("name") + " = " + spec.name +
                                   ": duplicate constraint name (first at " +
                                   s_.constraints[static_cast<std::size_t>(it->second)].loc.text() +
                                   "); expected unique names");
    if (agent_ids_.count(spec.name))
      throw InputError(nn.loc,
                       cm.name("name") + " = " + spec.name +
                           ": is also an agent id; expected a name different from every agent id "
                           "(events.csv and trigger maps use both)");
    constraint_ids_[spec.name] = static_cast<int>(s_.constraints.size());
    const std::string who = "constraint " + spec.name;
    const Node& terms = cm.need("terms", "a mapping {agent id: coefficient}");
    if (!terms.is_map() || terms.map.empty())
      bad(terms, who + ": terms", "a non-empty mapping {agent id: coefficient}");
    bool nonzero = false;
    for (const auto& e : terms.map) {
      auto it = agent_ids_.find(e.key);
      if (it == agent_ids_.end())
        throw InputError(e.key_loc, who + ": terms names '" + e.key +
                                        "', which is not an agent id" + did_you_mean(e.key, ids) +
                                        "; expected ids of network.agents");
      const double coef = finite(e.value, who + ": terms." + e.key);
      nonzero = nonzero || coef != 0.0;
      spec.terms.emplace_back(it->second, coef);
    }
    if (!nonzero) bad(terms, who + ": terms", "at least one nonzero coefficient");
    const Node& rhs = cm.need("rhs", "a number");
    spec.rhs = finite(rhs, who + ": rhs");
    spec.rhs_loc = rhs.loc;
    s_.constraints.push_back(std::move(spec));
  }
}

void Reader::read_output(const Node* node, const Loc& fallback, const std::string& out_dir,
                         const std::string& config_dir) {
  Map om(node, fallback, "output", "output.", {"dir", "agents"});
  std::string dir = "out";
  std::string base = config_dir;
  if (const Node* v = om.get("dir")) {
    dir = text(*v, "output.dir", "a directory name");
    if (dir.empty()) bad(*v, "output.dir", "a non-empty directory name");
    base = v->dir;
  }
  fs::path p(dir);
  if (!out_dir.empty())
    s_.output_dir = out_dir;
  else
    s_.output_dir = (p.is_absolute() ? p : (fs::path(base) / p)).lexically_normal().string();
  s_.traced.assign(s_.agents.size(), 1);
  if (const Node* v = om.get("agents")) {
    if (v->is_scalar() && v->scalar == "all") return;
    if (!v->is_seq()) bad(*v, "output.agents", "all, or a list of agent ids");
    std::fill(s_.traced.begin(), s_.traced.end(), 0);
    for (std::size_t k = 0; k < v->seq.size(); ++k)
      s_.traced[static_cast<std::size_t>(
          agent_index(v->seq[k], "output.agents[" + std::to_string(k) + "]"))] = 1;
  }
}

void Reader::read_scenario(const Node* node) {
  if (!node || node->is_null()) return;
  if (!node->is_seq())
    bad(*node, "scenario", "a list of timed changes (- at: ..., rhs | cost | disconnect: ...)");
  std::vector<ScenarioSpec> list;
  for (std::size_t k = 0; k < node->seq.size(); ++k) {
    const Node& item = node->seq[k];
    const std::string where = "scenario[" + std::to_string(k) + "]";
    Map im(&item, item.loc, where, where + ".", {"at", "rhs", "cost", "disconnect"});
    if (!item.is_map()) bad(item, where, "a mapping with at and one of rhs, cost, disconnect");
    ScenarioSpec sc;
    const Node& at = im.need("at", "a time > 0 (seconds)");
    sc.at = positive(at, im.name("at"), "a time > 0 (seconds)");
    sc.loc = at.loc;
    sc.name = where + " (t = " + fmt(sc.at) + ")";
    sc.label = at.loc.text() + ": " + sc.name;
    const int kinds =
        (im.get("rhs") ? 1 : 0) + (im.get("cost") ? 1 : 0) + (im.get("disconnect") ? 1 : 0);
    if (kinds != 1)
      throw InputError(item.loc, where + ": expected exactly one of rhs, cost, disconnect, got " +
                                     std::to_string(kinds));
    if (const Node* r = im.get("rhs")) {
      Map rm(r, item.loc, where + ".rhs", where + ".rhs.", {"constraint", "value", "scale"});
      if (!r->is_map())
        bad(*r, where + ".rhs",
            "{constraint: name, value: number} or {constraint: name, scale: number}");
      sc.index =
          constraint_index(rm.need("constraint", "a constraint name"), rm.name("constraint"));
      const Node* value = rm.get("value");
      const Node* scale = rm.get("scale");
      if ((value != nullptr) == (scale != nullptr))
        throw InputError(
            r->loc, where + ".rhs: expected exactly one of value (new rhs) and scale (factor)");
      sc.kind = value ? ScenarioSpec::Kind::rhs_value : ScenarioSpec::Kind::rhs_scale;
      sc.value = finite(value ? *value : *scale, rm.name(value ? "value" : "scale"));
    } else if (const Node* c = im.get("cost")) {
      Map cm(c, item.loc, where + ".cost", where + ".cost.",
             {"agent", "a", "b", "c", "f", "df", "curvature", "params"});
      if (!c->is_map())
        bad(*c, where + ".cost",
            "{agent: id, a/b/c: number} or {agent: id, f/df/curvature/params}");
      sc.kind = ScenarioSpec::Kind::cost;
      sc.index = agent_index(cm.need("agent", "an agent id"), cm.name("agent"));
    } else {
      const Node* d = im.get("disconnect");
      sc.kind = ScenarioSpec::Kind::disconnect;
      if (d->is_scalar()) {
        sc.agents.push_back(agent_index(*d, im.name("disconnect")));
      } else if (d->is_seq() && !d->seq.empty()) {
        for (std::size_t j = 0; j < d->seq.size(); ++j)
          sc.agents.push_back(
              agent_index(d->seq[j], im.name("disconnect") + "[" + std::to_string(j) + "]"));
      } else {
        bad(*d, im.name("disconnect"), "a non-empty list of agent ids");
      }
    }
    if (sc.at > s_.sim.t_end)
      s_.warnings.push_back(sc.label + ": after t_end = " + fmt(s_.sim.t_end) +
                            "; this change never happens");
    list.push_back(std::move(sc));
  }
  // Cost changes build on the cost in force: walk them in time order (stable, as the driver).
  std::vector<std::size_t> order(list.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return list[x].at < list[y].at; });
  std::vector<CostSpec> current = s_.costs;
  for (std::size_t k : order) {
    ScenarioSpec& sc = list[k];
    if (sc.kind != ScenarioSpec::Kind::cost) continue;
    const Node& item = node->seq[k];
    const Node& c = *item.find("cost");
    const std::string where = "scenario[" + std::to_string(k) + "].cost";
    const AgentSpec& a = s_.agents[static_cast<std::size_t>(sc.index)];
    CostSpec next = current[static_cast<std::size_t>(sc.index)];
    next.loc = c.loc;
    const bool quad = c.find("a") || c.find("b") || c.find("c");
    const bool smooth = c.find("f") || c.find("df") || c.find("curvature") || c.find("params");
    if (!quad && !smooth)
      throw InputError(
          c.loc,
          where +
              ": names no coefficient; expected a, b or c (quadratic cost) or f, df, curvature, "
              "params (expression cost)");
    if (quad && smooth)
      throw InputError(
          c.loc,
          where +
              ": mixes quadratic keys (a, b, c) with expression keys (f, df, curvature, params)");
    if (quad) {
      if (!next.quadratic)
        throw InputError(c.loc, where + ": agent " + a.id +
                                    " has an expression cost (f, df); change f, df, curvature "
                                    "or params instead of a, b, c");
      if (const Node* x = c.find("a")) {
        next.a = finite(*x, where + ".a");
        if (!(next.a > 0))
          bad(*x, where + ".a",
              "a > 0 for agent " + a.id + " (f(z) = a z^2 + b z + c must be strictly convex)");
      }
      if (const Node* x = c.find("b")) next.b = finite(*x, where + ".b");
      if (const Node* x = c.find("c")) next.c = finite(*x, where + ".c");
    } else {
      if (next.quadratic && !(c.find("f") && c.find("df") && c.find("curvature")))
        throw InputError(c.loc, where + ": agent " + a.id +
                                    " has a quadratic cost; change a, b, c, or give all of f, "
                                    "df and curvature to replace it by an expression cost");
      if (next.quadratic) next.params = a.params;
      next.quadratic = false;
      if (const Node* p = c.find("params")) {
        if (!p->is_map()) bad(*p, where + ".params", "a mapping {param name: number}");
        for (const auto& e : p->map) {
          auto it = std::find_if(next.params.begin(), next.params.end(),
                                 [&](const auto& q) { return q.first == e.key; });
          if (it == next.params.end()) {
            std::vector<std::string> pn;
            for (const auto& q : next.params)
              pn.push_back(q.first);
            throw InputError(e.key_loc, where + ".params: agent " + a.id + " has no param '" +
                                            e.key + "'" + did_you_mean(e.key, pn));
          }
          it->second = finite(e.value, where + ".params." + e.key);
        }
      }
      const std::string ftext =
          c.find("f") ? text(*c.find("f"), where + ".f", "an expression of z") : next.f.text();
      const std::string dftext =
          c.find("df") ? text(*c.find("df"), where + ".df", "an expression of z") : next.df.text();
      const Loc floc = c.find("f") ? c.find("f")->loc : next.f.loc();
      const Loc dfloc = c.find("df") ? c.find("df")->loc : next.df.loc();
      next.f = Expression::compile(ftext, Expression::z, next.params, floc, where + ".f");
      next.df = Expression::compile(dftext, Expression::z, next.params, dfloc, where + ".df");
      if (const Node* cv = c.find("curvature")) {
        if (!cv->is_seq() || cv->seq.size() != 2)
          bad(*cv, where + ".curvature", "[lo, hi] with 0 < lo <= hi");
        next.lo = finite(cv->seq[0], where + ".curvature[0]");
        next.hi = finite(cv->seq[1], where + ".curvature[1]");
        if (!(next.lo > 0 && next.lo <= next.hi))
          bad(*cv, where + ".curvature", "[lo, hi] with 0 < lo <= hi");
        next.curvature_loc = cv->loc;
      }
    }
    sc.cost = next;
    current[static_cast<std::size_t>(sc.index)] = next;
  }
  for (std::size_t k : order)
    s_.scenario.push_back(list[k]);
}

bool is_reference_override(const Override& o) {
  return o.path == "network" || o.path == "problem";
}

}  // namespace

Spec load_config(const std::string& path, std::vector<Override>& overrides,
                 const std::string& out_dir, const LoadOptions& options) {
  Spec spec;
  spec.config_path = path;
  spec.limits = options.limits;
  const std::string cwd = ".";
  auto read_file = [&](const std::string& file, const Loc* ref) {
    if (options.read_file) return options.read_file(file, ref);
    return load_yaml_file(file, ref, options.limits.max_file_bytes);
  };
  Node root = read_file(path, nullptr);
  if (!root.is_map())
    throw InputError(root.loc,
                     "config: expected a mapping with network, problem, simulation, ..., got " +
                         root.describe());
  for (auto& o : overrides)
    if (is_reference_override(o)) {
      apply_override(root, {o.path}, o, cwd);
      o.used = true;
    }
  for (const char* key : {"network", "problem"}) {
    Node* v = root.find(key);
    if (!v) continue;  // reported by the reader
    if (v->is_scalar()) {
      fs::path p(v->scalar);
      const std::string file =
          p.is_absolute() ? p.string() : (fs::path(v->dir) / p).lexically_normal().string();
      Loc ref = v->loc;
      *v = read_file(file, &ref);
      if (!v->is_map())
        throw InputError(v->loc, std::string(key) + " file " + file + ": expected a mapping, got " +
                                     v->describe());
    } else if (!v->is_map()) {
      throw InputError(v->loc,
                       std::string(key) + " = " + v->brief() +
                           ": expected a file name (relative to this file) or an inline mapping");
    }
  }
  for (auto& o : overrides) {
    if (o.used) continue;
    apply_override(root, split(o.path, '.'), o, cwd);
    o.used = true;
  }
  spec.tree = root;
  Reader(spec).read(root, out_dir);
  return spec;
}

}  // namespace etopt_sim
