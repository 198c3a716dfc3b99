// bench/workloads.hpp - seeded generators of the benchmark workloads of issue 5.
//
//   W1  the paper's Example 1 (n = 4, m = 4, rank 3): costs 5, 15, 20, 10 (positive,
//       ALGORITHM.md ERRATUM 3), cost_scale 0.04, rows x11+x12 = x21+x22 = x11+x21 =
//       x12+x22 = 1, the 4-cycle graph, plants dx = (a + da) x + (b + db) u with a = -2..-5,
//       b = 2..5 and da ~ U(-0.5, 0.5) |a|, db ~ U(-0.2, 0.2) b (the ranges of
//       examples/resource_allocation/network.yaml), eps = 0.01, t_end = 10.
//   W2  the shape of Example 2: 59 generators, one balance row sum P = sum Pd, ring
//       1-2-...-59-1 plus chords (1,4), (15,25), (25,35), (35,45), (45,50), quadratic costs
//       a ~ U(0.0048, 0.136), b ~ U(16, 75) (merged generation + transfer cost), Pd ~ U(0, 300),
//       cost_scale 20, plants dP = (r + dr) P + (s + ds) u with r ~ U(5, 10), s ~ U(7, 8),
//       dr ~ U(-0.5, 0.5), ds ~ U(-0.3, 0.3), x0 = Pd, eps = 0.005,
//       require_compatibility = false (the balance row couples non-neighbours), t_end = 10.
//   W3  sparse: n agents on a path, n - 1 rows x_i + x_{i+1} = d_i with d_i ~ U(0.5, 1.5),
//       costs a z^2 + b z with f'' = 2a ~ U(0.5, 2), b ~ U(-1, 1), x0 ~ U(0, 1), plants
//       a ~ U(-5, -1), b ~ U(1, 5), da ~ U(-0.2, 0.2) |a|, db ~ U(-0.1, 0.1) b, eps = 0.01,
//       decentralized rule with HETEROGENEOUS gamma: gamma_a = bound x U(0.5, 0.9) for each
//       of the n + m agents (real and virtual), r_min_a = gamma_a / 10 (uniform gamma makes
//       the rule periodic, ALGORITHM.md 4.1; W3Options::uniform_gamma gives that variant).
//       Why r_min = gamma / 10 and not the `auto` gamma / 2: with heterogeneous gamma on a
//       path, r_min = gamma / 2 makes the sync rule (i) cascade along the path (96 % of the
//       broadcasts are sync, cascades of up to n rounds, each agent broadcasts ~40 times per
//       gamma; bench/README.md); gamma / 10 keeps sync at ~45 % of the broadcasts with about
//       two broadcasts per instant, the sparse regime W3 is meant to measure.
//       t_end = 125 x max_a gamma_a, so every agent broadcasts >= 100 times (each agent fires
//       at most about gamma_a after its previous broadcast; the benchmarks report the
//       smallest per-agent count, which is >= 100 for every size measured).
//   W4  dense: the W2 generator with n agents and a plain ring graph, t_end = 1 (about 100
//       instants of the uniform-gamma rule; every instant is n + 1 broadcasts).
// W1, W2 and W4 use Trigger::automatic (uniform gamma = 0.9 x the admissible bound), like
// `gamma: auto` of the configs.
//
// Randomness: one std::mt19937_64 per workload seeded with `seed`; every uniform draw is
// lo + (hi - lo) * (next() >> 11) * 2^-53 (CONFIG.md), taken agent by agent in the order the
// comments above list them, then (W3) the gammas of agents 0..n+m-1.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <etopt/etopt.hpp>

namespace etopt_bench {

using Plant = etopt::LinearPlant;
using BenchAgent = etopt::Agent<Plant>;
using BenchDriver = etopt::Driver<Plant>;
using etopt::Index;

/// std::mt19937_64 with the explicit uniform formula of CONFIG.md (never
/// std::uniform_real_distribution, whose output is implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1p-53;
  }

 private:
  std::mt19937_64 engine_;
};

/// How the physical layer is simulated.
enum class Physical {
  off,     ///< optimisation layer only
  odeint,  ///< every agent's plant by its odeint dopri5 dense-output stepper
  exact    ///< closed-form propagation of linear plants (IntegratorSettings::exact_linear)
};

inline const char* to_string(Physical p) {
  switch (p) {
    case Physical::off:
      return "off";
    case Physical::odeint:
      return "odeint";
    case Physical::exact:
      return "exact";
  }
  return "?";
}

inline etopt::DriverOptions driver_options(Physical p, bool require_compatibility = true) {
  etopt::DriverOptions o;
  o.physical = p != Physical::off;
  o.integrator.exact_linear = p == Physical::exact;
  o.require_compatibility = require_compatibility;
  return o;
}

/// Everything a Driver (or baseline B) needs, built once.
struct Workload {
  std::string name;
  etopt::Problem problem;
  etopt::Graph graph;
  etopt::Trigger<double> trigger;
  std::vector<BenchAgent> agents;
  etopt::DriverOptions options;
  double t_end;
  std::string gamma_kind;

  Index n() const { return problem.n(); }
  Index m() const { return problem.m(); }
  /// A fresh driver over copies of the model (the workload stays usable).
  std::unique_ptr<BenchDriver> make_driver() const {
    return std::make_unique<BenchDriver>(problem, graph, trigger, agents, options);
  }
  /// A driver that takes the model over (no second copy: for memory measurements).
  std::unique_ptr<BenchDriver> into_driver() && {
    return std::make_unique<BenchDriver>(std::move(problem), std::move(graph), std::move(trigger),
                                         std::move(agents), options);
  }
};

inline etopt::SparseMatrix sparse(Index rows, Index cols,
                                  const std::vector<Eigen::Triplet<double>>& terms) {
  etopt::SparseMatrix C(rows, cols);
  C.setFromTriplets(terms.begin(), terms.end());
  C.makeCompressed();
  return C;
}

inline etopt::Trigger<double> automatic_trigger(const etopt::Problem& p) {
  const Index count = p.n() + p.m();
  return etopt::Trigger<double>(
      etopt::Trigger<double>::automatic(etopt::TriggerRule::decentralized, count,
                                        etopt::admissible_gamma(p.M_lo(), p.M_hi()),
                                        etopt::admissible_kappa(p.M_lo(), p.M_hi())),
      count);
}

inline BenchAgent make_agent(Index i, Plant plant, double eps, double x0) {
  etopt::LadrcObserver<double>::Params op;
  op.eps = eps;
  op.k1 = 2.0;
  op.k2 = 1.0;
  op.alpha = -5.0;
  return BenchAgent("agent" + std::to_string(i), plant, etopt::LadrcObserver<double>(op), x0);
}

// ---- W1 -----------------------------------------------------------------------------------
inline Workload w1(Physical physical, std::uint64_t seed = 1, double t_end = 10.0) {
  Rng rng(seed);
  const std::vector<Eigen::Triplet<double>> terms = {{0, 0, 1}, {0, 1, 1}, {1, 2, 1}, {1, 3, 1},
                                                     {2, 0, 1}, {2, 2, 1}, {3, 1, 1}, {3, 3, 1}};
  etopt::ProblemOptions po;
  po.cost_scale = 0.04;
  etopt::Problem problem({etopt::Cost::quadratic(5), etopt::Cost::quadratic(15),
                          etopt::Cost::quadratic(20), etopt::Cost::quadratic(10)},
                         sparse(4, 4, terms), Eigen::VectorXd::Ones(4), po);
  const double a[] = {-2, -3, -4, -5}, b[] = {2, 3, 4, 5};
  std::vector<BenchAgent> agents;
  for (Index i = 0; i < 4; ++i) {
    const double da = rng.uniform(-0.5, 0.5) * std::abs(a[i]);
    const double db = rng.uniform(-0.2, 0.2) * b[i];
    agents.push_back(make_agent(i, Plant(a[i], b[i], da, db), 0.01, 0.0));
  }
  auto trigger = automatic_trigger(problem);
  return Workload{"W1",
                  std::move(problem),
                  etopt::Graph(4, {{0, 1}, {2, 3}, {0, 2}, {1, 3}}),
                  std::move(trigger),
                  std::move(agents),
                  driver_options(physical),
                  t_end,
                  "uniform (Trigger::automatic)"};
}

// ---- W2 / W4: economic dispatch shape ---------------------------------------------------------
inline Workload dispatch(std::string name, Index n,
                         const std::vector<std::pair<Index, Index>>& chords, Physical physical,
                         std::uint64_t seed, double t_end) {
  Rng rng(seed);
  std::vector<etopt::Cost> costs;
  std::vector<BenchAgent> agents;
  std::vector<Eigen::Triplet<double>> terms;
  costs.reserve(static_cast<std::size_t>(n));
  agents.reserve(static_cast<std::size_t>(n));
  terms.reserve(static_cast<std::size_t>(2 * n));
  double demand = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double a = rng.uniform(0.0048, 0.136), b = rng.uniform(16.0, 75.0);
    const double pd = rng.uniform(0.0, 300.0);
    const double r = rng.uniform(5.0, 10.0), s = rng.uniform(7.0, 8.0);
    const double dr = rng.uniform(-0.5, 0.5), ds = rng.uniform(-0.3, 0.3);
    costs.push_back(etopt::Cost::quadratic(a, b));
    agents.push_back(make_agent(i, Plant(r, s, dr, ds, 0.3), 0.005, pd));
    terms.emplace_back(0, i, 1.0);
    demand += pd;
  }
  etopt::ProblemOptions po;
  po.cost_scale = 20.0;
  etopt::Problem problem(std::move(costs), sparse(1, n, terms),
                         Eigen::VectorXd::Constant(1, demand), po);
  etopt::Graph graph(n);
  for (Index i = 0; i < n; ++i)
    graph.add_edge(i, (i + 1) % n);
  for (const auto& [i, j] : chords)
    graph.add_edge(i, j);
  auto trigger = automatic_trigger(problem);
  return Workload{std::move(name),
                  std::move(problem),
                  std::move(graph),
                  std::move(trigger),
                  std::move(agents),
                  driver_options(physical, false),
                  t_end,
                  "uniform (Trigger::automatic)"};
}

inline Workload w2(Physical physical, std::uint64_t seed = 1, double t_end = 10.0) {
  // the paper's chords, 1-based (1,4), (15,25), (25,35), (35,45), (45,50)
  return dispatch("W2", 59, {{0, 3}, {14, 24}, {24, 34}, {34, 44}, {44, 49}}, physical, seed,
                  t_end);
}

inline Workload w4(Index n, Physical physical, std::uint64_t seed = 1, double t_end = 1.0) {
  return dispatch("W4", n, {}, physical, seed, t_end);
}

// ---- W3: path -----------------------------------------------------------------------------------
struct W3Options {
  Index n = 1000;
  Physical physical = Physical::off;
  std::uint64_t seed = 1;
  double t_end = 0.0;          ///< 0: 125 x max gamma (>= 100 broadcasts per agent)
  bool uniform_gamma = false;  ///< true: Trigger::automatic (the periodic case)
  double r_min_ratio = 0.1;    ///< heterogeneous gamma: r_min_a = r_min_ratio x gamma_a
};

inline Workload w3(const W3Options& o) {
  Rng rng(o.seed);
  const Index n = o.n;
  std::vector<etopt::Cost> costs;
  std::vector<BenchAgent> agents;
  std::vector<Eigen::Triplet<double>> terms;
  costs.reserve(static_cast<std::size_t>(n));
  agents.reserve(static_cast<std::size_t>(n));
  terms.reserve(static_cast<std::size_t>(2 * n));
  Eigen::VectorXd d(n - 1);
  etopt::Graph graph(n);
  for (Index i = 0; i < n; ++i) {
    const double curvature = rng.uniform(0.5, 2.0), lin = rng.uniform(-1.0, 1.0);
    costs.push_back(etopt::Cost::quadratic(0.5 * curvature, lin));
    if (i + 1 < n) {
      d[i] = rng.uniform(0.5, 1.5);
      terms.emplace_back(i, i, 1.0);
      terms.emplace_back(i, i + 1, 1.0);
      graph.add_edge(i, i + 1);
    }
    const double x0 = rng.uniform(0.0, 1.0);
    const double a = rng.uniform(-5.0, -1.0), b = rng.uniform(1.0, 5.0);
    const double da = rng.uniform(-0.2, 0.2) * std::abs(a), db = rng.uniform(-0.1, 0.1) * b;
    agents.push_back(make_agent(i, Plant(a, b, da, db), 0.01, x0));
  }
  etopt::Problem problem(std::move(costs), sparse(n - 1, n, terms), std::move(d));
  const Index count = problem.n() + problem.m();
  const double bound = etopt::admissible_gamma(problem.M_lo(), problem.M_hi());
  auto params =
      etopt::Trigger<double>::automatic(etopt::TriggerRule::decentralized, count, bound,
                                        etopt::admissible_kappa(problem.M_lo(), problem.M_hi()));
  if (!o.uniform_gamma)
    for (Index a = 0; a < count; ++a) {
      const double g = bound * rng.uniform(0.5, 0.9);
      params.gamma[static_cast<std::size_t>(a)] = g;
      params.r_min[static_cast<std::size_t>(a)] = o.r_min_ratio * g;
    }
  double gamma_max = 0.0;
  for (double g : params.gamma)
    gamma_max = std::max(gamma_max, g);
  etopt::Trigger<double> trigger(std::move(params), count);
  return Workload{"W3",
                  std::move(problem),
                  std::move(graph),
                  std::move(trigger),
                  std::move(agents),
                  driver_options(o.physical),
                  o.t_end > 0 ? o.t_end : 125.0 * gamma_max,
                  o.uniform_gamma ? "uniform (Trigger::automatic)"
                                  : "heterogeneous: bound x U(0.5, 0.9), r_min = " +
                                        std::to_string(o.r_min_ratio) + " gamma"};
}

inline Workload w3(Index n, Physical physical, double t_end = 0.0) {
  W3Options o;
  o.n = n;
  o.physical = physical;
  o.t_end = t_end;
  return w3(o);
}

/// Builds a workload by name: W1, W2, W3 (n), W4 (n).
inline Workload make_workload(const std::string& name, Index n, Physical physical,
                              double t_end = 0.0) {
  if (name == "W1") return t_end > 0 ? w1(physical, 1, t_end) : w1(physical);
  if (name == "W2") return t_end > 0 ? w2(physical, 1, t_end) : w2(physical);
  if (name == "W3") return w3(n, physical, t_end);
  if (name == "W4") return t_end > 0 ? w4(n, physical, 1, t_end) : w4(n, physical);
  throw etopt::invalid_model("unknown workload " + name + " (expected W1, W2, W3 or W4)");
}

// ---- W3 with nonlinear plants (the odeint path as nonlinear plants take it) ----------------
/// W3's plant made nonlinear as a user would write it as a C++ type: nominal p(x) = a x - c x^3
/// (c = 0.2, known to the controller), truth p(x) + da x + k sin(x) + (b + db) u (k = 0.1: a
/// nonlinear model error). No nominal_increment (the observer evaluates p(y + e) - p(y) as
/// written) and no linear(): the odeint path, always.
struct CubicPlant {
  double a, b, da, db;
  double c = 0.2, k = 0.1;
  double nominal(double x, double /*t*/) const noexcept { return a * x - c * x * x * x; }
  double gain() const noexcept { return b; }
  double rate(double x, double u, double t) const noexcept {
    return nominal(x, t) + da * x + k * std::sin(x) + (b + db) * u;
  }
  double lipschitz() const noexcept { return std::numeric_limits<double>::quiet_NaN(); }
  double rho_b() const noexcept { return std::abs(db); }
  std::optional<etopt::LinearCoefficients> linear() const noexcept { return std::nullopt; }
};

/// The same plant as callables (etopt::FunctionPlant: what etopt_sim builds from expressions,
/// without the expression evaluation itself).
inline etopt::FunctionPlant function_plant(const CubicPlant& p) {
  return etopt::FunctionPlant([p](double x, double t) { return p.nominal(x, t); }, p.b,
                              [p](double x, double u, double t) { return p.rate(x, u, t); });
}

/// A workload whose agents have plants of type P: `base`'s problem, graph, trigger, options
/// and horizon, and its agents' names, observers and x0 with plant make(base's linear plant)
/// each (base's own agents are released).
template <class P>
struct PlantWorkload {
  Workload base;
  std::vector<etopt::Agent<P>> agents;
  std::unique_ptr<etopt::Driver<P>> make_driver() const {
    return std::make_unique<etopt::Driver<P>>(base.problem, base.graph, base.trigger, agents,
                                              base.options);
  }
  /// A driver that takes the model over (no second copy: for memory measurements).
  std::unique_ptr<etopt::Driver<P>> into_driver() && {
    return std::make_unique<etopt::Driver<P>>(std::move(base.problem), std::move(base.graph),
                                              std::move(base.trigger), std::move(agents),
                                              base.options);
  }
};
template <class P, class Make>
PlantWorkload<P> with_plants(Workload base, Make make) {
  PlantWorkload<P> w{std::move(base), {}};
  w.agents.reserve(w.base.agents.size());
  for (const auto& a : w.base.agents)
    w.agents.emplace_back(a.name(), make(a.plant()), a.observer(), a.state()[0]);
  std::vector<BenchAgent>().swap(w.base.agents);  // not used again: no second copy in memory
  return w;
}
/// W3 (odeint path) with CubicPlant's nonlinear terms on each agent's drawn a, b, da, db.
inline CubicPlant cubic_of(const Plant& p) {
  const auto lc = *p.linear();
  return CubicPlant{lc.a, lc.b, lc.true_a - lc.a, lc.true_b - lc.b};
}
/// The same as a FunctionPlant.
inline etopt::FunctionPlant function_of(const Plant& p) {
  return function_plant(cubic_of(p));
}
inline PlantWorkload<CubicPlant> w3_cubic(Index n, double t_end = 0.0) {
  return with_plants<CubicPlant>(w3(n, Physical::odeint, t_end), cubic_of);
}
inline PlantWorkload<etopt::FunctionPlant> w3_function(Index n, double t_end = 0.0) {
  return with_plants<etopt::FunctionPlant>(w3(n, Physical::odeint, t_end), function_of);
}

/// Smallest per-agent broadcast count of a finished run (real and virtual agents).
template <class D>
inline std::size_t min_agent_broadcasts(const D& d) {
  std::size_t least = static_cast<std::size_t>(-1);
  for (Index a = 0; a < d.n() + d.m(); ++a)
    least = std::min(least, d.broadcasts(a));
  return least;
}

}  // namespace etopt_bench
