// bench/bench_cases.hpp - what bench_driver's cases share (bench_driver.cpp, and
// bench_nonlinear.cpp, a unit of its own so that the nonlinear plants' Driver instantiations do
// not change how g++ compiles the others: in one unit they made W2's run() 5 % slower).
#pragma once

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstddef>

#include "bench_common.hpp"
#include "workloads.hpp"

namespace etopt_bench {

inline void set_kinks(benchmark::State& state, std::size_t kinks) {
  state.counters["kinks"] = static_cast<double>(kinks);
  state.counters["s_per_kink"] =
      benchmark::Counter(static_cast<double>(kinks) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

inline void set_counters(benchmark::State& state, std::size_t broadcasts, std::size_t least,
                         double cpu) {
  const double total = static_cast<double>(broadcasts) * static_cast<double>(state.iterations());
  state.counters["cpu_s_per_broadcast"] = cpu / total;
  state.counters["broadcasts"] = static_cast<double>(broadcasts);
  state.counters["broadcasts_per_s"] = benchmark::Counter(total, benchmark::Counter::kIsRate);
  state.counters["s_per_broadcast"] =
      benchmark::Counter(total, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["min_agent_bcasts"] = static_cast<double>(least);
}

/// Times run() of fresh drivers from w (any PlantWorkload or Workload).
template <class W>
void time_driver(benchmark::State& state, const W& w, double t_end, Index n) {
  std::size_t broadcasts = 0, least = 0, kinks = 0;
  double cpu = 0.0;
  for (auto _ : state) {
    auto driver = w.make_driver();
    SamplingObserver obs;
    const double cpu0 = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    driver->run(t_end, t_end, obs);
    state.SetIterationTime(seconds_since(start));
    cpu += cpu_seconds() - cpu0;
    benchmark::DoNotOptimize(obs.checksum);
    broadcasts = driver->broadcasts_total();
    least = min_agent_broadcasts(*driver);
    kinks = driver->kinks_total();
  }
  set_counters(state, broadcasts, least, cpu);
  set_kinks(state, kinks);
  state.counters["n"] = static_cast<double>(n);
}

/// Registers the W3 cases with nonlinear plants (bench_nonlinear.cpp).
void register_nonlinear(bool tiny);

}  // namespace etopt_bench
