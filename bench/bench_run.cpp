// bench/bench_run.cpp - one whole run of one workload in its own process, for the rows of
// bench/README.md that need a process of their own (peak RSS) or are too long to repeat
// inside Google Benchmark:
//
//   bench_run WORKLOAD [--n N] [--physical off|odeint|exact] [--t-end T] [--baseline]
//             [--uniform-gamma] [--r-min-ratio R] [--no-sample] [--threads K] [--kink-budget B]
//             [--agent-kink-budget B]
//
// Prints one line of key=value pairs: setup (generation + Driver construction) and run wall
// times, broadcasts, broadcasts per second and seconds per broadcast of run(), the smallest
// per-agent broadcast count, and the peak RSS (getrusage) after setup and after the run, in
// KiB and in bytes per agent, the plants' steps (odeint: accepted steps; exact path: closed-form
// propagations, about one per kink) and right-hand-side evaluations, and a checksum (FNV-1a) of
// the broadcast sequence and of every agent's final sample (runs with different --threads must
// print the same checksum). The model is moved into the Driver (no second copy). --threads K
// sets DriverOptions::threads (the plants' batches run on K - 1 workers while the optimisation
// layer goes on), --kink-budget B DriverOptions::kink_budget (kinks queued per batch),
// --agent-kink-budget B DriverOptions::agent_kink_budget (kinks queued on one agent).
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "baseline_b.hpp"
#include "bench_common.hpp"
#include "workloads.hpp"

using namespace etopt_bench;

namespace {

void usage(std::FILE* to, const char* argv0) {
  std::fprintf(to,
               "usage: %s W1|W2|W3|W4 [--n N] [--physical off|odeint|exact] [--t-end T] "
               "[--baseline] [--uniform-gamma] [--r-min-ratio R] [--no-sample] [--threads K] "
               "[--kink-budget B] [--agent-kink-budget B]\n",
               argv0);
}

/// The whole of text as a number (strtod), or exits with status 2 naming the option.
double number(const std::string& option, const std::string& text, double least) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < least) {
    std::fprintf(stderr, "bench_run: %s %s: expected a number >= %g\n", option.c_str(),
                 text.c_str(), least);
    std::exit(2);
  }
  return v;
}

int run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr, argv[0]);
    return 2;
  }
  const std::string first = argv[1];
  if (first == "-h" || first == "--help") {
    usage(stdout, argv[0]);
    return 0;
  }
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_run: %s\n", e.what());
    return 2;
  }
}

namespace {

int run(int argc, char** argv) {
  const std::string name = argv[1];
  Index n = 1000;
  Physical physical = Physical::off;
  double t_end = 0.0;
  double r_min_ratio = 0.1;
  bool baseline = false, uniform = false, sample = true;
  int threads = 1;
  std::size_t kink_budget = 0, agent_kink_budget = 0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_run: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--n") {
      n = static_cast<Index>(number(a, value(), 1));
    } else if (a == "--physical") {
      const std::string p = value();
      if (p == "off")
        physical = Physical::off;
      else if (p == "odeint")
        physical = Physical::odeint;
      else if (p == "exact")
        physical = Physical::exact;
      else {
        std::fprintf(stderr, "bench_run: --physical %s: expected off, odeint or exact\n",
                     p.c_str());
        return 2;
      }
    } else if (a == "--t-end") {
      t_end = number(a, value(), 0);
    } else if (a == "--baseline") {
      baseline = true;
    } else if (a == "--r-min-ratio") {
      r_min_ratio = number(a, value(), 0);
    } else if (a == "--uniform-gamma") {
      uniform = true;
    } else if (a == "--threads") {
      threads = static_cast<int>(number(a, value(), 1));
    } else if (a == "--kink-budget") {
      kink_budget = static_cast<std::size_t>(number(a, value(), 1));
    } else if (a == "--agent-kink-budget") {
      agent_kink_budget = static_cast<std::size_t>(number(a, value(), 1));
    } else if (a == "--no-sample") {
      sample = false;
    } else {
      std::fprintf(stderr, "bench_run: unknown argument %s\n", a.c_str());
      usage(stderr, argv[0]);
      return 2;
    }
  }
  const long rss_start = peak_rss_kib();
  const auto t0 = std::chrono::steady_clock::now();
  Workload w = [&] {
    if (name == "W3") {
      W3Options o;
      o.n = n;
      o.physical = physical;
      o.t_end = t_end;
      o.uniform_gamma = uniform;
      o.r_min_ratio = r_min_ratio;
      return w3(o);
    }
    return make_workload(name, n, physical, t_end);
  }();
  w.options.threads = threads;
  if (kink_budget > 0) w.options.kink_budget = kink_budget;
  if (agent_kink_budget > 0) w.options.agent_kink_budget = agent_kink_budget;
  const double gen_s = seconds_since(t0);
  const Index agents = w.n();
  const double horizon = w.t_end;
  std::size_t broadcasts = 0, least = 0, plant_steps = 0, rhs_evaluations = 0;
  BroadcastStats stats;
  Checksum digest;
  double setup_s = 0.0, run_s = 0.0, cpu0 = 0.0;
  long rss_setup = 0;
  if (baseline) {
    BaselineB<Plant>::Options o;
    o.physical = physical != Physical::off;
    o.integrator = w.options.integrator;
    o.event_tol = w.options.event_tol;
    BaselineB<Plant> b(w.problem, w.graph, w.trigger, w.agents, o);
    setup_s = seconds_since(t0);
    rss_setup = peak_rss_kib();
    cpu0 = cpu_seconds();
    const auto t1 = std::chrono::steady_clock::now();
    b.run(horizon, [&](const etopt::Broadcast& x) {
      stats(x);
      digest.add(x);
    });
    run_s = seconds_since(t1);
    broadcasts = b.broadcasts_total();
  } else {
    auto driver = std::move(w).into_driver();
    setup_s = seconds_since(t0);
    rss_setup = peak_rss_kib();
    StatsObserver obs;
    cpu0 = cpu_seconds();
    const auto t1 = std::chrono::steady_clock::now();
    driver->run(horizon, sample ? horizon : 0.0, obs);
    run_s = seconds_since(t1);
    broadcasts = driver->broadcasts_total();
    least = min_agent_broadcasts(*driver);
    for (Index i = 0; i < agents; ++i)
      plant_steps += driver->agent(i).steps();
    rhs_evaluations = driver->rhs_evaluations();
    stats = obs.stats;
    digest = obs.checksum;
  }
  const double cpu_s = cpu_seconds() - cpu0;
  const long rss_end = peak_rss_kib();
  std::printf(
      "workload=%s impl=%s n=%ld physical=%s t_end=%.6g broadcasts=%zu min_agent_bcasts=%zu "
      "generate_s=%.4f setup_s=%.4f run_s=%.4f run_cpu_s=%.4f broadcasts_per_s=%.4g "
      "s_per_broadcast=%.4g cpu_s_per_broadcast=%.4g "
      "peak_rss_start_kib=%ld peak_rss_setup_kib=%ld peak_rss_kib=%ld rss_per_agent_b=%.0f "
      "instants=%zu sync_share=%.3f mean_per_instant=%.2f largest_instant=%zu deepest_round=%d "
      "plant_steps=%zu rhs_evaluations=%zu threads=%d checksum=%016llx\n",
      name.c_str(), baseline ? "B" : "etopt", static_cast<long>(agents), to_string(physical),
      horizon, broadcasts, least, gen_s, setup_s, run_s, cpu_s,
      static_cast<double>(broadcasts) / run_s, run_s / static_cast<double>(broadcasts),
      cpu_s / static_cast<double>(broadcasts), rss_start, rss_setup, rss_end,
      1024.0 * static_cast<double>(rss_end) / static_cast<double>(agents), stats.instants,
      static_cast<double>(stats.sync) / static_cast<double>(stats.total),
      static_cast<double>(stats.total) / static_cast<double>(stats.instants), stats.largest_instant,
      stats.deepest_round, plant_steps, rhs_evaluations, threads,
      static_cast<unsigned long long>(digest.value));
  return 0;
}

}  // namespace
