// bench/bench_nonlinear.cpp - bench_driver's W3 cases with nonlinear plants on the odeint path:
// etopt/W3/n:N/physical:odeint/plant:cubic (CubicPlant, an inline C++ type) and plant:function
// (the same plant as an etopt::FunctionPlant), N = 1e3 and 1e4 (20 with --tiny). Counters as
// bench_driver.cpp's, with kinks and s_per_kink.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench_cases.hpp"

namespace etopt_bench {

namespace {

/// The nonlinear plants of a W3 case on the odeint path: CubicPlant, or CubicPlant as an
/// etopt::FunctionPlant (workloads.hpp).
enum class PlantKind { cubic, function };

/// make(n, t_end), built once per (n, t_end).
template <class P>
const PlantWorkload<P>& cached(Index n, double t_end, PlantWorkload<P> (*make)(Index, double)) {
  static std::map<std::pair<Index, double>, std::unique_ptr<PlantWorkload<P>>> cache;
  auto& w = cache[{n, t_end}];
  if (!w) w = std::make_unique<PlantWorkload<P>>(make(n, t_end));
  return *w;
}

/// W3 on the odeint path with nonlinear plants (CubicPlant inline, or through FunctionPlant).
void run_nonlinear(benchmark::State& state, Index n, double t_end, PlantKind kind) {
  if (kind == PlantKind::cubic) {
    const auto& w = cached(n, t_end, w3_cubic);
    time_driver(state, w, w.base.t_end, n);
  } else {
    const auto& w = cached(n, t_end, w3_function);
    time_driver(state, w, w.base.t_end, n);
  }
}

}  // namespace

void register_nonlinear(bool tiny) {
  // W3 with nonlinear plants on the odeint path (n = 1e3, 1e4; their kinks are W3's): the
  // plant as an inline C++ type and as callables.
  for (Index n : tiny ? std::vector<Index>{20} : std::vector<Index>{1000, 10000})
    for (PlantKind kind : {PlantKind::cubic, PlantKind::function}) {
      const std::string name = "etopt/W3/n:" + std::to_string(n) + "/physical:odeint/plant:" +
                               (kind == PlantKind::cubic ? "cubic" : "function");
      auto* b =
          benchmark::RegisterBenchmark(name.c_str(), run_nonlinear, n, tiny ? 0.3 : 0.0, kind);
      b->UseManualTime()->Unit(benchmark::kMillisecond);
      if (tiny) b->Iterations(1);
    }
}

}  // namespace etopt_bench
