// bench/bench_driver.cpp - Google Benchmark cases of issue 5: the etopt Driver on W1..W4 with
// the physical layer off, on through odeint, and on through the exact linear path; baseline B
// on W1, W2 and W3 (bench/README.md has the results and the commands); and one closed-form
// propagation of the exact path (propagate/spectral against propagate/pade); and the
// machine's latency for cold lines (memory/..., one chain of dependent loads or eight).
//
// Each iteration builds a fresh Driver from a workload generated once (not timed), runs it
// to t_end sampling every agent at t = 0 and t = t_end (so no plant is left un-advanced),
// and times run() alone (manual timing). Counters:
//   broadcasts        per run (real + virtual agents, init included)
//   broadcasts_per_s  Counter(kIsRate): broadcasts per second of wall time
//   s_per_broadcast   Counter(kIsRate | kInvert): wall time per broadcast
//   cpu_s_per_broadcast  CPU time of run() per broadcast (robust to other processes)
//   min_agent_bcasts  smallest per-agent broadcast count (W3 must have >= 100)
//
//   bench_driver [--tiny] [google benchmark flags]
// --tiny registers every case at a tiny size with one iteration (the bench_smoke ctest).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <etopt/detail/linear_propagator.hpp>

#include "baseline_b.hpp"
#include "bench_cases.hpp"
#include "bench_common.hpp"
#include "workloads.hpp"

namespace {

using namespace etopt_bench;

struct Case {
  std::string workload;
  Index n = 0;
  Physical physical = Physical::off;
  double t_end = 0.0;  ///< 0: the workload's own
};

const Workload& cached(const Case& c) {
  static std::map<std::string, std::unique_ptr<Workload>> cache;
  const std::string key = c.workload + "/" + std::to_string(c.n) + "/" + to_string(c.physical) +
                          "/" + std::to_string(c.t_end);
  auto& slot = cache[key];
  if (!slot) slot = std::make_unique<Workload>(make_workload(c.workload, c.n, c.physical, c.t_end));
  return *slot;
}

void run_driver(benchmark::State& state, Case c) {
  const Workload& w = cached(c);
  time_driver(state, w, w.t_end, w.n());
}

void run_baseline(benchmark::State& state, Case c) {
  const Workload& w = cached(c);
  BaselineB<Plant>::Options o;
  o.physical = c.physical != Physical::off;
  o.integrator = w.options.integrator;
  o.event_tol = w.options.event_tol;
  std::size_t broadcasts = 0;
  double cpu = 0.0;
  for (auto _ : state) {
    BaselineB<Plant> b(w.problem, w.graph, w.trigger, w.agents, o);
    const double cpu0 = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    b.run(w.t_end, [](const etopt::Broadcast&) {});
    state.SetIterationTime(seconds_since(start));
    cpu += cpu_seconds() - cpu0;
    benchmark::DoNotOptimize(b.state().data());
    broadcasts = b.broadcasts_total();
  }
  set_counters(state, broadcasts, 0, cpu);
  state.counters["n"] = static_cast<double>(w.n());
}

std::string name_of(const std::string& impl, const Case& c) {
  std::string s = impl + "/" + c.workload;
  if (c.workload == "W3" || c.workload == "W4") s += "/n:" + std::to_string(c.n);
  s += std::string("/physical:") + to_string(c.physical);
  if (c.t_end > 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "/t_end:%g", c.t_end);
    s += buf;
  }
  return s;
}

// One closed-form propagation of a W3-like plant (model errors -20 % / +20 %) over an interval
// that changes every call (64 lengths in 5-50 ms, so no cached exponential is reused):
// spectral = the propagator's default, pade = Eigen's matrix exponential (allow_spectral off).
void run_propagate(benchmark::State& state, bool spectral) {
  auto prop =
      etopt::detail::LinearPropagator::make(-1.0, 1.0, -0.8, 1.2, 0.01, 2.0, 1.0, -5.0, spectral);
  if (!prop || prop->spectral() != spectral) {
    state.SkipWithError("propagator not built as asked");
    return;
  }
  std::vector<double> taus(64);
  for (std::size_t k = 0; k < taus.size(); ++k)
    taus[k] = 0.005 + 0.045 * static_cast<double>((k * 37) % 64) / 63.0;
  Eigen::Vector3d z(0.1, -0.02, 3.0);
  std::size_t k = 0;
  for (auto _ : state) {
    const double tau = taus[k++ & 63];
    z = prop->propagate(z, tau, 1.0, 1.0 + 0.5 * tau, 0.5);
    benchmark::DoNotOptimize(z);
  }
}

/// The memory cases' fixed-seed generator (xorshift64) and their shuffles of 0 .. count - 1:
/// random_cycle, the one cycle they walk (Sattolo's: next[k] is the element after k), and
/// random_permutation, any permutation (Fisher-Yates). The two differ only in the swap range.
struct XorShift {
  std::uint64_t x = 0x9e3779b97f4a7c15ULL;
  std::uint64_t operator()() noexcept {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  }
};
std::vector<std::size_t> shuffled(std::size_t count, XorShift& draw, bool one_cycle) {
  std::vector<std::size_t> v(count);
  for (std::size_t k = 0; k < count; ++k)
    v[k] = k;
  for (std::size_t k = count - 1; k > 0; --k)
    std::swap(v[k], v[draw() % (one_cycle ? k : k + 1)]);
  return v;
}
std::vector<std::size_t> random_cycle(std::size_t count, XorShift& draw) {
  return shuffled(count, draw, true);
}
std::vector<std::size_t> random_permutation(std::size_t count, XorShift& draw) {
  return shuffled(count, draw, false);
}

// The machine's floor for cold lines: loads from a random cyclic permutation over `bytes`
// (one 64-byte line per element, Sattolo's shuffle with a fixed seed, so every load misses
// once the array is larger than the caches). chains = 1: each load's address is the previous
// load's value (a broadcast's dependent misses: offsets, then entries, then records);
// chains = 8: eight such walks interleaved, whose misses can overlap. Counter s_per_load.
void run_memory(benchmark::State& state, std::size_t bytes, int chains) {
  struct alignas(64) Line {
    std::size_t next;
  };
  const std::size_t count = bytes / sizeof(Line);
  std::vector<Line> lines(count);
  XorShift draw;
  const auto next = random_cycle(count, draw);
  for (std::size_t k = 0; k < count; ++k)
    lines[k].next = next[k];
  std::size_t at[8] = {};
  for (int c = 0; c < chains; ++c)
    at[c] = (static_cast<std::size_t>(c) * count) / static_cast<std::size_t>(chains);
  const std::size_t steps = 1 << 16;
  for (auto _ : state) {
    for (std::size_t s = 0; s < steps; ++s)
      for (int c = 0; c < chains; ++c)
        at[c] = lines[at[c]].next;
    benchmark::DoNotOptimize(at);
  }
  state.counters["s_per_load"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(steps) * chains,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// What a second cold line costs next to the first: a chain of dependent loads through the
// 4 KiB pages of `bytes` in a random cycle (Sattolo, fixed seed), each step reading the first
// line of a page and then, at an address that load gave, `second`: 0 nothing more, 1 the
// adjacent line, 2 a line in the middle of the same page, 3 the first line of another random
// page; the next step depends on that read. Counter s_per_step. On this VM (bench/README.md)
// a new page costs about twice a new line of a page already touched, and the lines right
// after a missed one come almost free - so it is distinct pages, not lines, that a layout
// has to save.
void run_memory_second(benchmark::State& state, std::size_t bytes, int second) {
  constexpr std::size_t kWords = 4096 / sizeof(std::uint64_t);
  struct alignas(4096) Page {
    std::uint64_t w[kWords];
  };
  const std::size_t count = bytes / sizeof(Page);
  std::vector<Page> pages(count);  // zeroed
  XorShift draw;
  const auto next = random_cycle(count, draw);
  const auto other = random_permutation(count, draw);     // the other page of each
  const std::uint64_t offset = second == 1 ? 8 : 8 * 33;  // words: line 1 or line 33
  for (std::size_t k = 0; k < count; ++k) {
    pages[k].w[0] = next[k];
    pages[k].w[1] = second == 3 ? other[k] * kWords + 2 : k * kWords + offset;  // (word 2: 0)
  }
  const std::uint64_t* words = pages.front().w;
  std::uint64_t at = 0;
  const std::size_t steps = 1 << 15;
  for (auto _ : state) {
    for (std::size_t s = 0; s < steps; ++s) {
      const std::uint64_t* p = words + at * kWords;
      const std::uint64_t n = p[0];
      at = second == 0 ? n : n + words[p[1]];  // words[p[1]] is 0, read after p's line
    }
    benchmark::DoNotOptimize(at);
  }
  state.counters["s_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(steps),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void add(const std::string& impl, const Case& c, bool tiny) {
  auto* b = impl == "B" ? benchmark::RegisterBenchmark(name_of(impl, c).c_str(), run_baseline, c)
                        : benchmark::RegisterBenchmark(name_of(impl, c).c_str(), run_driver, c);
  b->UseManualTime()->Unit(benchmark::kMillisecond);
  if (tiny) b->Iterations(1);
}

void register_all(bool tiny) {
  for (bool spectral : {true, false}) {
    auto* b = benchmark::RegisterBenchmark(spectral ? "propagate/spectral" : "propagate/pade",
                                           run_propagate, spectral);
    if (tiny) b->Iterations(1);
  }
  // Cold lines: 160 MiB (about W3's working set at n = 1e5), 2 MiB (inside the caches), and
  // 4 and 8 MiB, either side of what stays fast on the machine of bench/README.md.
  for (std::size_t mib :
       tiny ? std::vector<std::size_t>{1} : std::vector<std::size_t>{2, 4, 8, 160})
    for (int chains : {1, 8}) {
      const std::string name =
          "memory/MiB:" + std::to_string(mib) + "/chains:" + std::to_string(chains);
      auto* b = benchmark::RegisterBenchmark(name.c_str(), run_memory, mib << 20, chains);
      if (tiny) b->Iterations(1);
    }
  for (int second : {0, 1, 2, 3}) {
    static const char* what[] = {"none", "adjacent_line", "same_page", "other_page"};
    const std::size_t mib = tiny ? 1 : 160;
    const std::string name = "memory_second/MiB:" + std::to_string(mib) + "/read:" + what[second];
    auto* b = benchmark::RegisterBenchmark(name.c_str(), run_memory_second, mib << 20, second);
    if (tiny) b->Iterations(1);
  }
  const Physical all[] = {Physical::off, Physical::odeint, Physical::exact};
  // W1, W2: full size.
  for (const char* w : {"W1", "W2"})
    for (Physical p : all)
      add("etopt", {w, 0, p, tiny ? 0.2 : 0.0}, tiny);
  // W3: n = 1e3, 1e4, 1e5, full horizon (>= 100 broadcasts per agent).
  for (Index n : tiny ? std::vector<Index>{20} : std::vector<Index>{1000, 10000, 100000})
    for (Physical p : all)
      add("etopt", {"W3", n, p, tiny ? 0.3 : 0.0}, tiny);
  register_nonlinear(tiny);  // bench_nonlinear.cpp
  // W4: n = 100, 1000, 10000 over t_end = 1.
  for (Index n : tiny ? std::vector<Index>{10} : std::vector<Index>{100, 1000, 10000})
    for (Physical p : all)
      add("etopt", {"W4", n, p, tiny ? 0.05 : 0.0}, tiny);
  // Baseline B (physical on = the monolithic odeint system) and, for the short W3 horizons B
  // can afford, the driver on the same horizon so that ratios come from one run.
  for (const char* w : {"W1", "W2"})
    for (Physical p : {Physical::off, Physical::odeint})
      add("B", {w, 0, p, tiny ? 0.2 : 0.0}, tiny);
  const double short_t = 0.1;  // B needs ~1 ms per broadcast at n = 1e4
  for (Index n : tiny ? std::vector<Index>{20} : std::vector<Index>{1000, 10000})
    for (Physical p : {Physical::off, Physical::odeint}) {
      add("B", {"W3", n, p, short_t}, tiny);
      add("etopt", {"W3", n, p, short_t}, tiny);
      if (p == Physical::odeint) add("etopt", {"W3", n, Physical::exact, short_t}, tiny);
    }
}

}  // namespace

int main(int argc, char** argv) {
  bool tiny = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--tiny") == 0)
      tiny = true;
    else
      args.push_back(argv[i]);
  }
  int count = static_cast<int>(args.size());
  register_all(tiny);
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
