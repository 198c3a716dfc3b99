// bench/bench_run.cpp - one whole run of one workload in its own process, for the rows of
// bench/README.md that need a process of their own (peak RSS) or are too long to repeat
// inside Google Benchmark:
//
//   bench_run WORKLOAD [--n N] [--physical off|odeint|exact] [--t-end T] [--baseline]
//             [--uniform-gamma] [--r-min-ratio R] [--no-sample] [--threads K] [--kink-budget B]
//             [--agent-kink-budget B] [--plant linear|cubic|function] [--write-config DIR]
//             [--no-checksum]
//
// Prints one line of key=value pairs: setup (generation + Driver construction) and run wall
// times, broadcasts, broadcasts per second and seconds per broadcast of run(), the smallest
// per-agent broadcast count, and the peak RSS (getrusage) after setup and after the run, in
// KiB and in bytes per agent, the plants' steps (odeint: accepted steps; exact path: closed-form
// propagations, about one per kink) and right-hand-side evaluations, and a checksum (FNV-1a) of
// the broadcast sequence and of every agent's final sample (runs with different --threads must
// print the same checksum; --no-checksum leaves it out and prints checksum=off: the FNV-1a
// costs ~40 ns per broadcast on the thread that called run(), part of a two-thread run's serial
// share). The model is moved into the Driver (no second copy). --threads K
// sets DriverOptions::threads (the plants' batches run on K - 1 workers while the optimisation
// layer goes on), --kink-budget B DriverOptions::kink_budget (kinks queued per batch),
// --agent-kink-budget B DriverOptions::agent_kink_budget (kinks queued on one agent).
// --plant (W3 only): the plants, W3's linear ones (default) or, on the odeint path, CubicPlant
// inline or as a FunctionPlant (workloads.hpp); `kinks` is Driver::kinks_total(), the same for
// every plant and for --physical off, so (run_s - run_s off) / kinks is the physical layer's
// cost per kink.
// --write-config DIR (W3 only) writes the same workload as etopt_sim input instead of running
// it (DIR is created if missing) - DIR/config.yaml, network.yaml, problem.yaml: every draw
// (costs, rows, x0, plants, the n + m gammas and r_mins) to 17 digits, the plants as
// expressions (linear: p = "a*x", dp = "da*x"; cubic and function: p = "a*x - c*x^3",
// dp = "da*x + k*sin(x)" with CubicPlant's c = 0.2 and k = 0.1), one sample at t_end, traces
// of agent0 only - so that etopt_sim's summary.json gives the same broadcasts_total and the
// app's cost per kink can be set against the library's.
#include <malloc.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include "baseline_b.hpp"
#include "bench_common.hpp"
#include "workloads.hpp"

using namespace etopt_bench;

namespace {

void usage(std::FILE* to, const char* argv0) {
  std::fprintf(to,
               "usage: %s W1|W2|W3|W4 [--n N] [--physical off|odeint|exact] [--t-end T] "
               "[--baseline] [--uniform-gamma] [--r-min-ratio R] [--no-sample] [--threads K] "
               "[--kink-budget B] [--agent-kink-budget B] [--plant linear|cubic|function] "
               "[--write-config DIR] [--no-checksum]\n",
               argv0);
}

double number(const std::string& option, const std::string& text, double least) {
  return option_number("bench_run", option, text, least);
}

int run(int argc, char** argv);

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

/// W3 as etopt_sim input in dir (see the header); throws if a file cannot be written.
void write_config(const Workload& w, const std::string& dir, bool cubic) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);  // an existing folder is fine
  if (ec) throw std::runtime_error("cannot create " + dir + ": " + ec.message());
  const auto open = [&](const char* file) {
    std::ofstream out(dir + "/" + file);
    if (!out) throw std::runtime_error("cannot write " + dir + "/" + file);
    return out;
  };
  const Index n = w.n(), m = w.m();
  const auto row = [](Index l) { return "r" + std::to_string(l); };
  // CubicPlant's own c and k (workloads.hpp), so that the app runs the library's plant.
  const CubicPlant shape{};
  const std::string cube = cubic ? " - " + g17(shape.c) + "*x^3" : "";
  const std::string sine = cubic ? " + " + g17(shape.k) + "*sin(x)" : "";
  {
    auto out = open("network.yaml");
    out << "# W3 (bench_run --write-config): n = " << n << ", plants "
        << (cubic ? "p = a*x" + cube + ", dp = da*x" + sine : std::string("linear"))
        << "\nagents:\n";
    for (const auto& a : w.agents) {
      const auto lc = *a.plant().linear();
      const auto& op = a.observer().params();
      const std::string pa = g17(lc.a), da = g17(lc.true_a - lc.a);
      out << "  - id: " << a.name() << "\n    x0: " << g17(a.state()[0]) << "\n    plant: {p: \""
          << pa << "*x" << cube << "\", b: " << g17(lc.b) << ", dp: \"" << da << "*x" << sine
          << "\", db: " << g17(lc.true_b - lc.b) << "}\n    observer: {eps: " << g17(op.eps)
          << ", k1: " << g17(op.k1) << ", k2: " << g17(op.k2) << ", alpha: " << g17(op.alpha)
          << "}\n";
    }
    out << "edges:\n";
    for (Index i = 0; i < n; ++i)
      for (Index j : w.graph.neighbours(i))
        if (j > i)
          out << "  - [" << w.agents[static_cast<std::size_t>(i)].name() << ", "
              << w.agents[static_cast<std::size_t>(j)].name() << "]\n";
  }
  {
    auto out = open("problem.yaml");
    out << "costs:\n";
    for (Index i = 0; i < n; ++i) {
      const auto& q = w.problem.cost(i).as_quadratic();
      out << "  " << w.agents[static_cast<std::size_t>(i)].name() << ": {a: " << g17(q.a())
          << ", b: " << g17(q.b()) << "}\n";
    }
    out << "constraints:\n";
    const etopt::SparseMatrix& C = w.problem.C();
    for (Index l = 0; l < m; ++l) {
      out << "  - name: " << row(l) << "\n    terms: {";
      bool first = true;
      for (etopt::SparseMatrix::InnerIterator it(C, l); it; ++it) {
        out << (first ? "" : ", ") << w.agents[static_cast<std::size_t>(it.col())].name() << ": "
            << g17(it.value());
        first = false;
      }
      out << "}\n    rhs: " << g17(w.problem.d()[l]) << "\n";
    }
  }
  auto out = open("config.yaml");
  const auto& tp = w.trigger.params();
  const auto id = [&](Index a) {
    return a < n ? w.agents[static_cast<std::size_t>(a)].name() : row(a - n);
  };
  out << "# W3 (bench_run --write-config)\nnetwork: network.yaml\nproblem: problem.yaml\n"
         "simulation:\n  t_end: "
      << g17(w.t_end) << "\n  output_dt: " << g17(w.t_end)
      << "\n  lagrangian: augmented\n  cost_scale: " << g17(w.problem.cost_scale())
      << "\n  trigger:\n    rule: decentralized\n    gamma:\n";
  for (Index a = 0; a < n + m; ++a)
    out << "      " << id(a) << ": " << g17(tp.gamma[static_cast<std::size_t>(a)]) << "\n";
  out << "    r_min:\n";
  for (Index a = 0; a < n + m; ++a)
    out << "      " << id(a) << ": " << g17(tp.r_min[static_cast<std::size_t>(a)]) << "\n";
  out << "output:\n  dir: out\n  agents: [" << w.agents.front().name() << "]\n";
}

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
  bool baseline = false, uniform = false, sample = true, hash = true;
  int threads = 1;
  std::size_t kink_budget = 0, agent_kink_budget = 0;
  std::string plant = "linear", config_dir;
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
    } else if (a == "--no-checksum") {
      hash = false;
    } else if (a == "--no-sample") {
      sample = false;
    } else if (a == "--plant") {
      plant = value();
      if (plant != "linear" && plant != "cubic" && plant != "function") {
        std::fprintf(stderr, "bench_run: --plant %s: expected linear, cubic or function\n",
                     plant.c_str());
        return 2;
      }
    } else if (a == "--write-config") {
      config_dir = value();
    } else {
      std::fprintf(stderr, "bench_run: unknown argument %s\n", a.c_str());
      usage(stderr, argv[0]);
      return 2;
    }
  }
  if ((plant != "linear" || !config_dir.empty()) && name != "W3") {
    std::fprintf(stderr, "bench_run: --plant and --write-config are for W3 only\n");
    return 2;
  }
  if (plant != "linear" && (physical != Physical::odeint || baseline)) {
    std::fprintf(stderr, "bench_run: --plant %s needs --physical odeint (no baseline)\n",
                 plant.c_str());
    return 2;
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
  if (!config_dir.empty()) {
    write_config(w, config_dir, plant != "linear");
    std::printf("wrote %s/config.yaml, network.yaml, problem.yaml (W3 n=%ld t_end=%.6g)\n",
                config_dir.c_str(), static_cast<long>(w.n()), w.t_end);
    return 0;
  }
  const double gen_s = seconds_since(t0);
  const Index agents = w.n();
  const double horizon = w.t_end;
  std::size_t broadcasts = 0, least = 0, plant_steps = 0, rhs_evaluations = 0, kinks = 0;
  etopt::PartitionStats part;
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
      if (hash) digest.add(x);
    });
    run_s = seconds_since(t1);
    broadcasts = b.broadcasts_total();
  } else {
    const auto run_driver = [&](auto driver) {
      setup_s = seconds_since(t0);
      rss_setup = peak_rss_kib();
      StatsObserver obs;
      obs.hash = hash;
      cpu0 = cpu_seconds();
      const auto t1 = std::chrono::steady_clock::now();
      driver->run(horizon, sample ? horizon : 0.0, obs);
      run_s = seconds_since(t1);
      broadcasts = driver->broadcasts_total();
      least = min_agent_broadcasts(*driver);
      for (Index i = 0; i < agents; ++i)
        plant_steps += driver->agent(i).steps();
      rhs_evaluations = driver->rhs_evaluations();
      kinks = driver->kinks_total();
      part = driver->partition_stats();
      stats = obs.stats;
      digest = obs.checksum;
    };
    // The nonlinear plants are made from W3's linear agents, which are freed then; malloc_trim
    // gives their pages back to the system, so that the peak RSS is the run's, not the copy's.
    // The model is moved into the Driver (no second copy) for every plant type.
    // (Named, so that with_plants' moved-from copy of the model is gone before the run.)
    const auto run_converted = [&](auto& pw) {
      malloc_trim(0);
      run_driver(std::move(pw).into_driver());
    };
    if (plant == "cubic") {
      auto pw = with_plants<CubicPlant>(std::move(w), cubic_of);
      run_converted(pw);
    } else if (plant == "function") {
      auto pw = with_plants<etopt::FunctionPlant>(std::move(w), function_of);
      run_converted(pw);
    } else
      run_driver(std::move(w).into_driver());
  }
  const double cpu_s = cpu_seconds() - cpu0;
  const long rss_end = peak_rss_kib();
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(digest.value));
  const std::string sum = hash ? hex : "off";
  std::printf(
      "workload=%s impl=%s n=%ld physical=%s t_end=%.6g broadcasts=%zu min_agent_bcasts=%zu "
      "generate_s=%.4f setup_s=%.4f run_s=%.4f run_cpu_s=%.4f broadcasts_per_s=%.4g "
      "s_per_broadcast=%.4g cpu_s_per_broadcast=%.4g "
      "peak_rss_start_kib=%ld peak_rss_setup_kib=%ld peak_rss_kib=%ld rss_per_agent_b=%.0f "
      "instants=%zu sync_share=%.3f mean_per_instant=%.2f largest_instant=%zu deepest_round=%d "
      "plant_steps=%zu rhs_evaluations=%zu kinks=%zu plant=%s threads=%d phases=%zu "
      "lane_instants=%zu kept_instants=%zu whole_instants=%zu recuts=%zu checksum=%s\n",
      name.c_str(), baseline ? "B" : "etopt", static_cast<long>(agents), to_string(physical),
      horizon, broadcasts, least, gen_s, setup_s, run_s, cpu_s,
      static_cast<double>(broadcasts) / run_s, run_s / static_cast<double>(broadcasts),
      cpu_s / static_cast<double>(broadcasts), rss_start, rss_setup, rss_end,
      1024.0 * static_cast<double>(rss_end) / static_cast<double>(agents), stats.instants,
      static_cast<double>(stats.sync) / static_cast<double>(stats.total),
      static_cast<double>(stats.total) / static_cast<double>(stats.instants), stats.largest_instant,
      stats.deepest_round, plant_steps, rhs_evaluations, kinks, plant.c_str(), threads, part.phases,
      part.lane_instants, part.kept_instants, part.whole_instants, part.recuts, sum.c_str());
  return 0;
}

}  // namespace
