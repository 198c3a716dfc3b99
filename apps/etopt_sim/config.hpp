// config.hpp - config.yaml / network.yaml / problem.yaml into a validated model spec.
//
// load_config() reads the files (CONFIG.md), applies the --set overrides, merges `defaults`
// into every agent key by key, draws the params from `seed` (std::mt19937_64; each uniform
// draw is lo + (hi - lo) * (next() >> 11) * 2^-53, agents in file order, within an agent the
// merged params in order: the defaults' keys first, then the agent's own new keys), compiles
// every expression and checks everything that does not need the library's linear algebra.
// Every problem is an InputError "FILE:LINE:COLUMN: key = value: what was expected".
// Checks that need the assembled problem (rank, consistency, compatibility, curvature
// sampling, the admissible gamma) are done by the simulator (simulate.hpp), with the
// locations kept here.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "etopt/ladrc_observer.hpp"
#include "etopt/trigger.hpp"
#include "expression.hpp"
#include "limits.hpp"
#include "tree.hpp"

namespace etopt_sim {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

struct PlantSpec {
  Expression p;   ///< nominal p(x, t)
  Expression dp;  ///< true model error Dp(x, t)
  Expression w;   ///< disturbance w(t)
  double b = 1.0;
  double db = 0.0;
  double lipschitz = nan_value;
  double rho_b = nan_value;
  bool given = false;  ///< false only with physical: false and no plant in the file
  Loc loc;
};

struct AgentSpec {
  std::string id;
  Loc loc;  ///< the agent's `id` value
  double x0 = 0.0;
  Params params;  ///< drawn / given, in merged order
  PlantSpec plant;
  etopt::LadrcObserver<double>::Params observer;
  Loc observer_loc;
};

struct CostSpec {
  bool quadratic = true;
  double a = 0.0, b = 0.0, c = 0.0;  ///< quadratic: a z^2 + b z + c
  Expression f, df;                  ///< smooth: f(z), f'(z)
  double lo = 0.0, hi = 0.0;         ///< smooth: claimed bounds of f''
  Params params;                     ///< smooth: the params its expressions were compiled with
  Loc loc;                           ///< the cost's entry
  Loc curvature_loc;
};

struct ConstraintSpec {
  std::string name;
  Loc loc;                                    ///< the constraint's `name` value
  std::vector<std::pair<int, double>> terms;  ///< (agent index, coefficient), file order
  double rhs = 0.0;
  Loc rhs_loc;  ///< the `rhs` value (a `--set` override has its own)
};

struct ScenarioSpec {
  enum class Kind { rhs_value, rhs_scale, cost, disconnect };
  double at = 0.0;
  Kind kind = Kind::rhs_value;
  Loc loc;        ///< the entry's `at`
  int index = 0;  ///< constraint (rhs_*) or agent (cost)
  double value = 0.0;
  CostSpec cost;  ///< the complete new cost (earlier changes of the same agent applied)
  std::vector<int> agents;
  std::string label;  ///< "FILE:LINE:COL: scenario[k] (t = at)"
  std::string name;   ///< "scenario[k] (t = at)"
};

/// A per-agent-or-constraint trigger value: explicit (with its location) or auto.
struct PerAgent {
  std::vector<std::optional<double>> value;  ///< n + m entries; nullopt = auto
  std::vector<Loc> loc;
  Loc key_loc;  ///< the key (gamma / r_min), or where the rule was chosen
};

struct TriggerSpec {
  etopt::TriggerRule rule = etopt::TriggerRule::decentralized;
  etopt::TriggerForm form = etopt::TriggerForm::proof;
  PerAgent gamma, r_min;
  std::optional<double> kappa;  ///< nullopt = auto
  Loc kappa_loc;
  double period = 0.01;
  Loc period_loc;  ///< where period was given (none: the default)
  double threshold = 0.0;
  Loc threshold_loc;
};

struct SimulationSpec {
  double t_end = 0.0;
  double output_dt = 0.01;
  bool augmented = true;
  bool require_compatibility = true;
  double cost_scale = 1.0;
  bool physical = true;
  TriggerSpec trigger;
  double rel_tol = 1e-8, abs_tol = 1e-10, event_tol = 1e-12, max_dt = 0.0;
  double state_bound = 0.0;         ///< divergence bound on |y|, |mu|, |x|; 0: auto
  double max_broadcast_rate = 0.0;  ///< per agent and unit of time; 0: auto, < 0: off
  /// Plant right-hand-side evaluations one agent may need for the whole run (projected from
  /// its pace) before the stepper is said not to make progress; <= 0: no limit.
  double max_evaluations = 1e9;
  bool exact_linear = true;  ///< linear plants propagated in closed form between kinks
  bool predict_roots = true;
  int threads = 1;
  /// The driver's partitioned loop with threads >= 2: "auto", "off" or "always".
  std::string partition = "auto";
  Loc t_end_loc, lagrangian_loc;
};

struct Spec {
  std::string config_path;
  Limits limits;  ///< in force for this run (--force lifts them)
  Node tree;      ///< the effective config (overrides applied, network/problem inlined, unmerged)
  std::uint64_t seed = 1;
  SimulationSpec sim;
  std::string output_dir;    ///< resolved (relative to the config file, or --out)
  std::vector<char> traced;  ///< per agent: written to traces.csv
  std::vector<AgentSpec> agents;
  std::vector<std::pair<int, int>> edges;
  Loc edges_loc;
  std::vector<CostSpec> costs;  ///< by agent index
  std::vector<ConstraintSpec> constraints;
  Loc constraints_loc;
  double curvature_sample_lo = -10.0, curvature_sample_hi = 10.0;
  std::vector<ScenarioSpec> scenario;  ///< sorted by time (stable)
  std::vector<std::string> warnings;   ///< found while reading (ignored keys, ...)

  int n() const { return static_cast<int>(agents.size()); }
  int m() const { return static_cast<int>(constraints.size()); }
  /// Agent id or constraint name of augmented index a (real, then virtual).
  const std::string& name_of(int a) const {
    return a < n() ? agents[static_cast<std::size_t>(a)].id
                   : constraints[static_cast<std::size_t>(a - n())].name;
  }
};

/// How load_config reads its files.
struct LoadOptions {
  Limits limits;  ///< size limits (--force: Limits::none())
  /// Reads one YAML file (the config, or a network / problem file it names) into a tree.
  /// Empty: load_yaml_file with limits.max_file_bytes. The fuzz target serves in-memory text.
  std::function<Node(const std::string& path, const Loc* referenced_from)> read_file;
};

/// Reads and validates. `out_dir` (from --out, may be empty) overrides output.dir.
Spec load_config(const std::string& path, std::vector<Override>& overrides,
                 const std::string& out_dir, const LoadOptions& options = {});

/// YAML plain scalar that is a number (YAML 1.2 core schema: 1, -2.5, 1e-3, .inf, .nan).
bool parse_number(const std::string& text, double& out);

}  // namespace etopt_sim
